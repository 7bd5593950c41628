//! Edge contacts: an element whose line wraps one or more edges of the
//! structure's quads is a chain of pieces node → contact → … → node, solved
//! on its own by the contact solver [`solve_wrap`] (sliding and capstan
//! slip, quasi-static, as in the collision Note) from the contacts'
//! committed state. The element then pulls each of its nodes towards its
//! nearest contact point with the tension of that piece; its damping acts
//! on the whole path's elongation rate. The sweep hands such an element
//! here and goes on with the next one.
//!
//! Which contacts exist, and when they are made and released, is the
//! business of the events (`model::space`).

use nalgebra::Vector3;

use super::electrodynamic::Electrodynamic;
use super::tension::ElementForce;
use super::ForceModel;
use crate::contact::state::{soft_unit, unit, ActiveContact, ContactTrial};
use crate::contact::wrap::MAX_CONTACTS_PER_ELEMENT;
use crate::contact::{solve_wrap, Edge, Quad, WrapContact};

/// The edge-contact model (on while the structure has quads).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EdgeContacts;

impl ForceModel for EdgeContacts {
    fn name(&self) -> &'static str {
        "edge contacts"
    }
}

/// The state of one element handed to the contact solver: its end nodes'
/// positions, m, and velocities, m/s, its rest length, m, and rate, m/s,
/// stiffness, N/m, and damping, N·s/m, and the scale of its contacts'
/// unstretched splits (all-out deployment stores them in full-length
/// units).
#[derive(Debug, Clone, Copy)]
pub struct ContactElement {
    /// Position of node a, m.
    pub pa: Vector3<f64>,
    /// Velocity of node a, m/s.
    pub va: Vector3<f64>,
    /// Position of node b, m.
    pub pb: Vector3<f64>,
    /// Velocity of node b, m/s.
    pub vb: Vector3<f64>,
    /// Rest length, m.
    pub rest_m: f64,
    /// Rate of the rest length, m/s.
    pub rest_rate_m_s: f64,
    /// Stiffness EA/l, N/m.
    pub k_n_m: f64,
    /// Damping, N·s/m.
    pub c_n_s_m: f64,
    /// Scale of the stored unstretched splits.
    pub w_scale: f64,
    /// A contact next to a piece shorter than this fraction of the rest
    /// length slips without friction
    /// ([`crate::config::ContactParameters::short_piece_fraction`]).
    pub short_piece_fraction: f64,
    /// The pull towards a contact point fades within this fraction of the
    /// rest length of it
    /// ([`crate::config::ContactParameters::soft_direction_fraction`]).
    pub soft_direction_fraction: f64,
}

/// Solves element `el` over its contacts `list` (committed state, sorted
/// from the lead side) on `quads`: piece tensions (elastic + damping), N,
/// into `t_out`, the path points into `pts` (node a, the contact points,
/// node b), the trials into `trials`. Returns the number of contacts used.
pub fn solve_element(
    quads: &[Quad],
    list: &[ActiveContact],
    el: &ContactElement,
    t_out: &mut [f64; MAX_CONTACTS_PER_ELEMENT + 1],
    pts: &mut [Vector3<f64>; MAX_CONTACTS_PER_ELEMENT + 2],
    trials: &mut [ContactTrial],
) -> usize {
    let m = list.len().min(MAX_CONTACTS_PER_ELEMENT);
    let (pa, va, pb, vb) = (el.pa, el.va, el.pb, el.vb);
    let w_scale = el.w_scale;
    let mut wc = [WrapContact {
        edge: Edge {
            start_m: Vector3::zeros(),
            unit: Vector3::x(),
            length_m: 0.0,
        },
        friction: 0.0,
        p_m: 0.0,
        off_edge: false,
        sliding: false,
        load_n: Vector3::zeros(),
    }; MAX_CONTACTS_PER_ELEMENT];
    let mut ul = [0.0; MAX_CONTACTS_PER_ELEMENT + 1];
    let mut sl = [0.0; MAX_CONTACTS_PER_ELEMENT + 1];
    let rest = el.rest_m;
    let floor = 1e-9 * rest.max(1e-9);
    let mut prev_w = rest / w_scale;
    for (i, ct) in list.iter().take(m).enumerate() {
        let q = &quads[ct.quad];
        wc[i].edge = q.edges[ct.edge];
        wc[i].friction = q.friction;
        wc[i].p_m = ct.p_m;
        ul[i] = ((prev_w - ct.w_m) * w_scale).max(floor);
        prev_w = ct.w_m;
    }
    ul[m] = (prev_w * w_scale).max(floor);
    // The pieces share the element's axial stiffness: EA_eff / rest = k.
    let ea = el.k_n_m * rest.max(floor);
    // A contact next to a very short piece (a bead just past the edge)
    // slips freely: sticking there would make that piece's stiffness
    // EA/UL unbounded.
    for i in 0..m {
        if ul[i].min(ul[i + 1]) < el.short_piece_fraction * rest {
            wc[i].friction = 0.0;
        }
    }
    solve_wrap(
        ea,
        &pa,
        &pb,
        &mut wc[..m],
        &mut ul[..=m],
        &mut sl[..=m],
        &mut t_out[..=m],
    );
    pts[0] = pa;
    for i in 0..m {
        pts[i + 1] = wc[i].edge.point(wc[i].p_m);
    }
    pts[m + 1] = pb;
    // Damping on the whole path's elongation rate (contacts are fixed).
    let u0 = unit(pts[1] - pa);
    let um = unit(pb - pts[m]);
    let path_rate = um.dot(&vb) - u0.dot(&va);
    let damp = el.c_n_s_m * (path_rate - el.rest_rate_m_s);
    for t in t_out.iter_mut().take(m + 1) {
        *t = (*t + damp).max(0.0);
    }
    // Trials: positions, unstretched split, loads with the final tensions.
    let mut w = 0.0;
    for i in (0..m).rev() {
        w += ul[i + 1] / w_scale;
        let x = pts[i + 1];
        let load = unit(pts[i] - x) * t_out[i] + unit(pts[i + 2] - x) * t_out[i + 1];
        trials[i] = ContactTrial {
            p_m: wc[i].p_m,
            w_m: w,
            load_n: load,
            sliding: wc[i].sliding,
            off_edge: wc[i].off_edge,
        };
    }
    m
}

/// What element `el` over contacts `list` hands to its two nodes (the pull
/// towards the nearest contact point with that piece's tension, and the
/// electrodynamic halves of its end pieces when `ed` is on), and its
/// largest piece tension, N. Fills `trials` as [`solve_element`].
pub fn element_force(
    quads: &[Quad],
    list: &[ActiveContact],
    el: &ContactElement,
    ed: Option<&Electrodynamic>,
    trials: &mut [ContactTrial],
) -> (ElementForce, f64) {
    let mut pts = [Vector3::zeros(); MAX_CONTACTS_PER_ELEMENT + 2];
    let mut tp = [0.0; MAX_CONTACTS_PER_ELEMENT + 1];
    let m = solve_element(quads, list, el, &mut tp, &mut pts, trials);
    // A node at a contact point would see the direction of its piece flip
    // as it passes: soften it very close to the point.
    let eps = el.soft_direction_fraction * el.rest_m;
    let ua = soft_unit(pts[1] - el.pa, eps);
    let ub = soft_unit(pts[m] - el.pb, eps);
    let t_max = tp[..=m].iter().cloned().fold(0.0, f64::max);
    let mut f = ElementForce {
        ua: [ua.x, ua.y, ua.z],
        ta: tp[0],
        ub: [ub.x, ub.y, ub.z],
        tb: tp[m],
        rest_m: el.rest_m,
        extra_a: [0.0; 3],
        extra_b: [0.0; 3],
    };
    if let Some(ed) = ed {
        // The halves at the contact points go to the structure.
        let fa = ed.half_on_piece(&pts[0], &pts[1]);
        let fb = ed.half_on_piece(&pts[m], &pts[m + 1]);
        f.extra_a = [fa.x, fa.y, fa.z];
        f.extra_b = [fb.x, fb.y, fb.z];
    }
    (f, t_max)
}
