//! The fused sweep: the one whole-chain pass of the right-hand side, built
//! from the force models' kernels (`crate::forces`).
//!
//! The exit element first, then every released element e (nodes e and
//! e + 1): its tension ([`tension::element`]), or, for an element that
//! carries edge contacts, the contact solver on that element alone
//! ([`edge_contact::element_force`]); a cut element carries nothing. Then
//! the forces on its lead-side node: tension and line drag folded
//! ([`LineDragCoefficients::with_tension`]), the electrodynamic halves. After
//! element e, bead e has all its line forces; in a uniform field a free
//! bead gets its acceleration at once, `F/m + g`; otherwise its force
//! waits for the node pass of the right-hand side (field per node, joined
//! rigid motion). Node forces (applied, external) are added by the
//! right-hand side after the sweep.
//!
//! The sweep works on plain `f64` triples read straight from the state
//! slice, carries each node's accumulated force from one element to the
//! next, and is compiled once per atmosphere kind (no air, the US 1976
//! table, any other model) and per pass kind (free beads, or forces kept
//! for the node pass), so the inner loop has no model branches; the models
//! that may be off are compiled out too (`GENERAL`: the electrodynamic
//! force, unit vectors by division, a non-linear axial law, or an element
//! handed to the contact solver or cut this evaluation); with `GENERAL` each is one predictable
//! branch.

use nalgebra::Vector3;

use super::edt::EdSource;
use super::{Mode, Params, Scratch};
use crate::atmosphere::{Atmosphere, Us1976Table};
use crate::forces::edge_contact::{self, ContactElement};
use crate::forces::line_drag::LineDragCoefficients;
use crate::forces::tension::{self, ElementForce, Law};

/// How the element sweep gets the air density at a node: one
/// implementation per atmosphere, so that the sweep is compiled once for
/// each (no air, the US 1976 table, any other model) with no per-node
/// branch on the model.
pub(super) trait AirModel: Copy {
    /// Whether there is air at all (false: no drag is computed).
    const HAS_AIR: bool;
    /// Density, kg/m³, at geometric altitude `z_m`.
    fn density(self, z_m: f64) -> f64;
}

/// No air: drag is skipped entirely.
#[derive(Clone, Copy)]
pub(super) struct NoAir;

impl AirModel for NoAir {
    const HAS_AIR: bool = false;
    #[inline(always)]
    fn density(self, _z_m: f64) -> f64 {
        0.0
    }
}

/// The shared US 1976 table (the fast path).
#[derive(Clone, Copy)]
pub(super) struct TableAir(pub &'static Us1976Table);

impl AirModel for TableAir {
    const HAS_AIR: bool = true;
    #[inline(always)]
    fn density(self, z_m: f64) -> f64 {
        self.0.density(z_m)
    }
}

/// Any other atmosphere model, through its own lookup.
#[derive(Clone, Copy)]
pub(super) struct ModelAir<'a>(pub &'a Atmosphere);

impl AirModel for ModelAir<'_> {
    const HAS_AIR: bool = true;
    #[inline(always)]
    fn density(self, z_m: f64) -> f64 {
        self.0.density_and_sound_speed(z_m).0
    }
}

/// An element the sweep does not treat as a plain straight element:
/// element `element` is cut, or carries the contacts `contacts` (a range of
/// the committed list) and goes to the contact solver.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub(super) struct Special {
    /// Global element index.
    pub element: usize,
    /// Its contacts in `mode.space.contacts`.
    pub contacts: (usize, usize),
    /// Cut (severance): it carries nothing.
    pub cut: bool,
}

/// A wind that varies with altitude: the profile, W₀ and the gust now.
pub(super) struct WindAtAltitude<'a> {
    /// The profile.
    pub profile: &'a crate::wind::WindProfile,
    /// W₀, m/s.
    pub base_m_s: [f64; 3],
    /// The gust at this evaluation's time, m/s.
    pub gust_m_s: [f64; 3],
    /// The turbulence field and this evaluation's time, s, when there is
    /// one ([`crate::turbulence`]).
    pub turbulence: Option<(&'a crate::turbulence::Turbulence, f64)>,
}

/// The constants of one element sweep (one right-hand-side evaluation).
pub(super) struct Sweep<'a> {
    /// Wind at every node (W₀ plus the gust now), m/s, unless
    /// `wind_profile` is given.
    pub wind: [f64; 3],
    /// The wind against altitude, evaluated at each node (None: `wind`
    /// everywhere).
    pub wind_profile: Option<WindAtAltitude<'a>>,
    /// Uniform field acceleration, m/s² (used for free beads only).
    pub field: [f64; 3],
    /// Line drag, folded.
    pub drag: LineDragCoefficients,
    /// All-out scale factors of stiffness, damping, rest length and rate.
    pub k_scale: f64,
    /// Damping scale.
    pub c_scale: f64,
    /// Rest-length scale.
    pub rest_scale: f64,
    /// Rest-rate scale, 1/s.
    pub rate_scale: f64,
    /// 1 / bead mass, 1/kg.
    pub inv_bead_mass: f64,
    /// Unit vectors by division (see [`tension::element`]).
    pub divide: bool,
    /// The electrodynamic kernels (current and field), when on.
    pub ed: Option<EdSource<'a>>,
    /// The elements' axial law when it is not the linear one.
    pub law: Option<&'a Law>,
    /// The contact solver's view of a special element `(global index,
    /// k-th in the air)`: stiffness, damping, rest length and rate.
    pub contact_element: &'a dyn Fn(usize, &[f64]) -> Option<ContactElement>,
}

/// Position and velocity of node `i` in the state `y`.
#[inline(always)]
fn node_state(y: &[f64], i: usize) -> ([f64; 3], [f64; 3]) {
    let s = &y[6 * i..6 * i + 6];
    ([s[0], s[1], s[2]], [s[3], s[4], s[5]])
}

impl Sweep<'_> {
    /// Tension, line drag and the electrodynamic halves on a node at `p`
    /// moving at `v` between element `prev` (which ends at it) and element
    /// `next` (which starts at it), N.
    #[inline(always)]
    fn node_force<A: AirModel, const GENERAL: bool>(
        &self,
        air: A,
        p: &[f64; 3],
        v: &[f64; 3],
        prev: &ElementForce,
        next: &ElementForce,
    ) -> [f64; 3] {
        if A::HAS_AIR {
            let wind = match &self.wind_profile {
                None => self.wind,
                Some(wp) => {
                    let w = wp.profile.at(&wp.base_m_s, p[2]);
                    let w: [f64; 3] = std::array::from_fn(|j| w[j] + wp.gust_m_s[j]);
                    match wp.turbulence {
                        None => w,
                        Some((tb, t)) => {
                            let g = tb.at(p, t);
                            std::array::from_fn(|j| w[j] + g[j])
                        }
                    }
                }
            };
            let w = [v[0] - wind[0], v[1] - wind[1], v[2] - wind[2]];
            let f = self.drag.with_tension(air.density(p[2]), &w, prev, next);
            if GENERAL && self.ed.is_some() {
                std::array::from_fn(|j| f[j] + prev.extra_b[j] + next.extra_a[j])
            } else {
                f
            }
        } else if GENERAL && self.ed.is_some() {
            // In the order tension → I ℓ × B of each element in turn.
            std::array::from_fn(|j| {
                prev.tb * prev.ub[j] + prev.extra_b[j] + next.ta * next.ua[j] + next.extra_a[j]
            })
        } else {
            std::array::from_fn(|j| prev.tb * prev.ub[j] + next.ta * next.ua[j])
        }
    }

    /// One element from node a to node b (global index `e`): a plain
    /// straight element, or the special one `sp` (cut, or over contacts).
    /// Returns what it hands to its nodes and its largest tension, N.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn element<const GENERAL: bool>(
        &self,
        p: &Params,
        mode: &Mode,
        sc_contacts: &mut [crate::model::space::ContactTrial],
        y: &[f64],
        sp: Option<&Special>,
        e: usize,
        ends: (&[f64; 3], &[f64; 3], &[f64; 3], &[f64; 3]),
        k: f64,
        c: f64,
        rest: f64,
        rest_rate: f64,
    ) -> (ElementForce, f64) {
        let (pa, va, pb, vb) = ends;
        if !GENERAL {
            let f = tension::element::<false>(pa, va, pb, vb, k, c, rest, rest_rate);
            return (f, f.ta);
        }
        if let Some(sp) = sp {
            if sp.cut {
                return (ElementForce::NONE, 0.0);
            }
            if let Some(el) = (self.contact_element)(sp.element, y) {
                let (start, end) = sp.contacts;
                return edge_contact::element_force(
                    &p.space.quads,
                    &mode.space.contacts[start..end],
                    &el,
                    self.ed.as_ref().map(|ed| ed.at(sp.element)),
                    &mut sc_contacts[start..end],
                );
            }
        }
        let mut f = match (self.law, self.divide) {
            (None, true) => tension::element::<true>(pa, va, pb, vb, k, c, rest, rest_rate),
            (None, false) => tension::element::<false>(pa, va, pb, vb, k, c, rest, rest_rate),
            (Some(law), true) => {
                tension::element_law::<true>(law, pa, va, pb, vb, k, c, rest, rest_rate)
            }
            (Some(law), false) => {
                tension::element_law::<false>(law, pa, va, pb, vb, k, c, rest, rest_rate)
            }
        };
        if let Some(ed) = &self.ed {
            let half = ed
                .at(e)
                .half_on_piece(&Vector3::from(*pa), &Vector3::from(*pb));
            f.extra_a = [half.x, half.y, half.z];
            f.extra_b = f.extra_a;
        }
        (f, f.ta)
    }

    /// The exit element, then every released element in one pass (element
    /// e joins nodes e and e + 1; once it is done, bead e has all its
    /// forces). Free beads get their derivatives at once when `fast`;
    /// otherwise their forces go to the scratch for the node pass. The
    /// forces on the lead and the follower always go to the scratch.
    /// Returns the exit element's tension, N.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn run<A: AirModel>(
        &self,
        air: A,
        p: &Params,
        y: &[f64],
        dydt: &mut [f64],
        sc: &mut Scratch,
        mode: &Mode,
        first: usize,
        exit: (f64, f64, f64, f64),
        fast: bool,
    ) -> f64 {
        let general =
            self.divide || self.ed.is_some() || self.law.is_some() || !sc.special.is_empty();
        match (fast, general) {
            (true, false) => {
                self.elements::<A, true, false>(air, p, y, dydt, sc, mode, first, exit)
            }
            (true, true) => self.elements::<A, true, true>(air, p, y, dydt, sc, mode, first, exit),
            (false, false) => {
                self.elements::<A, false, false>(air, p, y, dydt, sc, mode, first, exit)
            }
            (false, true) => {
                self.elements::<A, false, true>(air, p, y, dydt, sc, mode, first, exit)
            }
        }
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn elements<A: AirModel, const FAST: bool, const GENERAL: bool>(
        &self,
        air: A,
        p: &Params,
        y: &[f64],
        dydt: &mut [f64],
        sc: &mut Scratch,
        mode: &Mode,
        first: usize,
        exit: (f64, f64, f64, f64),
    ) -> f64 {
        let n = p.chain.elements;
        let specials = std::mem::take(&mut sc.special);
        let mut special = specials.iter().peekable();
        let mut special_at = |e: usize| -> Option<&Special> {
            if GENERAL {
                special.next_if(|s| s.element == e)
            } else {
                None
            }
        };
        let (p_lead, v_lead) = node_state(y, 0);
        let (mut pa, mut va) = node_state(y, first);
        let (k, c, rest, rest_rate) = exit;
        let (exit_force, exit_max) = self.element::<GENERAL>(
            p,
            mode,
            &mut sc.contacts,
            y,
            special_at(0),
            0,
            (&p_lead, &v_lead, &pa, &va),
            k,
            c,
            rest,
            rest_rate,
        );
        sc.tension[0] = exit_max;
        let f_lead =
            self.node_force::<A, GENERAL>(air, &p_lead, &v_lead, &ElementForce::NONE, &exit_force);
        sc.force[0] = Vector3::from(f_lead);

        let mut prev = exit_force;
        let nodes_after = y[6 * (first + 1)..6 * (n + 1)].chunks_exact(6);
        let derivs = dydt[6 * first..6 * n].chunks_exact_mut(6);
        let consts = p.element_k[first..n]
            .iter()
            .zip(&p.element_c[first..n])
            .zip(&p.chain.rest_length_m[first..n]);
        let out = sc.tension[first..n]
            .iter_mut()
            .zip(&mut sc.force[first..n])
            .zip(&mode.down[first..n]);
        let mut e = first;
        for (((node_b, d), ((&k, &c), &full)), ((tension, force), &down)) in
            nodes_after.zip(derivs).zip(consts).zip(out)
        {
            let pb = [node_b[0], node_b[1], node_b[2]];
            let vb = [node_b[3], node_b[4], node_b[5]];
            let (next, t_max) = self.element::<GENERAL>(
                p,
                mode,
                &mut sc.contacts,
                y,
                special_at(e),
                e,
                (&pa, &va, &pb, &vb),
                k * self.k_scale,
                c * self.c_scale,
                full * self.rest_scale,
                full * self.rate_scale,
            );
            *tension = t_max;
            let f = self.node_force::<A, GENERAL>(air, &pa, &va, &prev, &next);
            if FAST {
                if down {
                    d.fill(0.0);
                } else {
                    d[..3].copy_from_slice(&va);
                    for j in 0..3 {
                        d[3 + j] = f[j] * self.inv_bead_mass + self.field[j];
                    }
                }
            } else {
                *force = Vector3::from(f);
            }
            (pa, va, prev) = (pb, vb, next);
            if GENERAL {
                e += 1;
            }
        }
        let f_follower = self.node_force::<A, GENERAL>(air, &pa, &va, &prev, &ElementForce::NONE);
        sc.force[n] = Vector3::from(f_follower);
        sc.special = specials;
        exit_force.ta
    }
}
