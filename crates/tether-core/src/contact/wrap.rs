//! One tether element wrapped over one or more edges: where its contact
//! points sit and what each piece carries. This is the one function the
//! model calls for a contacted element; it combines the capstan share
//! ([`super::capstan`]) and sliding ([`super::slide`]).

use nalgebra::Vector3;

use super::capstan::wrap_tensions;
use super::quad::Edge;
use super::slide::{edge_load, slides};

/// One contact of a wrapped element, ordered from the element's first node
/// to its second.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapContact {
    /// The edge.
    pub edge: Edge,
    /// Friction coefficient μ of the edge.
    pub friction: f64,
    /// Position of the contact along the edge, m (in: committed; out: after
    /// sliding).
    pub p_m: f64,
    /// Out: the contact slid to an end of the edge and is still pulled off
    /// it (the tether slips off the edge).
    pub off_edge: bool,
    /// Out: the contact slid during this solve.
    pub sliding: bool,
    /// Out: the load of the tether on the edge, N (eq. 16).
    pub load_n: Vector3<f64>,
}

/// The outcome of [`solve_wrap`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrapResult {
    /// Line slipped over some contact (the unstretched split changed).
    pub slipped: bool,
    /// Some contact slid along its edge.
    pub slid: bool,
}

/// Solves a wrapped element quasi-statically (the Note neglects the
/// inertia of the segment): contact points slide along their edges until
/// `|G| <= μ |N|` (eqs. 16–19) and line slips over each contact until the
/// capstan ratio holds (eqs. 10–15).
///
/// `pa_m`, `pb_m` are the element's end nodes; `contacts` ordered from a to
/// b; `ul_m` the unstretched pieces (a→first contact, …, last contact→b),
/// updated in place; `sl_m` and `tension_n` (one per piece) are filled with
/// the stretched lengths and elastic tensions.
///
/// ```
/// use nalgebra::Vector3;
/// use tether_core::contact::{solve_wrap, Edge, WrapContact};
/// // A frictionless edge along x at the origin; the line from (0,-1,-1) to
/// // (0.5, 1, -1) slides along the edge to the shortest path over it.
/// let edge = Edge { start_m: Vector3::new(-2.0, 0.0, 0.0), unit: Vector3::x(), length_m: 4.0 };
/// let mut c = [WrapContact { edge, friction: 0.0, p_m: 2.0, off_edge: false,
///                            sliding: false, load_n: Vector3::zeros() }];
/// let (mut ul, mut sl, mut t) = ([1.0, 1.0], [0.0; 2], [0.0; 2]);
/// solve_wrap(1e4, &Vector3::new(0.0, -1.0, -1.0), &Vector3::new(0.5, 1.0, -1.0),
///            &mut c, &mut ul, &mut sl, &mut t);
/// assert!((c[0].p_m - 2.25).abs() < 1e-9); // halfway in x: x = 0.25
/// assert!((t[0] - t[1]).abs() < 1e-9 * t[0]);
/// ```
pub fn solve_wrap(
    ea_n: f64,
    pa_m: &Vector3<f64>,
    pb_m: &Vector3<f64>,
    contacts: &mut [WrapContact],
    ul_m: &mut [f64],
    sl_m: &mut [f64],
    tension_n: &mut [f64],
) -> WrapResult {
    let m = contacts.len();
    debug_assert!(ul_m.len() == m + 1 && sl_m.len() == m + 1 && tension_n.len() == m + 1);
    let mut limit = [0.0f64; MAX_CONTACTS_PER_ELEMENT];
    let mut result = WrapResult {
        slipped: false,
        slid: false,
    };
    for c in contacts.iter_mut() {
        c.off_edge = false;
        c.sliding = false;
    }
    let point = |contacts: &[WrapContact], k: usize| -> Vector3<f64> {
        if k == 0 {
            *pa_m
        } else if k == m + 1 {
            *pb_m
        } else {
            let c = &contacts[k - 1];
            c.edge.point(c.p_m)
        }
    };
    for _outer in 0..8 {
        for (k, sl) in sl_m.iter_mut().enumerate().take(m + 1) {
            *sl = (point(contacts, k + 1) - point(contacts, k)).norm();
        }
        for c in 0..m.min(MAX_CONTACTS_PER_ELEMENT) {
            let d_in = point(contacts, c + 1) - point(contacts, c);
            let d_out = point(contacts, c + 2) - point(contacts, c + 1);
            let den = d_in.norm() * d_out.norm();
            let cos = if den > 0.0 {
                d_in.dot(&d_out) / den
            } else {
                1.0
            };
            let theta = cos.clamp(-1.0, 1.0).acos();
            limit[c] = (contacts[c].friction * theta).exp();
        }
        result.slipped |= wrap_tensions(ea_n, sl_m, ul_m, &limit[..m], tension_n);
        let mut moved = false;
        for c in 0..m {
            let prev = point(contacts, c);
            let next = point(contacts, c + 2);
            let (t_prev, t_next) = (tension_n[c], tension_n[c + 1]);
            let wc = contacts[c];
            let load_at = |p: f64| {
                edge_load(
                    &wc.edge.point(p),
                    &prev,
                    &next,
                    t_prev,
                    t_next,
                    &wc.edge.unit,
                )
            };
            let load = load_at(wc.p_m);
            contacts[c].load_n = load.resultant_n;
            if !slides(&load, wc.friction) {
                continue;
            }
            // Slide in the direction of the side force until it balances
            // friction (the excess is monotone along the way).
            let sgn = load.side_n.signum();
            let excess = |p: f64| {
                let l = load_at(p);
                sgn * l.side_n - wc.friction * l.normal_n
            };
            let end = if sgn > 0.0 { wc.edge.length_m } else { 0.0 };
            let new_p = if excess(end) > 0.0 {
                contacts[c].off_edge = true;
                end
            } else {
                let (mut lo, mut hi) = (wc.p_m, end);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if mid == lo || mid == hi {
                        break;
                    }
                    if excess(mid) > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                0.5 * (lo + hi)
            };
            if (new_p - wc.p_m).abs() > 1e-13 * wc.edge.length_m.max(1.0) {
                moved = true;
            }
            contacts[c].p_m = new_p;
            contacts[c].sliding = true;
            contacts[c].load_n = load_at(new_p).resultant_n;
            result.slid = true;
        }
        if !moved {
            break;
        }
    }
    result
}

/// The most contacts one element can have at a time.
pub const MAX_CONTACTS_PER_ELEMENT: usize = 8;
