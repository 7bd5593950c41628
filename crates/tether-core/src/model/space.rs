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

use super::{pos, vel, Method, Params, TetherOde};
use crate::config::{ContactParameters, RetrievalConfig, SeveranceConfig, SpaceConfig};
pub(crate) use crate::contact::state::unit;
pub use crate::contact::state::{ActiveContact, ContactTrial};
use crate::contact::wrap::MAX_CONTACTS_PER_ELEMENT;
use crate::contact::{Edge, Quad};
use crate::forces::edge_contact::{solve_element, ContactElement};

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
    /// The contact model's tolerances.
    pub contact: ContactParameters,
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
            contact: c.contact,
            skip_rope: c
                .skip_rope
                .and_then(|s| crate::config::unit_vector(&s.direction).map(|d| (s.speed_m_s, d))),
        }
    }

    pub(crate) fn edge(&self, quad: usize, edge: usize) -> &Edge {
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
    /// to rebound, see [`ContactParameters::rest_speed_m_s`]).
    pub resting: Vec<Option<usize>>,
    /// Crossings put off: (element, quad, edge) of an element that crossed
    /// an edge at its end node while that node ended the chord over a
    /// contact of its neighbour on the same edge. When that contact is
    /// released the element takes it over.
    pub deferred: Vec<(usize, usize, usize)>,
    /// A cut triggered by contact or proximity (`[severance]` `on_contact`,
    /// `proximity`) and waiting for the cutter's delay: when it happens, s,
    /// and what triggered it.
    #[serde(default)]
    pub sever_pending: Option<(f64, String)>,
}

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

/// The run of `list` (sorted by element) on element `e`.
pub(crate) fn element_run(list: &[ActiveContact], e: usize) -> &[ActiveContact] {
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

    pub(crate) fn w_scale(&self, s: f64) -> f64 {
        match self.p.method {
            Method::AllOut => {
                let l = self.p.config.tether.length_m;
                s.max(super::ALL_OUT_LINE_FLOOR_FRACTION * l) / l
            }
            _ => 1.0,
        }
    }

    /// The spec (rest length, stiffness, damping) of global element `e`.
    pub(crate) fn global_spec(&self, e: usize, s: f64, rate: f64) -> Option<super::ElementSpec> {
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
    pub(crate) fn contact_element(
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
            short_piece_fraction: self.p.space.contact.short_piece_fraction,
            soft_direction_fraction: self.p.space.contact.soft_direction_fraction,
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

    /// The contacts of element `e`, from its lead side (the list is sorted
    /// by element: they are one run).
    pub(crate) fn contacts_of(&self, e: usize) -> &[ActiveContact] {
        element_run(&self.mode.space.contacts, e)
    }

    /// The point of the `j`-th contact (from the lead side) of element `e`.
    pub(crate) fn contact_point_of(&self, e: usize, j: usize) -> Option<Vector3<f64>> {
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

    /// Line out and rate at state `y` (see `line_out`).
    pub(crate) fn line_out_at(&self, y: &[f64]) -> (f64, f64) {
        self.line_out(y)
    }

    /// Bead mass at line out `s`.
    pub(crate) fn bead_mass_at(&self, s: f64) -> f64 {
        self.bead_mass(s)
    }
}

/// The wrap of the line around one structure edge at one instant (see
/// [`crate::contact::entangle`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeWrap {
    /// Quad index.
    pub quad: usize,
    /// Edge index in the quad.
    pub edge: usize,
    /// Signed wrap angle of the line around the edge (the sum of the line's
    /// turns at its contacts on the edge, about the edge's unit vector), rad.
    pub wrap_rad: f64,
}

/// Why the line counts as entangled (the threshold in `docs/space.md`,
/// *Entanglement*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Entanglement {
    /// The line wraps one edge by at least the threshold.
    Wrapped(EdgeWrap),
    /// The line touches two edges that share no corner at once: (quad,
    /// edge) of each, and the later time either contact was made, s.
    TwoEdges((usize, usize), (usize, usize), f64),
}

impl TetherOde<'_> {
    /// The wrap of the line around every edge it touches at state `y`
    /// (committed contacts, superseded ones left out: the line's turn at a
    /// contact handed past a bead is counted once), in order of first
    /// contact in the list.
    pub(crate) fn edge_wraps(&self, y: &[f64]) -> Vec<EdgeWrap> {
        let mut out: Vec<EdgeWrap> = Vec::new();
        for (i, c) in self.mode.space.contacts.iter().enumerate() {
            if c.superseded {
                continue;
            }
            let (a, b) = self.chord(y, i);
            let edge = self.p.space.edge(c.quad, c.edge);
            let th = crate::contact::turn_angle_rad(edge, &a, &edge.point(c.p_m), &b);
            match out
                .iter_mut()
                .find(|w| w.quad == c.quad && w.edge == c.edge)
            {
                Some(w) => w.wrap_rad += th,
                None => out.push(EdgeWrap {
                    quad: c.quad,
                    edge: c.edge,
                    wrap_rad: th,
                }),
            }
        }
        out
    }

    /// Whether the line is entangled with the structure at state `y`, whose
    /// edge wraps are `wraps` ([`TetherOde::edge_wraps`]), with the wrap
    /// threshold `threshold_rad`.
    pub(crate) fn entanglement(
        &self,
        wraps: &[EdgeWrap],
        threshold_rad: f64,
    ) -> Option<Entanglement> {
        if let Some(w) = wraps
            .iter()
            .filter(|w| w.wrap_rad.abs() >= threshold_rad)
            .max_by(|a, b| a.wrap_rad.abs().total_cmp(&b.wrap_rad.abs()))
        {
            return Some(Entanglement::Wrapped(*w));
        }
        let live: Vec<&ActiveContact> = self
            .mode
            .space
            .contacts
            .iter()
            .filter(|c| !c.superseded)
            .collect();
        for (i, a) in live.iter().enumerate() {
            for b in &live[i + 1..] {
                let (ea, eb) = (
                    self.p.space.edge(a.quad, a.edge),
                    self.p.space.edge(b.quad, b.edge),
                );
                if !crate::contact::edges_adjacent(ea, eb) {
                    return Some(Entanglement::TwoEdges(
                        (a.quad, a.edge),
                        (b.quad, b.edge),
                        a.made_s.max(b.made_s),
                    ));
                }
            }
        }
        None
    }
}
