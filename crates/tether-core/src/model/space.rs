//! The space-tether part of the model (the collision Note): edge contacts
//! carried by elements, face impacts, electrodynamic and applied forces,
//! severance and retrieval.
//!
//! # Contacts
//! A contact lives on one element (global index, 0 = the element leaving
//! the reel) and holds, as *committed* state changed only between accepted
//! steps, its position `p` along its edge and `w`, the unstretched line
//! between the contact and the element's follower-side node. An element
//! with contacts is a chain of pieces node → contact → … → node; each
//! right-hand-side evaluation solves it with [`solve_wrap`](crate::contact::solve_wrap) (sliding and
//! capstan slip, quasi-static as in the Note) starting from the committed
//! state, and after each accepted step the solved state is committed. With
//! μ = 0 the solve does not depend on the committed state at all, so the
//! right-hand side is a function of the state alone and energy is
//! conserved.
//!
//! Contacts are made and released by integrator events located on the
//! dense output: the sign change of the Note's triple product "Dir" between
//! every free piece and every quad edge (made, if the crossing point lies
//! within both, eqs. 8–9), and between the chord over a contact and its edge
//! (released: the tether has swung back). A contact that slides to the end
//! of its edge and is still pulled off it is released at the end of that
//! step. A bead that slides over an edge shows as the release of one
//! element's contact and a new contact on the neighbouring element at the
//! same edge point; the pair is reported as one contact that slid past the
//! bead.

use nalgebra::Vector3;

use super::{pos, vel, EventKind, Method, Params, TetherOde};
use crate::config::{RetrievalConfig, SeveranceConfig, SpaceConfig};
use crate::contact::wrap::MAX_CONTACTS_PER_ELEMENT;
use crate::contact::{closest, side, within_bounds, Closest, Edge, Quad};
use crate::forces::edge_contact::{solve_element, ContactElement};
use crate::reel::ReelMode;

/// Fixed space-feature parameters, derived once from the configuration.
#[derive(Debug, Clone, Default)]
pub struct SpaceModel {
    /// Whether any space feature is on (the run loop then watches the
    /// space events).
    pub active: bool,
    /// The structure's quads.
    pub quads: Vec<Quad>,
    /// Quad names, for events.
    pub quad_names: Vec<String>,
    /// Times at which an applied force switches, s (sorted, unique; the
    /// forces are [`crate::forces::applied`]).
    pub marks: Vec<f64>,
    /// Severance settings.
    pub severance: Option<SeveranceConfig>,
    /// Retrieval settings.
    pub retrieval: Option<RetrievalConfig>,
    /// Line out at which retrieval stops, m.
    pub retrieval_stop_m: f64,
    /// Initial skip-rope motion: peak speed, m/s, and unit direction.
    pub skip_rope: Option<(f64, Vector3<f64>)>,
}

impl SpaceModel {
    /// Builds the model from the configuration (already validated).
    pub fn new(c: &SpaceConfig, elements: usize, exit_min_length_m: f64) -> Self {
        let quads: Vec<Quad> = c
            .quads
            .iter()
            .map(|q| Quad::new(q).expect("validated"))
            .collect();
        let marks = crate::forces::applied::AppliedForces::new(&c.applied_forces, elements)
            .switching_times();
        SpaceModel {
            active: c.is_active(),
            quad_names: c.quads.iter().map(|q| q.name.clone()).collect(),
            quads,
            marks,
            severance: c.severance,
            retrieval: c.retrieval,
            retrieval_stop_m: c
                .retrieval
                .map(|r| r.stop_line_out_m.max(exit_min_length_m))
                .unwrap_or(0.0),
            skip_rope: c
                .skip_rope
                .and_then(|s| crate::config::unit_vector(&s.direction).map(|d| (s.speed_m_s, d))),
        }
    }

    fn edge(&self, quad: usize, edge: usize) -> &Edge {
        &self.quads[quad].edges[edge]
    }

    /// The name of a quad for events.
    pub fn quad_name(&self, q: usize) -> String {
        match self.quad_names.get(q) {
            Some(n) if !n.is_empty() => n.clone(),
            _ => format!("quad {q}"),
        }
    }
}

/// One edge contact (committed state).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActiveContact {
    /// Contact number, 1-based (kept when sliding past a bead).
    pub id: usize,
    /// Quad index.
    pub quad: usize,
    /// Edge index in the quad.
    pub edge: usize,
    /// Element carrying it (global index, 0 = the element at the lead).
    pub element: usize,
    /// The free-side sign of the triple product of its chord (the sign on
    /// the side clear of the edge), from the geometry
    /// ([`Quad::free_side`](crate::contact::Quad::free_side): which side of
    /// the quad's plane the chord's lead end is on); the triple product's
    /// sign before the crossing only where the chord lies in the plane.
    pub side: f64,
    /// Position along the edge, m.
    pub p_m: f64,
    /// Unstretched line between the contact and the element's
    /// follower-side node, m (for all-out deployment, in full-length units).
    pub w_m: f64,
    /// Time it was made, s.
    pub made_s: f64,
    /// A neighbour element took it over (it slid past a bead); its release
    /// is not reported again.
    pub superseded: bool,
}

/// A piece of the line found passing through a panel: it meets the quad's
/// plane more than the quad's thickness inside its edges. The contact
/// model should never let that happen (a crossing of an edge it missed);
/// the run reports it (event `line-through-panel`, summary
/// `time_through_panel_s`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Penetration {
    /// Element (global index from 0) of the piece.
    pub element: usize,
    /// The quad it passes through.
    pub quad: usize,
    /// How far inside the quad's edges it meets the plane, m.
    pub depth_m: f64,
}

/// What a right-hand-side evaluation solved for one contact.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ContactTrial {
    /// Solved position along the edge, m.
    pub p_m: f64,
    /// Solved unstretched line to the follower-side node, m.
    pub w_m: f64,
    /// Load of the tether on the edge, N.
    pub load_n: Vector3<f64>,
    /// Sliding along the edge.
    pub sliding: bool,
    /// Pulled off the end of its edge.
    pub off_edge: bool,
}

/// Discrete space state of a run.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct SpaceMode {
    /// Active contacts, sorted by element, then from the lead side.
    pub contacts: Vec<ActiveContact>,
    /// Elements cut (global index).
    pub cut: Vec<bool>,
    /// Whether the severance has happened.
    pub severed: bool,
    /// Per node and quad (`node * quads + quad`): the side of the quad's
    /// plane the node is on (+1 / −1).
    pub face_side: Vec<f64>,
    /// Index of the next applied-force switching time.
    pub next_mark: usize,
    /// Number of contacts made so far (the last id).
    pub contacts_made: usize,
    /// Contacts released at the last event time: (id, element, quad, edge,
    /// time).
    pub recently_released: Vec<(usize, usize, usize, usize, f64)>,
    /// Retrieval has started.
    pub retrieval_started: bool,
    /// Per node: the quad whose face it rests on (after an impact too slow
    /// to rebound, see [`REST_SPEED_M_S`]).
    pub resting: Vec<Option<usize>>,
    /// Crossings put off: (element, quad, edge) of an element that crossed
    /// an edge at its end node while that node ended the chord over a
    /// contact of its neighbour on the same edge. When that contact is
    /// released the element takes it over.
    pub deferred: Vec<(usize, usize, usize)>,
}

/// A node whose rebound speed off a face would be below this, m/s, comes to
/// rest on the face instead (no endless chatter of ever smaller bounces); it
/// lifts off when the forces on it pull it away from the face or it leaves
/// the quad.
pub const REST_SPEED_M_S: f64 = 1e-3;

impl SpaceMode {
    /// The initial space state for the parameters and initial state `y`.
    pub fn new(p: &Params, y: Option<&[f64]>) -> Self {
        let nodes = p.nodes();
        let q = p.space.quads.len();
        let mut face_side = vec![1.0; nodes * q];
        if let Some(y) = y {
            for i in 0..nodes {
                for (k, quad) in p.space.quads.iter().enumerate() {
                    if quad.signed_distance_m(&pos(y, i)) < 0.0 {
                        face_side[i * q + k] = -1.0;
                    }
                }
            }
        }
        SpaceMode {
            cut: vec![false; p.chain.elements],
            resting: vec![None; nodes],
            face_side,
            ..Default::default()
        }
    }
}

/// Where the chord over a contact crossed its edge's line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChordCrossing {
    /// Within the edge and the chord: the tether swung back off the edge.
    Through,
    /// Beyond an end of the edge: the tether slipped off its corner.
    OffTheEnd,
    /// Beyond the chord's ends (its extension crossed the edge's line): the
    /// contact holds.
    Elsewhere,
}

/// A contact next to a piece shorter than this fraction of its element's
/// rest length slips without friction.
pub const SHORT_PIECE_FRACTION: f64 = 0.02;

/// A contact is released when the chord over it has swung back this many
/// quad thicknesses beyond the edge (hysteresis: a tether lying on a face,
/// one thickness above the edge's line, does not flicker on and off). The
/// price: at release the path over the contact point is longer than the
/// straight chord by about (1.5 t)² / (2 l) for pieces of length l, and that
/// elastic energy is lost; keep the thickness small against the elements.
pub const RELEASE_MARGIN_THICKNESSES: f64 = 1.5;

/// At a sign change of the triple product the lines must meet: their gap,
/// relative to the two lengths, must be below this (else they only turned
/// parallel).
pub const CROSSING_GAP_FRACTION: f64 = 1e-6;

/// Relative tolerance of the bounds test at the ends of a piece and an edge.
pub const BOUNDS_TOLERANCE: f64 = 1e-6;

/// The most contacts at a time over the whole tether.
pub const MAX_CONTACTS: usize = 64;

/// Within this fraction of its element's rest length of a contact point, a
/// node's pull towards it fades smoothly, as `v / sqrt(|v|² + ε²)`: only so
/// that a node exactly at the point gets no direction at all. A bead that
/// reaches the point passes over the edge at an event (see
/// [`BEAD_PASS_FRACTION`]), so it never sees its direction flip; a wider
/// fade would leave a bead just past the point without the pull of the
/// piece it joined (1e-3 put 5 % on the line's acceleration after a pass
/// in `val_space_contact`'s frictionless Atwood machine).
pub const SOFT_DIRECTION_FRACTION: f64 = 1e-9;

/// Within this fraction of the interior element length of a contact point,
/// an interior bead at an end of the chord over the contact lowers the
/// release margin quadratically to zero: a bead the line carries through the
/// contact point releases the contact exactly as it passes, and the contact
/// goes on over the neighbouring element (the line runs through the contact
/// like a rope over a pulley).
pub const BEAD_PASS_FRACTION: f64 = 0.01;

/// A node closer than this many quad thicknesses to a contact point it is
/// carried into does not strike the face (see `carried_into_edge`): a line
/// meeting the face at 12° or more reaches the thickness within this
/// distance of the edge.
pub const CARRIED_REACH_THICKNESSES: f64 = 5.0;

/// `v / sqrt(|v|² + ε²)`: the unit vector of `v`, fading to zero within ε.
#[inline]
pub(crate) fn soft_unit(v: Vector3<f64>, eps: f64) -> Vector3<f64> {
    v / (v.norm_squared() + eps * eps).sqrt()
}

/// The unit vector of `v`, or zero for a zero vector.
#[inline]
pub(crate) fn unit(v: Vector3<f64>) -> Vector3<f64> {
    let n = v.norm();
    if n > 0.0 {
        v / n
    } else {
        Vector3::zeros()
    }
}

/// The run of `list` (sorted by element) on element `e`.
fn element_run(list: &[ActiveContact], e: usize) -> &[ActiveContact] {
    let start = list.partition_point(|c| c.element < e);
    let count = list[start..].partition_point(|c| c.element == e);
    &list[start..start + count]
}

/// The nodes (a, b) of element `e` (global index) in the current mode.
impl TetherOde<'_> {
    pub(crate) fn element_nodes(&self, e: usize) -> (usize, usize) {
        if e == 0 {
            (0, self.first_airborne())
        } else {
            (e, e + 1)
        }
    }

    /// Whether global element `e` is in the air.
    pub(crate) fn element_in_air(&self, e: usize) -> bool {
        e == 0 || e >= self.first_airborne()
    }

    fn w_scale(&self, s: f64) -> f64 {
        match self.p.method {
            Method::AllOut => {
                let l = self.p.config.tether.length_m;
                s.max(super::ALL_OUT_LINE_FLOOR_FRACTION * l) / l
            }
            _ => 1.0,
        }
    }

    /// The spec (rest length, stiffness, damping) of global element `e`.
    fn global_spec(&self, e: usize, s: f64, rate: f64) -> Option<super::ElementSpec> {
        let k = match self.p.method {
            Method::PopOut => {
                if e == 0 {
                    0
                } else {
                    e + 1 - self.first_airborne()
                }
            }
            _ => e,
        };
        self.element(k, s, rate)
    }

    /// The contact solver's view of element `spec` with stiffness and
    /// damping `(k, c)` at state `y` and line out `s`.
    fn contact_element(
        &self,
        y: &[f64],
        spec: &super::ElementSpec,
        (k, c): (f64, f64),
        s: f64,
    ) -> ContactElement {
        ContactElement {
            pa: pos(y, spec.a),
            va: vel(y, spec.a),
            pb: pos(y, spec.b),
            vb: vel(y, spec.b),
            rest_m: spec.rest_m,
            rest_rate_m_s: spec.rest_rate_m_s,
            k_n_m: k,
            c_n_s_m: c,
            w_scale: self.w_scale(s),
        }
    }

    /// Solves every element that carries contacts at state `y` (as the
    /// right-hand side does, [`crate::forces::edge_contact`]) into the
    /// scratch trials.
    fn solve_contacts(&mut self, y: &[f64]) {
        let (s, rate) = self.line_out_at(y);
        let bead_mass = self.bead_mass_at(s);
        let mut trials = std::mem::take(&mut self.scratch.contacts);
        trials.clear();
        trials.resize(self.mode.space.contacts.len(), ContactTrial::default());
        let contacts = &self.mode.space.contacts;
        let mut i = 0;
        while i < contacts.len() {
            let e = contacts[i].element;
            let start = i;
            while i < contacts.len() && contacts[i].element == e {
                i += 1;
            }
            if !self.element_in_air(e) || self.mode.space.cut[e] {
                continue;
            }
            let Some(spec) = self.global_spec(e, s, rate) else {
                continue;
            };
            let kc = self.stiffness_and_damping(&spec, bead_mass);
            let el = self.contact_element(y, &spec, kc, s);
            let mut t = [0.0; MAX_CONTACTS_PER_ELEMENT + 1];
            let mut pts = [Vector3::zeros(); MAX_CONTACTS_PER_ELEMENT + 2];
            solve_element(
                &self.p.space.quads,
                &contacts[start..i],
                &el,
                &mut t,
                &mut pts,
                &mut trials[start..i],
            );
        }
        self.scratch.contacts = trials;
    }

    /// Appends the space events to the active list.
    pub(crate) fn push_space_events(&mut self) {
        let p = self.p;
        let sp = &p.space;
        let mode = &self.mode.space;
        if self.mode.joined {
            return;
        }
        if mode.next_mark < sp.marks.len() {
            self.events.push(EventKind::Mark);
        }
        if let Some(sv) = &sp.severance {
            if !mode.severed {
                if sv.time_s.is_some() {
                    self.events.push(EventKind::SeverTime);
                }
                if sv.breaking_load_n.is_some() {
                    self.events.push(EventKind::SeverLoad);
                }
            }
        }
        if sp.retrieval.is_some() {
            if !mode.retrieval_started {
                self.events.push(EventKind::RetrievalStart);
            } else if self.mode.reel == ReelMode::Retrieving {
                self.events.push(EventKind::RetrievalStop);
                if self.first_airborne() < p.chain.elements {
                    self.events.push(EventKind::Absorb);
                }
            }
        }
        if sp.quads.is_empty() {
            return;
        }
        let n = p.chain.elements;
        // Edge crossings of every free piece of every element in the air.
        for e in 0..n {
            if !self.element_in_air(e) || mode.cut[e] {
                continue;
            }
            let on = element_run(&mode.contacts, e);
            for piece in 0..=on.len() {
                for (q, quad) in sp.quads.iter().enumerate() {
                    for edge in 0..quad.edges.len() {
                        let touches = |c: Option<&ActiveContact>| {
                            c.is_some_and(|c| c.quad == q && c.edge == edge)
                        };
                        let before = piece.checked_sub(1).and_then(|i| on.get(i));
                        if touches(before) || touches(on.get(piece)) {
                            continue;
                        }
                        self.events.push(EventKind::EdgeCross {
                            element: e,
                            piece,
                            quad: q,
                            edge,
                        });
                    }
                }
            }
        }
        for c in 0..mode.contacts.len() {
            self.events.push(EventKind::ContactRelease(c));
        }
        for i in 0..p.nodes() {
            if !self.is_flying(i) || !matches!(p.motion(i), crate::config::EndMotion::Free) {
                continue;
            }
            for q in 0..sp.quads.len() {
                if mode.resting.get(i) == Some(&Some(q)) {
                    continue;
                }
                self.events.push(EventKind::FacePlane { node: i, quad: q });
                self.events.push(EventKind::FaceImpact { node: i, quad: q });
                self.events.push(EventKind::RimImpact { node: i, quad: q });
            }
        }
    }

    /// The ends of piece `piece` of element `e` at state `y` (committed
    /// contact positions).
    pub(crate) fn piece_ends(
        &self,
        y: &[f64],
        e: usize,
        piece: usize,
    ) -> (Vector3<f64>, Vector3<f64>) {
        let (a, b) = self.element_nodes(e);
        let on = self.contacts_of(e);
        let point = |i: usize| -> Vector3<f64> {
            if i == 0 {
                pos(y, a)
            } else if i == on.len() + 1 {
                pos(y, b)
            } else {
                let c = &on[i - 1];
                self.p.space.edge(c.quad, c.edge).point(c.p_m)
            }
        };
        (point(piece), point(piece + 1))
    }

    /// The deepest piece of the line passing through a panel at state `y`
    /// (see [`Penetration`]), if any.
    pub(crate) fn line_through_panel(&self, y: &[f64]) -> Option<Penetration> {
        let quads = &self.p.space.quads;
        let mut worst: Option<Penetration> = None;
        for e in 0..self.p.chain.elements {
            if !self.element_in_air(e) || self.mode.space.cut[e] {
                continue;
            }
            for j in 0..=self.contacts_of(e).len() {
                let (a, b) = self.piece_ends(y, e, j);
                for (k, q) in quads.iter().enumerate() {
                    let Some(d) = q.segment_inset_m(&a, &b) else {
                        continue;
                    };
                    if d > q.thickness_m && worst.is_none_or(|w| d > w.depth_m) {
                        worst = Some(Penetration {
                            element: e,
                            quad: k,
                            depth_m: d,
                        });
                    }
                }
            }
        }
        worst
    }

    /// The contacts of element `e`, from its lead side (the list is sorted
    /// by element: they are one run).
    pub(crate) fn contacts_of(&self, e: usize) -> &[ActiveContact] {
        element_run(&self.mode.space.contacts, e)
    }

    /// The point of the `j`-th contact (from the lead side) of element `e`.
    fn contact_point_of(&self, e: usize, j: usize) -> Option<Vector3<f64>> {
        self.contacts_of(e)
            .get(j)
            .map(|c| self.p.space.edge(c.quad, c.edge).point(c.p_m))
    }

    /// The chord over contact `c` (from the point before it to the point
    /// after it on its element).
    pub(crate) fn chord(&self, y: &[f64], c: usize) -> (Vector3<f64>, Vector3<f64>) {
        let ct = &self.mode.space.contacts[c];
        let first = self
            .mode
            .space
            .contacts
            .iter()
            .position(|x| x.element == ct.element)
            .unwrap_or(c);
        let i = c - first;
        let (a, _) = self.piece_ends(y, ct.element, i);
        let (_, b) = self.piece_ends(y, ct.element, i + 1);
        (a, b)
    }

    /// The interior bead at an end of the chord over contact `c`, nearest to
    /// its point: (node, distance from the point, m).
    pub(crate) fn chord_bead(&self, y: &[f64], c: usize) -> Option<(usize, f64)> {
        let ct = &self.mode.space.contacts[c];
        let x = self.p.space.edge(ct.quad, ct.edge).point(ct.p_m);
        let n = self.p.chain.elements;
        let (na, nb) = self.chord_nodes(c);
        [na, nb]
            .into_iter()
            .flatten()
            .filter(|&i| i != 0 && i != n)
            .map(|i| (i, (pos(y, i) - x).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// Whether node `node` is being carried by the line into a contact
    /// point on quad `quad`: it ends the chord over one of that quad's
    /// contacts, is within [`CARRIED_REACH_THICKNESSES`] thicknesses of the
    /// point and moves within 45° of straight at it. Such a node
    /// comes within the thickness of the face only because the line runs
    /// over the edge there: it rides over the edge (see
    /// [`BEAD_PASS_FRACTION`]) instead of striking the face.
    pub(crate) fn carried_into_edge(&self, y: &[f64], node: usize, quad: usize) -> bool {
        let v = vel(y, node);
        (0..self.mode.space.contacts.len()).any(|c| {
            let ct = &self.mode.space.contacts[c];
            if ct.quad != quad {
                return false;
            }
            let (na, nb) = self.chord_nodes(c);
            if na != Some(node) && nb != Some(node) {
                return false;
            }
            let to = self.p.space.edge(ct.quad, ct.edge).point(ct.p_m) - pos(y, node);
            let near = CARRIED_REACH_THICKNESSES * self.p.space.quads[quad].thickness_m;
            to.norm() <= near && v.dot(&to) > std::f64::consts::FRAC_1_SQRT_2 * v.norm() * to.norm()
        })
    }

    /// The fraction of the release margin that applies to contact `c` at
    /// state `y`: 1, falling quadratically to 0 as an interior bead at an end of
    /// its chord comes within [`BEAD_PASS_FRACTION`] of an element of the
    /// contact point.
    fn bead_margin_factor(&self, y: &[f64], c: usize) -> f64 {
        let r0 = BEAD_PASS_FRACTION * self.p.chain.interior_length_m;
        match self.chord_bead(y, c) {
            // Quadratic: a bead the line carries through the point puts the
            // chord on the free side linearly in its distance, so the event
            // fires as it passes.
            Some((_, r)) if r0 > 0.0 => (r / r0).min(1.0).powi(2),
            _ => 1.0,
        }
    }

    /// The largest tension among the elements the severance watches, N.
    fn watched_tension(&self, y: &[f64]) -> f64 {
        let Some(sv) = &self.p.space.severance else {
            return 0.0;
        };
        let (s, rate) = self.line_out_at(y);
        let bead_mass = self.bead_mass_at(s);
        let mut best = 0.0f64;
        for e in 0..self.p.chain.elements {
            if !self.element_in_air(e) || self.mode.space.cut[e] {
                continue;
            }
            if sv.element.is_some_and(|x| x - 1 != e) {
                continue;
            }
            let Some(spec) = self.global_spec(e, s, rate) else {
                continue;
            };
            let t = if self.mode.space.contacts.iter().any(|c| c.element == e) {
                let (kk, cc) = self.stiffness_and_damping(&spec, bead_mass);
                let start = self
                    .mode
                    .space
                    .contacts
                    .iter()
                    .position(|c| c.element == e)
                    .unwrap();
                let end = start
                    + self.mode.space.contacts[start..]
                        .iter()
                        .take_while(|c| c.element == e)
                        .count();
                let mut tp = [0.0; MAX_CONTACTS_PER_ELEMENT + 1];
                let mut pts = [Vector3::zeros(); MAX_CONTACTS_PER_ELEMENT + 2];
                let mut trials = vec![ContactTrial::default(); end - start];
                let el = self.contact_element(y, &spec, (kk, cc), s);
                let m = solve_element(
                    &self.p.space.quads,
                    &self.mode.space.contacts[start..end],
                    &el,
                    &mut tp,
                    &mut pts,
                    &mut trials,
                );
                tp[..=m].iter().cloned().fold(0.0, f64::max)
            } else {
                self.element_tension(y, &spec, bead_mass).0
            };
            best = best.max(t);
        }
        best
    }

    /// The value of a space event function.
    pub(crate) fn space_event_value(&self, kind: EventKind, t: f64, y: &[f64]) -> f64 {
        let p = self.p;
        let sp = &p.space;
        match kind {
            EventKind::Mark => t - sp.marks[self.mode.space.next_mark],
            EventKind::SeverTime => {
                t - sp.severance.and_then(|s| s.time_s).unwrap_or(f64::INFINITY)
            }
            EventKind::SeverLoad => {
                self.watched_tension(y)
                    - sp.severance
                        .and_then(|s| s.breaking_load_n)
                        .unwrap_or(f64::INFINITY)
            }
            EventKind::RetrievalStart => {
                t - sp
                    .retrieval
                    .map(|r| r.start_time_s)
                    .unwrap_or(f64::INFINITY)
            }
            EventKind::RetrievalStop => y[p.reel_index()] - sp.retrieval_stop_m,
            EventKind::Absorb => {
                let (s, _) = self.line_out_at(y);
                let m = self.first_airborne();
                (s - p.chain.suffix_length_m[m]) - 0.5 * p.exit_min_length_m
            }
            EventKind::EdgeCross {
                element,
                piece,
                quad,
                edge,
            } => {
                let (a, b) = self.piece_ends(y, element, piece);
                side(sp.edge(quad, edge), &a, &b)
            }
            EventKind::ContactRelease(c) => {
                // The chord's signed distance from the edge's line (the
                // triple product over |E| |chord|), released once it is
                // RELEASE_MARGIN_THICKNESSES quad thicknesses on the free side.
                let ct = &self.mode.space.contacts[c];
                let (a, b) = self.chord(y, c);
                let edge = sp.edge(ct.quad, ct.edge);
                let norm = edge.length_m * (b - a).norm();
                let d = if norm > 0.0 {
                    ct.side * side(edge, &a, &b) / norm
                } else {
                    0.0
                };
                d - RELEASE_MARGIN_THICKNESSES
                    * sp.quads[ct.quad].thickness_m
                    * self.bead_margin_factor(y, c)
            }
            EventKind::FacePlane { node, quad } => sp.quads[quad].signed_distance_m(&pos(y, node)),
            EventKind::FaceImpact { node, quad } => {
                let q = &sp.quads[quad];
                let s = self.mode.space.face_side[node * sp.quads.len() + quad];
                s * q.signed_distance_m(&pos(y, node)) - q.thickness_m
            }
            EventKind::RimImpact { node, quad } => sp.quads[quad].slab_depth_m(&pos(y, node)),
            _ => unreachable!("not a space event"),
        }
    }

    /// Commits the contact state solved at the end of an accepted step
    /// (state `y`, whose right-hand side was the last one evaluated) and
    /// returns the indices of contacts pulled off their edges.
    pub(crate) fn commit_contacts(&mut self, y: &[f64]) -> Vec<usize> {
        if self.mode.space.contacts.is_empty() {
            return Vec::new();
        }
        self.solve_contacts(y);
        let mut off = Vec::new();
        for (i, (c, tr)) in self
            .mode
            .space
            .contacts
            .iter_mut()
            .zip(&self.scratch.contacts)
            .enumerate()
        {
            c.p_m = tr.p_m;
            c.w_m = tr.w_m;
            if tr.off_edge {
                off.push(i);
            }
        }
        // Keep the order along each element (two contacts may have slipped
        // past each other).
        let sorted = self.mode.space.contacts.windows(2).all(|w| {
            w[0].element < w[1].element || (w[0].element == w[1].element && w[0].w_m >= w[1].w_m)
        });
        if !sorted && off.is_empty() {
            self.mode
                .space
                .contacts
                .sort_by(|a, b| a.element.cmp(&b.element).then(b.w_m.total_cmp(&a.w_m)));
        }
        off
    }

    /// Resting nodes that lift off at state `y` (the last evaluation did
    /// not push them into their face, or they left the quad); clears them.
    pub(crate) fn lift_resting(&mut self, y: &[f64]) -> Vec<usize> {
        let mut lifted = Vec::new();
        for i in 0..self.mode.space.resting.len() {
            if let Some(q) = self.mode.space.resting[i] {
                let inside = self.p.space.quads[q].contains_projection(&pos(y, i));
                if !self.scratch.pushing[i] || !inside {
                    self.mode.space.resting[i] = None;
                    lifted.push(i);
                }
            }
        }
        lifted
    }

    /// Holds the nodes still resting on a face on its surface: a node that
    /// has sunk below it or moves into it within a step (its push flipped
    /// away and back) is put back on the surface with its velocity into the
    /// face removed. Returns whether any was (the state changed).
    pub(crate) fn settle_resting(&self, y: &mut [f64]) -> bool {
        let mut changed = false;
        let nq = self.p.space.quads.len();
        for i in 0..self.mode.space.resting.len() {
            let Some(q) = self.mode.space.resting[i] else {
                continue;
            };
            let quad = &self.p.space.quads[q];
            let n_out = quad.normal * self.mode.space.face_side[i * nq + q];
            let x = pos(y, i);
            let v = vel(y, i);
            let d = n_out.dot(&x) - n_out.dot(&quad.normal) * quad.offset_m;
            let v_in = v.dot(&n_out).min(0.0);
            let sunk = d < quad.thickness_m * (1.0 - 1e-9);
            if sunk || v_in < -1e-9 {
                if sunk {
                    super::set_pos(y, i, &(x + n_out * (quad.thickness_m - d)));
                }
                super::set_vel(y, i, &(v - n_out * v_in));
                changed = true;
            }
        }
        changed
    }

    /// Whether any node rests on a face.
    pub fn any_resting(&self) -> bool {
        self.mode.space.resting.iter().any(|r| r.is_some())
    }

    /// The contact loads solved by the last right-hand side: (contact,
    /// trial) pairs.
    pub fn contact_trials(&self) -> impl Iterator<Item = (&ActiveContact, &ContactTrial)> {
        self.mode
            .space
            .contacts
            .iter()
            .zip(self.scratch.contacts.iter())
    }

    /// Makes a contact of piece `piece` of element `e` with an edge at state
    /// `y` if the crossing lies within both (eqs. 8–9). `before` is the sign
    /// of the triple product before the crossing. Returns the new contact.
    pub(crate) fn try_make_contact(
        &mut self,
        y: &[f64],
        (e, piece): (usize, usize),
        (quad, edge): (usize, usize),
        before: f64,
        t: f64,
    ) -> Option<ActiveContact> {
        let p = self.p;
        let (a, b) = self.piece_ends(y, e, piece);
        let ed = *p.space.edge(quad, edge);
        let cl = closest(&ed, &a, &b)?;
        // Eqs. 8–9, with a hair of tolerance at the ends: a bead passing
        // over the edge is exactly at the end of its piece.
        let tol = Closest {
            p_m: cl.p_m.clamp(0.0, ed.length_m),
            q_fraction: cl.q_fraction.clamp(0.0, 1.0),
            gap_m: cl.gap_m,
        };
        let slack = (cl.q_fraction - tol.q_fraction).abs() <= BOUNDS_TOLERANCE
            && (cl.p_m - tol.p_m).abs() <= BOUNDS_TOLERANCE * ed.length_m;
        // The sign also changes when the lines become parallel without
        // meeting: a crossing needs the lines to meet.
        let reach = ed.length_m + (b - a).norm();
        if !(within_bounds(&ed, &cl) || slack) || cl.gap_m > CROSSING_GAP_FRACTION * reach {
            return None;
        }
        // A piece that ends at a contact point touches the lines of the
        // other edges through that point (a contact at a corner): that is
        // not a crossing.
        // A piece that crosses the edge's line at its end node, where that
        // node ends the chord over a contact of another element on the
        // same edge, is collinear with that chord's neighbour: the bead is
        // at the contact point, and that contact's release hands it over.
        let (na, nb) = self.element_nodes(e);
        let count = self.contacts_of(e).len();
        let near_pass = BEAD_PASS_FRACTION * p.chain.interior_length_m;
        let q = cl.q_fraction.clamp(0.0, 1.0);
        let piece_len = (b - a).norm();
        let end_node = if piece == 0 && q * piece_len <= near_pass {
            Some(na)
        } else if piece == count && (1.0 - q) * piece_len <= near_pass {
            Some(nb)
        } else {
            None
        };
        if let Some(node) = end_node {
            let held = (0..self.mode.space.contacts.len()).any(|i| {
                let o = &self.mode.space.contacts[i];
                let (ca, cb) = self.chord_nodes(i);
                o.element != e
                    && o.quad == quad
                    && o.edge == edge
                    && (ca == Some(node) || cb == Some(node))
            });
            if held {
                if !self.mode.space.deferred.contains(&(e, quad, edge)) {
                    self.mode.space.deferred.push((e, quad, edge));
                }
                return None;
            }
        }
        let x_new = ed.point(cl.p_m.clamp(0.0, ed.length_m));
        let start = piece
            .checked_sub(1)
            .and_then(|j| self.contact_point_of(e, j));
        let end = self.contact_point_of(e, piece);
        if [start, end]
            .into_iter()
            .flatten()
            .any(|x| (x - x_new).norm() <= BOUNDS_TOLERANCE * reach)
        {
            return None;
        }
        // The free side from the geometry (which side of the quad's plane
        // the piece's lead end is on). A piece that crossed the edge's line
        // from the quad's side was passing through the quad and is coming
        // out of it: no contact.
        let geometric = p.space.quads[quad].free_side(&a, &b);
        if geometric != 0.0 && before != 0.0 && geometric != before.signum() {
            return None;
        }
        let side0 = if geometric != 0.0 {
            geometric
        } else if before != 0.0 {
            before.signum()
        } else {
            1.0
        };
        self.make_contact_at(y, (e, piece), (quad, edge), &cl, side0, t)
    }

    /// Settles the crossings put off at an end node held by a neighbour's
    /// contact (see [`TetherOde::try_make_contact`]) that the neighbour's
    /// release has not handed over: where a piece of that element now
    /// passes through the quad (the node left the contact point onto the
    /// face instead of passing over the edge), the element wraps the edge
    /// too and the contact is made now, at the edge's point closest to the
    /// piece. Returns the contacts made.
    pub(crate) fn resolve_deferred(&mut self, y: &[f64], t: f64) -> Vec<ActiveContact> {
        let mut made = Vec::new();
        let mut i = 0;
        while i < self.mode.space.deferred.len() {
            let (e, quad, edge) = self.mode.space.deferred[i];
            if e >= self.p.chain.elements || !self.element_in_air(e) || self.mode.space.cut[e] {
                self.mode.space.deferred.remove(i);
                continue;
            }
            let q = &self.p.space.quads[quad];
            let ed = q.edges[edge];
            let mut contact = None;
            for j in 0..=self.contacts_of(e).len() {
                let (a, b) = self.piece_ends(y, e, j);
                if !q.segment_passes_through(&a, &b, 0.0) {
                    continue;
                }
                let (Some(cl), sign) = (closest(&ed, &a, &b), q.free_side(&a, &b)) else {
                    continue;
                };
                if sign == 0.0 {
                    continue;
                }
                contact = self.make_contact_at(y, (e, j), (quad, edge), &cl, sign, t);
                if contact.is_some() {
                    break;
                }
            }
            if let Some(c) = contact {
                made.push(c);
                self.mode.space.deferred.remove(i);
            } else {
                i += 1;
            }
        }
        made
    }

    /// Makes a contact of piece `piece` of element `e` on an edge at the
    /// closest point `cl` (clamped to the edge and the piece), with free
    /// side `side0`. Returns the new contact.
    fn make_contact_at(
        &mut self,
        y: &[f64],
        (e, piece): (usize, usize),
        (quad, edge): (usize, usize),
        cl: &Closest,
        side0: f64,
        t: f64,
    ) -> Option<ActiveContact> {
        let p = self.p;
        let ed = *p.space.edge(quad, edge);
        let q = cl.q_fraction.clamp(0.0, 1.0);
        let on = self.contacts_of(e);
        if self.mode.space.contacts.len() >= MAX_CONTACTS || on.len() >= MAX_CONTACTS_PER_ELEMENT {
            return None;
        }
        let (s, rate) = self.line_out_at(y);
        let spec = self.global_spec(e, s, rate)?;
        let scale = self.w_scale(s);
        // Unstretched line at the ends of the piece, measured from node b.
        let w_start = if piece == 0 {
            spec.rest_m / scale
        } else {
            on[piece - 1].w_m
        };
        let w_end = if piece == on.len() {
            0.0
        } else {
            on[piece].w_m
        };
        let w = w_end + (1.0 - q) * (w_start - w_end);
        self.mode.space.contacts_made += 1;
        let c = ActiveContact {
            id: self.mode.space.contacts_made,
            quad,
            edge,
            element: e,
            side: side0,
            p_m: cl.p_m.clamp(0.0, ed.length_m),
            w_m: w,
            made_s: t,
            superseded: false,
        };
        self.insert_contact(c);
        Some(c)
    }

    /// Classifies the crossing of contact `c`'s chord with its edge's line
    /// at state `y` (eqs. 8–9 on the chord).
    pub(crate) fn chord_crossing(&self, y: &[f64], c: usize) -> ChordCrossing {
        let ct = &self.mode.space.contacts[c];
        let edge = self.p.space.edge(ct.quad, ct.edge);
        let (a, b) = self.chord(y, c);
        let Some(cl) = closest(edge, &a, &b) else {
            return ChordCrossing::Elsewhere;
        };
        // The release fires with the chord RELEASE_MARGIN_THICKNESSES
        // thicknesses past the edge's line (in the triple product's measure
        // d sin φ); a larger gap means the lines only turned parallel.
        let chord = b - a;
        let sin = edge.unit.cross(&chord).norm() / chord.norm().max(1e-300);
        let allowed = (RELEASE_MARGIN_THICKNESSES + 1.0) * self.p.space.quads[ct.quad].thickness_m
            / sin.max(1e-3)
            + CROSSING_GAP_FRACTION * (edge.length_m + chord.norm());
        if cl.gap_m > allowed {
            return ChordCrossing::Elsewhere;
        }
        let q_ok = (-BOUNDS_TOLERANCE..=1.0 + BOUNDS_TOLERANCE).contains(&cl.q_fraction);
        let p_ok = (-BOUNDS_TOLERANCE * edge.length_m..=edge.length_m * (1.0 + BOUNDS_TOLERANCE))
            .contains(&cl.p_m);
        match (q_ok, p_ok) {
            (true, true) => ChordCrossing::Through,
            (true, false) => ChordCrossing::OffTheEnd,
            _ => ChordCrossing::Elsewhere,
        }
    }

    /// Contact `c` has slid to an end of its edge and off it. If the chord
    /// over it still passes through its quad, the line wraps the edge that
    /// meets this one at that corner: the contact moves there (same id and
    /// line split, at the corner) and the new edge's index is returned.
    /// Otherwise (or if a neighbouring contact of the element already holds
    /// that edge) `None`: the contact is released.
    pub(crate) fn turn_corner(&mut self, y: &[f64], c: usize) -> Option<usize> {
        let ct = self.mode.space.contacts[c];
        let quad = &self.p.space.quads[ct.quad];
        let edge = &quad.edges[ct.edge];
        let tol = BOUNDS_TOLERANCE * edge.length_m;
        let k = quad.edges.len();
        let (next_edge, at_start) = if ct.p_m >= edge.length_m - tol {
            ((ct.edge + 1) % k, true)
        } else if ct.p_m <= tol {
            ((ct.edge + k - 1) % k, false)
        } else {
            return None;
        };
        let (a, b) = self.chord(y, c);
        if !quad.segment_passes_through(&a, &b, tol) {
            return None;
        }
        let list = &self.mode.space.contacts;
        let neighbour_holds = |i: Option<usize>| {
            i.and_then(|i| list.get(i)).is_some_and(|o| {
                o.element == ct.element && o.quad == ct.quad && o.edge == next_edge
            })
        };
        if neighbour_holds(c.checked_sub(1)) || neighbour_holds(Some(c + 1)) {
            return None;
        }
        let new = &quad.edges[next_edge];
        let s = side(new, &a, &b);
        if s == 0.0 {
            return None;
        }
        let geometric = quad.free_side(&a, &b);
        let ct = &mut self.mode.space.contacts[c];
        ct.edge = next_edge;
        ct.p_m = if at_start { 0.0 } else { new.length_m };
        // The chord lies on the wrapped side of the new edge too.
        ct.side = if geometric != 0.0 {
            geometric
        } else {
            -s.signum()
        };
        Some(next_edge)
    }

    /// The nodes at the ends of the chord over contact `c`: `Some(node)` where
    /// the chord ends at a node (the first / last contact of its element).
    pub(crate) fn chord_nodes(&self, c: usize) -> (Option<usize>, Option<usize>) {
        let ct = &self.mode.space.contacts[c];
        let (a, b) = self.element_nodes(ct.element);
        let first = c == 0 || self.mode.space.contacts[c - 1].element != ct.element;
        let last = c + 1 == self.mode.space.contacts.len()
            || self.mode.space.contacts[c + 1].element != ct.element;
        (first.then_some(a), last.then_some(b))
    }

    /// Continues contact `old` (just removed) on element `next`, beyond the
    /// bead it slid past (`at_lead_end`: the bead is `next`'s lead-side
    /// node). `y` is the state now. The line runs on over the same edge
    /// point; the new contact's `side` is that of its own chord's geometry
    /// (the same as before while the line's ends stay on their sides of the
    /// quad's plane).
    pub(crate) fn hand_over_contact(
        &mut self,
        y: &[f64],
        old: &ActiveContact,
        next: usize,
        at_lead_end: bool,
        t: f64,
    ) -> bool {
        let p = self.p;
        let (s, rate) = self.line_out_at(y);
        let Some(spec) = self.global_spec(next, s, rate) else {
            return false;
        };
        let scale = self.w_scale(s);
        let edge = *p.space.edge(old.quad, old.edge);
        let x = edge.point(old.p_m);
        let (na, nb) = self.element_nodes(next);
        let (pa, pb) = (pos(y, na), pos(y, nb));
        let len = (pb - pa).norm().max(1e-300);
        // Equal strain on both sides of the new contact point.
        let w = if at_lead_end {
            spec.rest_m / scale * (1.0 - (pa - x).norm() / len).clamp(0.0, 1.0)
        } else {
            spec.rest_m / scale * ((pb - x).norm() / len).clamp(0.0, 1.0)
        };
        let c = ActiveContact {
            id: old.id,
            quad: old.quad,
            edge: old.edge,
            element: next,
            side: old.side,
            p_m: old.p_m,
            w_m: w,
            made_s: t,
            superseded: false,
        };
        let i = self.insert_contact(c);
        // The free side from the new chord's geometry.
        let (a, b) = self.chord(y, i);
        let g = p.space.quads[old.quad].free_side(&a, &b);
        if g != 0.0 {
            self.mode.space.contacts[i].side = g;
        }
        true
    }

    /// The signed distance of the chord `s0 → s1` (oriented from the lead)
    /// from the edge of contact `c`'s kind (quad, edge, side), m: positive
    /// on the free side, negative on the wrapped side. The free side is that
    /// of the chord's own geometry ([`Quad::free_side`]), `c.side` only
    /// where the chord lies in the quad's plane.
    ///
    /// [`Quad::free_side`]: crate::contact::Quad::free_side
    pub(crate) fn chord_side_m(
        &self,
        c: &ActiveContact,
        s0: &Vector3<f64>,
        s1: &Vector3<f64>,
    ) -> f64 {
        let edge = self.p.space.edge(c.quad, c.edge);
        let norm = edge.length_m * (s1 - s0).norm();
        let g = self.p.space.quads[c.quad].free_side(s0, s1);
        let sign = if g != 0.0 { g } else { c.side };
        if norm > 0.0 {
            sign * side(edge, s0, s1) / norm
        } else {
            0.0
        }
    }

    /// Inserts a contact in order (element, then from the lead side).
    /// Returns its index.
    pub(crate) fn insert_contact(&mut self, c: ActiveContact) -> usize {
        let list = &mut self.mode.space.contacts;
        let at = list
            .iter()
            .position(|x| x.element > c.element || (x.element == c.element && x.w_m < c.w_m))
            .unwrap_or(list.len());
        list.insert(at, c);
        at
    }

    /// Contacts on element `from` move to element `to` with `w += shift_m`
    /// (bead absorption merges the exit element with the next one).
    pub(crate) fn move_contacts(&mut self, from: usize, to: usize, shift_m: f64) {
        let mut moved: Vec<ActiveContact> = Vec::new();
        self.mode.space.contacts.retain(|c| {
            if c.element == from {
                moved.push(*c);
                false
            } else {
                true
            }
        });
        for mut c in moved {
            c.element = to;
            c.w_m += shift_m;
            self.insert_contact(c);
        }
    }

    /// Bead release (pop-out) splits the exit element at bead `j`: contacts
    /// within the new element `j` (w < its rest length) move to it; the rest
    /// stay on the exit element with `w` reduced by that length.
    pub(crate) fn split_exit_contacts(&mut self, j: usize) {
        let l = self.p.chain.rest_length_m[j];
        let list = std::mem::take(&mut self.mode.space.contacts);
        for mut c in list {
            if c.element == 0 {
                if c.w_m < l {
                    c.element = j;
                } else {
                    c.w_m -= l;
                }
            }
            self.insert_contact(c);
        }
    }

    /// Line out and rate at state `y` (see `line_out`).
    pub(crate) fn line_out_at(&self, y: &[f64]) -> (f64, f64) {
        self.line_out(y)
    }

    /// Bead mass at line out `s`.
    pub(crate) fn bead_mass_at(&self, s: f64) -> f64 {
        self.bead_mass(s)
    }
}
