//! Edge contacts: the tether wrapping the edges of the structure's quads
//! (the collision Note, System 2; the contact model is described in
//! `docs/space.md` and the solver in [`crate::contact`]).
//!
//! A contact lives on one element and holds, as committed state changed
//! only between accepted steps, its position along its edge and the
//! unstretched line beyond it (`model::space::ActiveContact`); the
//! right-hand side solves each element with contacts from that state.
//!
//! Events, watched once the bodies are apart:
//! - `EdgeCross { element, piece, quad, edge }`, for every free piece of
//!   every element in the air and every quad edge it does not already
//!   touch: the Note's triple product "Dir" of the edge and the piece,
//!   g = ((E₁ − a) × (E₀ − a))·(b − a) for the edge E₀E₁ and the piece ab
//!   ([`side`]), either direction. At a sign change the
//!   contact is made if the lines meet within both the piece and the edge
//!   (eqs. 8–9, [`TetherOde::try_make_contact`]); a crossing at an end node
//!   held by a neighbour's contact on the same edge is put off (a deferred
//!   crossing), and a new contact next to a neighbour's at their shared bead
//!   is that contact sliding past the bead.
//! - `ContactRelease(i)`, for every active contact: the chord over it
//!   (from the point before it to the point after it) swings back over the
//!   edge's line, g = signed distance of the chord from the edge (the triple
//!   product over |E| |chord|) minus a release margin of
//!   `release_margin_thicknesses` quad thicknesses (lowered quadratically
//!   to zero as a bead at the chord's end reaches the contact point),
//!   rising. Classified by [`TetherOde::chord_crossing`]: swung back through
//!   the edge (released, or handed over to the element beyond a bead that
//!   slid past the point), off the end of the edge (the contact turns the
//!   corner onto the next edge if the chord still passes through the quad,
//!   else it is released), or elsewhere (only the free side is corrected).
//!
//! After every point the run reaches: the time in contact is counted, the
//! line is checked for a piece passing through a panel (event
//! `line-through-panel`, summary `time_through_panel_s`), the contacts'
//! solved state is committed (a contact pulled off the end of its edge turns
//! the corner or is released: slide-off) and crossings put off whose element
//! now passes through the quad are made.

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::Feature;
use super::RunState;
use crate::contact::wrap::MAX_CONTACTS_PER_ELEMENT;
use crate::contact::{closest, side, within_bounds, Closest};
use crate::integrator::{Direction, StepOutcome};
use crate::model::space::{
    element_run, unit, ActiveContact, ChordCrossing, Entanglement, Penetration,
};
use crate::model::{node_name, pos, set_pos, set_vel, vel, EventKind, TetherOde};
use crate::output::{Event, EventName, Observer};

/// Contacts of the line with the quads' edges: made, released, handed over
/// past a bead, turned round a corner, slid off.
#[derive(Debug, Clone, Copy)]
pub(crate) struct EdgeContacts;

impl Feature for EdgeContacts {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        let p = ode.p;
        let sp = &p.space;
        let mode = &ode.mode.space;
        if ode.mode.joined || sp.quads.is_empty() {
            return;
        }
        let n = p.chain.elements;
        // Edge crossings of every free piece of every element in the air.
        for e in 0..n {
            if !ode.element_in_air(e) || mode.cut[e] {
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
                        events.push(EventKind::EdgeCross {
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
            events.push(EventKind::ContactRelease(c));
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        matches!(
            kind,
            EventKind::EdgeCross { .. } | EventKind::ContactRelease(_)
        )
    }

    fn value(&self, ode: &TetherOde<'_>, kind: EventKind, _t: f64, y: &[f64]) -> f64 {
        let sp = &ode.p.space;
        match kind {
            EventKind::EdgeCross {
                element,
                piece,
                quad,
                edge,
            } => {
                let (a, b) = ode.piece_ends(y, element, piece);
                side(&sp.quads[quad].edges[edge], &a, &b)
            }
            EventKind::ContactRelease(c) => {
                // The chord's signed distance from the edge's line (the
                // triple product over |E| |chord|), released once it is
                // release_margin_thicknesses quad thicknesses on the free side.
                let ct = &ode.mode.space.contacts[c];
                let (a, b) = ode.chord(y, c);
                let edge = &sp.quads[ct.quad].edges[ct.edge];
                let norm = edge.length_m * (b - a).norm();
                let d = if norm > 0.0 {
                    ct.side * side(edge, &a, &b) / norm
                } else {
                    0.0
                };
                d - sp.contact.release_margin_thicknesses
                    * sp.quads[ct.quad].thickness_m
                    * ode.bead_margin_factor(y, c)
            }
            _ => unreachable!("not an edge-contact event: {kind:?}"),
        }
    }

    fn direction(&self, kind: EventKind) -> Direction {
        match kind {
            EventKind::EdgeCross { .. } => Direction::Either,
            _ => Direction::Rising,
        }
    }

    fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        run.apply_edge_event(ode, kind, t, obs);
    }

    /// The time in contact, and a piece of the line passing through a
    /// panel.
    fn at_point(&self, ode: &TetherOde<'_>, run: &mut RunState, t: f64, obs: &mut dyn Observer) {
        if !ode.mode.space.contacts.is_empty() {
            run.tracker.s.time_in_contact_s += t - run.last_point_s;
        }
        run.check_through_panel(ode, t, obs);
        run.track_entanglement(ode, t, obs);
    }

    /// Commits the contacts' solved state (those pulled off their edges are
    /// released or turn a corner), then, at the end of a step not cut by an
    /// event, makes the crossings put off whose element now passes through
    /// the quad.
    fn after_point(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        outcome: StepOutcome,
        t: f64,
        obs: &mut dyn Observer,
    ) -> bool {
        if !ode.mode.space.contacts.is_empty() {
            let y = std::mem::take(&mut run.ybuf);
            let off = ode.commit_contacts(&y);
            run.ybuf = y;
            if !off.is_empty() {
                run.release_contacts(ode, &off, t, SLID_OFF, obs);
                return true;
            }
        }
        !ode.mode.space.deferred.is_empty()
            && !matches!(outcome, StepOutcome::Event { .. })
            && run.resolve_deferred(ode, t, obs)
    }

    /// After the faces' resting nodes (a node lifted or put back restarts
    /// the step before the contacts are committed).
    fn after_point_rank(&self) -> u8 {
        1
    }

    fn coincident(&self) -> bool {
        true
    }
}

fn fmt_point(x: &Vector3<f64>) -> String {
    format!("({:.4}, {:.4}, {:.4}) m", x.x, x.y, x.z)
}

/// The reason given when a contact's chord crosses back over its edge.
pub(crate) const SWUNG_BACK: &str = "the tether swung back";

/// The reason given when a contact is pulled off the end of its edge at the
/// end of a step.
pub(crate) const SLID_OFF: &str = "slid off the edge";

/// The reason given when the chord over a contact swings past the end of
/// its edge.
const SLID_OFF_THE_END: &str = "slid off the end of the edge";

impl TetherOde<'_> {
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
    /// contacts, is within [`carried_reach_thicknesses`](crate::config::ContactParameters::carried_reach_thicknesses) thicknesses of the
    /// point and moves within 45° of straight at it. Such a node
    /// comes within the thickness of the face only because the line runs
    /// over the edge there: it rides over the edge (see
    /// [`bead_pass_fraction`](crate::config::ContactParameters::bead_pass_fraction)) instead of striking the face.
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
            let near = self.p.space.contact.carried_reach_thicknesses
                * self.p.space.quads[quad].thickness_m;
            to.norm() <= near && v.dot(&to) > std::f64::consts::FRAC_1_SQRT_2 * v.norm() * to.norm()
        })
    }

    /// The fraction of the release margin that applies to contact `c` at
    /// state `y`: 1, falling quadratically to 0 as an interior bead at an end of
    /// its chord comes within [`bead_pass_fraction`](crate::config::ContactParameters::bead_pass_fraction) of an element of the
    /// contact point.
    fn bead_margin_factor(&self, y: &[f64], c: usize) -> f64 {
        let r0 = self.p.space.contact.bead_pass_fraction * self.p.chain.interior_length_m;
        match self.chord_bead(y, c) {
            // Quadratic: a bead the line carries through the point puts the
            // chord on the free side linearly in its distance, so the event
            // fires as it passes.
            Some((_, r)) if r0 > 0.0 => (r / r0).min(1.0).powi(2),
            _ => 1.0,
        }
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
        let cp = &self.p.space.contact;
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
        let slack = (cl.q_fraction - tol.q_fraction).abs() <= cp.bounds_tolerance
            && (cl.p_m - tol.p_m).abs() <= cp.bounds_tolerance * ed.length_m;
        // The sign also changes when the lines become parallel without
        // meeting: a crossing needs the lines to meet.
        let reach = ed.length_m + (b - a).norm();
        if !(within_bounds(&ed, &cl) || slack) || cl.gap_m > cp.crossing_gap_fraction * reach {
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
        let near_pass = cp.bead_pass_fraction * p.chain.interior_length_m;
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
            .any(|x| (x - x_new).norm() <= cp.bounds_tolerance * reach)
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
        if self.mode.space.contacts.len() >= self.p.space.contact.max_contacts
            || on.len() >= MAX_CONTACTS_PER_ELEMENT
        {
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
        let cp = &self.p.space.contact;
        let ct = &self.mode.space.contacts[c];
        let edge = self.p.space.edge(ct.quad, ct.edge);
        let (a, b) = self.chord(y, c);
        let Some(cl) = closest(edge, &a, &b) else {
            return ChordCrossing::Elsewhere;
        };
        // The release fires with the chord release_margin_thicknesses
        // thicknesses past the edge's line (in the triple product's measure
        // d sin φ); a larger gap means the lines only turned parallel.
        let chord = b - a;
        let sin = edge.unit.cross(&chord).norm() / chord.norm().max(1e-300);
        let allowed = (cp.release_margin_thicknesses + 1.0)
            * self.p.space.quads[ct.quad].thickness_m
            / sin.max(1e-3)
            + cp.crossing_gap_fraction * (edge.length_m + chord.norm());
        if cl.gap_m > allowed {
            return ChordCrossing::Elsewhere;
        }
        let q_ok = (-cp.bounds_tolerance..=1.0 + cp.bounds_tolerance).contains(&cl.q_fraction);
        let p_ok = (-cp.bounds_tolerance * edge.length_m
            ..=edge.length_m * (1.0 + cp.bounds_tolerance))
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
        let tol = self.p.space.contact.bounds_tolerance * edge.length_m;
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
}

impl RunState {
    /// Measures the wrap of the line around the edges at the state just
    /// reached (`self.ybuf`, at `t`): the largest wrap (`max_wrap_rad`) and,
    /// the first time the line is entangled, `entangled_time_s` and the
    /// event `entangled`. A wrap past the threshold is located by linear
    /// interpolation of the largest wrap between the last point and this
    /// one; contacts on two edges that share no corner entangle the line
    /// when the later of the two was made. Measures only: the steps are not
    /// cut.
    pub(crate) fn track_entanglement(
        &mut self,
        ode: &TetherOde<'_>,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let last = std::mem::replace(&mut self.tracker.wrap_last_rad, 0.0);
        if ode.mode.space.contacts.is_empty() {
            return;
        }
        let wraps = ode.edge_wraps(&self.ybuf);
        let now = wraps.iter().map(|w| w.wrap_rad.abs()).fold(0.0, f64::max);
        self.tracker.wrap_last_rad = now;
        let s = &mut self.tracker.s;
        s.max_wrap_rad = Some(s.max_wrap_rad.map_or(now, |m| m.max(now)));
        if s.entangled_time_s.is_some() {
            return;
        }
        let turns = ode
            .p
            .config
            .space
            .entangled_wrap_turns
            .unwrap_or(crate::config::DEFAULT_ENTANGLED_WRAP_TURNS);
        let threshold = turns * std::f64::consts::TAU;
        let Some(why) = ode.entanglement(&wraps, threshold) else {
            return;
        };
        let sp = &ode.p.space;
        let (at, detail) = match why {
            Entanglement::Wrapped(w) => {
                let f = if now > last {
                    ((threshold - last) / (now - last)).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                (
                    self.last_point_s + f * (t - self.last_point_s),
                    format!(
                        "the line wraps {} edge {} by {:.4} rad ({:.3} turns; threshold {} turns)",
                        sp.quad_name(w.quad),
                        w.edge,
                        w.wrap_rad,
                        w.wrap_rad / std::f64::consts::TAU,
                        turns
                    ),
                )
            }
            Entanglement::TwoEdges(a, b, made) => (
                made.clamp(self.last_point_s, t),
                format!(
                    "the line touches {} edge {} and {} edge {}, which share no corner",
                    sp.quad_name(a.0),
                    a.1,
                    sp.quad_name(b.0),
                    b.1
                ),
            ),
        };
        s.entangled_time_s = Some(at);
        obs.on_event(&Event {
            time_s: at,
            kind: EventName::Entangled,
            detail,
        });
    }

    /// Checks the state just reached (`self.ybuf`, at `t`) for a piece of
    /// the line passing through a panel: adds the step to the time through
    /// one and reports when it starts.
    pub(crate) fn check_through_panel(
        &mut self,
        ode: &TetherOde<'_>,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let found = ode.line_through_panel(&self.ybuf);
        let was_through = std::mem::replace(&mut self.through_panel, found.is_some());
        let Some(pen) = found else {
            return;
        };
        let s = &mut self.tracker.s;
        s.time_through_panel_s += t - self.last_point_s;
        s.first_through_panel_time_s.get_or_insert(t);
        s.max_through_panel_depth_m = Some(
            s.max_through_panel_depth_m
                .map_or(pen.depth_m, |d| d.max(pen.depth_m)),
        );
        if !was_through {
            obs.on_event(&Event {
                time_s: t,
                kind: EventName::LineThroughPanel,
                detail: format!(
                    "element {} passes through {} {:.6} m inside its edges",
                    pen.element + 1,
                    ode.p.space.quad_name(pen.quad),
                    pen.depth_m
                ),
            });
        }
    }

    /// A contact whose chord swung back because a bead at its end reached
    /// the edge point has slid past that bead: it continues on the
    /// neighbouring element if the line beyond the bead still wraps the
    /// edge. `chord` is the chord over the contact before it was removed
    /// (oriented from the lead). Returns whether it was handed over.
    ///
    /// A bead that the line carries through the contact point itself
    /// (within [`bead_snap_fraction`](crate::config::ContactParameters::bead_snap_fraction) of an element, moving within 45° of
    /// along the line) goes over the edge like line over a pulley: its velocity turns through the wrap angle (its speed
    /// kept) and it is set a hair past the point, between the two chords,
    /// so that the element behind it is clear of the edge and the one
    /// ahead wraps it.
    #[allow(clippy::too_many_arguments)]
    fn hand_over(
        &mut self,
        ode: &mut TetherOde<'_>,
        c: &crate::model::space::ActiveContact,
        (chord_a, chord_b): (Option<usize>, Option<usize>),
        chord: (Vector3<f64>, Vector3<f64>),
        t: f64,
        obs: &mut dyn Observer,
    ) -> bool {
        let p = ode.p;
        let cp = &p.space.contact;
        let n = p.chain.elements;
        let edge = p.space.quads[c.quad].edges[c.edge];
        let x = edge.point(c.p_m);
        let l = p.chain.interior_length_m;
        let tol = cp.pass_distance_fraction * l;
        let (a, b) = ode.element_nodes(c.element);
        // The bead at the edge, and the neighbouring element beyond it.
        let (bead, next) = if chord_a == Some(a) && a != 0 && (pos(&self.ybuf, a) - x).norm() <= tol
        {
            let prev = if a == ode.first_airborne() { 0 } else { a - 1 };
            (a, prev)
        } else if chord_b == Some(b) && b != n && (pos(&self.ybuf, b) - x).norm() <= tol {
            (b, b)
        } else {
            return false;
        };
        if !ode.element_in_air(next)
            || ode.mode.space.cut[next]
            || ode
                .mode
                .space
                .contacts
                .iter()
                .any(|o| o.element == next && o.quad == c.quad && o.edge == c.edge)
        {
            return false;
        }
        // `far`: the point beyond the bead on `next`; `near`: the other end
        // of the old chord. Chords are oriented from the lead.
        let ahead = bead == b;
        let on_next = ode.contacts_of(next).len();
        let far = if ahead {
            ode.piece_ends(&self.ybuf, next, 0).1
        } else {
            ode.piece_ends(&self.ybuf, next, on_next).0
        };
        let near = if ahead { chord.0 } else { chord.1 };
        let oriented = |q: Vector3<f64>, other: Vector3<f64>| {
            if ahead {
                (q, other)
            } else {
                (other, q)
            }
        };
        // Whether, with the bead at `q`, the old element is clear of the
        // edge and `next` wraps it.
        let clears = |q: Vector3<f64>| {
            let (s0, s1) = oriented(q, far);
            let (n0, n1) = if ahead { (near, q) } else { (q, near) };
            (
                ode.chord_side_m(c, &n0, &n1) >= 0.0,
                ode.chord_side_m(c, &s0, &s1) < 0.0,
            )
        };
        let xb = pos(&self.ybuf, bead);
        let r = (xb - x).norm();
        let mut moved = false;
        let u_near = unit(near - x);
        let u_far = unit(far - x);
        // Carried by the line into the point (moving within 45° of along
        // the line beyond it, towards the point), not swinging across it.
        let v_b = vel(&self.ybuf, bead);
        let carried = v_b.dot(&(-u_far)) > std::f64::consts::FRAC_1_SQRT_2 * v_b.norm();
        if r < cp.bead_snap_fraction * l && carried {
            let dir = u_near - u_far;
            if dir.norm() > 1e-9 {
                let q = x + dir.normalize() * r.max(cp.pass_offset_fraction * l);
                if clears(q) == (true, true) {
                    set_pos(&mut self.ybuf, bead, &q);
                    let v = vel(&self.ybuf, bead);
                    let turn =
                        UnitQuaternion::rotation_between(&(-u_far), &u_near).unwrap_or_else(|| {
                            UnitQuaternion::from_axis_angle(
                                &Unit::new_normalize(edge.unit),
                                std::f64::consts::PI,
                            )
                        });
                    set_vel(&mut self.ybuf, bead, &(turn * v));
                    moved = true;
                }
            }
        }
        if !moved {
            if !clears(xb).1 {
                // The line beyond the bead is clear of the edge too: a plain
                // release.
                return false;
            }
            // Going on over the edge point lengthens the line beyond the
            // bead by the detour: only a hair (else its tension would jump),
            // unless the element beyond crossed the edge already (its
            // crossing was put off) or would pass through the quad.
            let detour = (xb - x).norm() + (far - x).norm() - (far - xb).norm();
            let quad = &p.space.quads[c.quad];
            let through = quad.segment_passes_through(&xb, &far, 0.0);
            let deferred = ode.mode.space.deferred.contains(&(next, c.quad, c.edge));
            if detour
                > cp.max_detour_fraction
                    * l
                    * if deferred {
                        cp.deferred_detour_factor
                    } else {
                        1.0
                    }
                && !through
            {
                return false;
            }
        }
        let y = std::mem::take(&mut self.ybuf);
        let made = ode.hand_over_contact(&y, c, next, ahead, t);
        self.ybuf = y;
        if !made {
            return false;
        }
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::ContactSlidPastBead,
            detail: format!(
                "contact {} slid past {} onto element {} at {} edge {}",
                c.id,
                node_name(bead, n),
                next + 1,
                p.space.quad_name(c.quad),
                c.edge
            ),
        });
        true
    }

    /// Counts and reports a contact just made.
    fn report_contact_made(
        &mut self,
        ode: &mut TetherOde<'_>,
        c: &crate::model::space::ActiveContact,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let p = ode.p;
        self.tracker.s.first_contact_time_s.get_or_insert(t);
        self.tracker.s.contacts = ode.mode.space.contacts_made;
        let x = p.space.quads[c.quad].edges[c.edge].point(c.p_m);
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::ContactMade,
            detail: format!(
                "contact {} on element {} at {} edge {}, {}",
                c.id,
                c.element + 1,
                p.space.quad_name(c.quad),
                c.edge,
                fmt_point(&x)
            ),
        });
        if ode.p.space.severance.is_some_and(|s| s.on_contact) {
            let why = format!(
                "first contact (contact {} on {} edge {} at {t:.6} s)",
                c.id,
                p.space.quad_name(c.quad),
                c.edge
            );
            self.trigger_severance(ode, t, why, obs);
        }
    }

    /// Makes the contacts of crossings put off whose element now passes
    /// through the quad (see `TetherOde::resolve_deferred`) at the end of
    /// an accepted step; returns whether any was made.
    pub(crate) fn resolve_deferred(
        &mut self,
        ode: &mut TetherOde<'_>,
        t: f64,
        obs: &mut dyn Observer,
    ) -> bool {
        let y = std::mem::take(&mut self.ybuf);
        let made = ode.resolve_deferred(&y, t);
        self.ybuf = y;
        for c in &made {
            self.report_contact_made(ode, c, t, obs);
        }
        !made.is_empty()
    }

    /// Removes contacts `which` (indices into the active list) and reports
    /// each release that is not a hand-over to a neighbour.
    pub(crate) fn release_contacts(
        &mut self,
        ode: &mut TetherOde<'_>,
        which: &[usize],
        t: f64,
        why: &str,
        obs: &mut dyn Observer,
    ) {
        let p = ode.p;
        let mut idx = which.to_vec();
        idx.sort_unstable();
        for &i in idx.iter().rev() {
            if why == SLID_OFF || why == SLID_OFF_THE_END {
                let y = std::mem::take(&mut self.ybuf);
                let old_edge = ode.mode.space.contacts[i].edge;
                let turned = ode.turn_corner(&y, i);
                self.ybuf = y;
                if let Some(edge) = turned {
                    let c = &ode.mode.space.contacts[i];
                    if !c.superseded {
                        obs.on_event(&Event {
                            time_s: t,
                            kind: EventName::ContactTurnedCorner,
                            detail: format!(
                                "contact {} on element {} at {}: from edge {old_edge} onto edge {edge}",
                                c.id,
                                c.element + 1,
                                p.space.quad_name(c.quad),
                            ),
                        });
                    }
                    continue;
                }
            }
            let nodes = ode.chord_nodes(i);
            let chord = ode.chord(&self.ybuf, i);
            let c = ode.mode.space.contacts.remove(i);
            let handed =
                why == SWUNG_BACK && !c.superseded && self.hand_over(ode, &c, nodes, chord, t, obs);
            // Crossings put off because of this contact are settled.
            ode.mode
                .space
                .deferred
                .retain(|d| (d.1, d.2) != (c.quad, c.edge));
            if handed {
                continue;
            }
            ode.mode
                .space
                .recently_released
                .retain(|r| t - r.4 <= p.space.contact.release_window_fraction * t.abs().max(1.0));
            ode.mode
                .space
                .recently_released
                .push((c.id, c.element, c.quad, c.edge, t));
            if !c.superseded {
                obs.on_event(&Event {
                    time_s: t,
                    kind: EventName::ContactReleased,
                    detail: format!(
                        "contact {} on element {} at {} edge {}: {why}",
                        c.id,
                        c.element + 1,
                        p.space.quad_name(c.quad),
                        c.edge
                    ),
                });
            }
        }
    }

    /// Applies an edge-contact event at time `t` to `self.ybuf` and the
    /// mode.
    fn apply_edge_event(
        &mut self,
        ode: &mut TetherOde<'_>,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let p = ode.p;
        let cp = &p.space.contact;
        let n = p.chain.elements;
        let emit = |obs: &mut dyn Observer, kind: EventName, detail: String| {
            obs.on_event(&Event {
                time_s: t,
                kind,
                detail,
            })
        };
        match kind {
            EventKind::EdgeCross {
                element,
                piece,
                quad,
                edge,
            } => {
                let before = {
                    let y = std::mem::take(&mut self.pbuf);
                    let g = ode.event_value(kind, t, &y);
                    self.pbuf = y;
                    g
                };
                let y = std::mem::take(&mut self.ybuf);
                let made = ode.try_make_contact(&y, (element, piece), (quad, edge), before, t);
                self.ybuf = y;
                let Some(c) = made else { return };
                // Sliding past a bead: the same edge holds a contact (or just
                // released one) on a neighbouring element whose shared node
                // is at the edge point.
                let (a, b) = ode.element_nodes(element);
                let x = p.space.quads[quad].edges[edge].point(c.p_m);
                let rest = p.chain.interior_length_m;
                let near = |node: usize, y: &[f64]| {
                    (pos(y, node) - x).norm()
                        <= cp.pass_distance_fraction * rest + p.space.quads[quad].thickness_m
                };
                let shares = |other: usize| {
                    let (oa, ob) = ode.element_nodes(other);
                    if oa == b || ob == b {
                        Some(b)
                    } else if oa == a || ob == a {
                        Some(a)
                    } else {
                        None
                    }
                };
                // (id, shared bead) of the contact passed on.
                let mut passed: Option<(usize, usize)> = None;
                for (i, o) in ode.mode.space.contacts.iter().enumerate() {
                    if o.element != element && o.quad == quad && o.edge == edge && !o.superseded {
                        if let Some(node) = shares(o.element) {
                            if near(node, &self.ybuf) {
                                passed = Some((o.id, node));
                                let _ = i;
                                break;
                            }
                        }
                    }
                }
                if passed.is_none() {
                    for rr in &ode.mode.space.recently_released {
                        if rr.1 != element
                            && rr.2 == quad
                            && rr.3 == edge
                            && t - rr.4 <= cp.release_window_fraction * t.abs().max(1.0)
                        {
                            if let Some(node) = shares(rr.1) {
                                if near(node, &self.ybuf) {
                                    passed = Some((rr.0, node));
                                    break;
                                }
                            }
                        }
                    }
                }
                let name = p.space.quad_name(quad);
                if let Some((id, node)) = passed {
                    ode.mode.space.contacts_made -= 1;
                    for o in ode.mode.space.contacts.iter_mut() {
                        if o.id == id && o.element != element {
                            o.superseded = true;
                        }
                        if o.id == c.id && o.element == element {
                            o.id = id;
                        }
                    }
                    emit(
                        obs,
                        EventName::ContactSlidPastBead,
                        format!(
                            "contact {id} slid past {} onto element {} at {name} edge {edge}",
                            node_name(node, n),
                            element + 1
                        ),
                    );
                } else {
                    self.report_contact_made(ode, &c, t, obs);
                }
            }
            EventKind::ContactRelease(i) => {
                let y = std::mem::take(&mut self.ybuf);
                let verdict = ode.chord_crossing(&y, i);
                self.ybuf = y;
                match verdict {
                    ChordCrossing::Through => self.release_contacts(ode, &[i], t, SWUNG_BACK, obs),
                    ChordCrossing::OffTheEnd => {
                        self.release_contacts(ode, &[i], t, SLID_OFF_THE_END, obs)
                    }
                    ChordCrossing::Elsewhere => {
                        // The chord's line crossed the edge's line beyond
                        // the chord. Unless the free side had the wrong sign
                        // (the geometry says which), the chord no longer
                        // reaches across the quad's plane, or a bead at its
                        // end has reached the contact point: the line is
                        // clear of the edge.
                        let (a, b) = ode.chord(&self.ybuf, i);
                        let c = ode.mode.space.contacts[i];
                        let g = p.space.quads[c.quad].free_side(&a, &b);
                        let l = p.chain.interior_length_m;
                        let at_bead = ode
                            .chord_bead(&self.ybuf, i)
                            .is_some_and(|(_, r)| r <= cp.bead_pass_fraction * l);
                        if g != 0.0 && g != c.side && !at_bead {
                            ode.mode.space.contacts[i].side = g;
                        } else {
                            self.release_contacts(ode, &[i], t, SWUNG_BACK, obs)
                        }
                    }
                }
            }
            _ => unreachable!("not an edge-contact event: {kind:?}"),
        }
    }
}
