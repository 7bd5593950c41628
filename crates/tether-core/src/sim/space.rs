//! Applying the space-tether events of a run: contacts made, slid past a
//! bead and released, face impacts, severance, retrieval and bead
//! absorption (see `model::space`).

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::RunState;
use crate::config::{EndMotion, RetrievalLaw};
use crate::contact::rebound_velocity;
use crate::model::space::{unit, ChordCrossing, BEAD_PASS_FRACTION, REST_SPEED_M_S};
use crate::model::{node_name, pos, set_pos, set_vel, vel, EventKind, TetherOde};
use crate::output::{Event, EventName, Observer};
use crate::reel::ReelMode;

/// How far from the edge point a shared bead may be for a new contact on
/// the neighbouring element to count as the same contact sliding past it,
/// as a fraction of the element's rest length.
const PASS_DISTANCE_FRACTION: f64 = 0.05;

/// A bead within this fraction of the interior element length of the
/// contact point when the chord over it swings back is passing over the
/// edge (see `hand_over`).
const BEAD_SNAP_FRACTION: f64 = 1e-4;

/// A contact handed over to the element beyond a bead that is not at the
/// contact point lengthens that element's path by the detour over the
/// point; beyond this fraction of the interior element length (unless the
/// straight element would pass through the quad, or its own crossing of
/// the edge was put off) the contact is released instead.
const MAX_DETOUR_FRACTION: f64 = 1e-3;

/// How far past the contact point a bead passing over the edge is set, as a
/// fraction of the interior element length (at least).
const PASS_OFFSET_FRACTION: f64 = 1e-6;

fn fmt_point(x: &Vector3<f64>) -> String {
    format!("({:.4}, {:.4}, {:.4}) m", x.x, x.y, x.z)
}

/// The reason given when a contact's chord crosses back over its edge.
pub(super) const SWUNG_BACK: &str = "the tether swung back";

/// The reason given when a contact is pulled off the end of its edge at the
/// end of a step.
pub(super) const SLID_OFF: &str = "slid off the edge";

/// The reason given when the chord over a contact swings past the end of
/// its edge.
const SLID_OFF_THE_END: &str = "slid off the end of the edge";

impl RunState {
    /// A contact whose chord swung back because a bead at its end reached
    /// the edge point has slid past that bead: it continues on the
    /// neighbouring element if the line beyond the bead still wraps the
    /// edge. `chord` is the chord over the contact before it was removed
    /// (oriented from the lead). Returns whether it was handed over.
    ///
    /// A bead that the line carries through the contact point itself
    /// (within [`BEAD_SNAP_FRACTION`] of an element, moving within 45° of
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
        let n = p.chain.elements;
        let edge = p.space.quads[c.quad].edges[c.edge];
        let x = edge.point(c.p_m);
        let l = p.chain.interior_length_m;
        let tol = PASS_DISTANCE_FRACTION * l;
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
        if r < BEAD_SNAP_FRACTION * l && carried {
            let dir = u_near - u_far;
            if dir.norm() > 1e-9 {
                let q = x + dir.normalize() * r.max(PASS_OFFSET_FRACTION * l);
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
            if detour > MAX_DETOUR_FRACTION * l * if deferred { 10.0 } else { 1.0 } && !through {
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
        ode: &TetherOde<'_>,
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
    }

    /// Makes the contacts of crossings put off whose element now passes
    /// through the quad (see `TetherOde::resolve_deferred`) at the end of
    /// an accepted step; returns whether any was made.
    pub(super) fn resolve_deferred(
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
    pub(super) fn release_contacts(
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
                .retain(|r| t - r.4 <= 1e-6 * t.abs().max(1.0));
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

    /// After an event at `t` (the step began at `t_prev`, state
    /// `self.pbuf`): applies every other space event that crossed at the
    /// same time. The integrator returns simultaneous events one by one, but
    /// the restart after the first would forget the others (e.g. all the
    /// collinear elements of a straight line crossing an edge's line at
    /// once, one of them within the edge).
    pub(super) fn rescan_space_events(
        &mut self,
        ode: &mut TetherOde<'_>,
        first: EventKind,
        t_prev: f64,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        use crate::integrator::OdeSystem;
        let mut done = vec![first];
        for _ in 0..10_000 {
            let mut fired = None;
            for (i, &k) in ode.active_events().iter().enumerate() {
                if !is_space(k) || done.contains(&k) {
                    continue;
                }
                let g0 = ode.event_value(k, t_prev, &self.pbuf);
                let g1 = ode.event_value(k, t, &self.ybuf);
                if ode.event_direction(i).crossed(g0, g1) {
                    fired = Some(k);
                    break;
                }
            }
            let Some(k) = fired else { return };
            done.push(k);
            self.apply_space_event(ode, k, t, obs);
            ode.rebuild_events();
        }
    }

    /// Applies one space event at time `t` to `self.ybuf` and the mode.
    pub(super) fn apply_space_event(
        &mut self,
        ode: &mut TetherOde<'_>,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let p = ode.p;
        let n = p.chain.elements;
        let r = p.reel_index();
        let emit = |obs: &mut dyn Observer, kind: EventName, detail: String| {
            obs.on_event(&Event {
                time_s: t,
                kind,
                detail,
            })
        };
        match kind {
            EventKind::Mark => {
                let sp = &mut ode.mode.space;
                while sp.next_mark < p.space.marks.len() && p.space.marks[sp.next_mark] <= t {
                    sp.next_mark += 1;
                }
            }
            EventKind::SeverTime | EventKind::SeverLoad => {
                let sv = p
                    .space
                    .severance
                    .expect("severance event without severance");
                let e = match sv.element {
                    Some(e) => e - 1,
                    None => {
                        // The most loaded element in the air.
                        let (mut best, mut at) = (f64::NEG_INFINITY, 0);
                        for (i, &tt) in ode.tensions().iter().enumerate() {
                            if ode.element_in_air(i) && tt > best {
                                best = tt;
                                at = i;
                            }
                        }
                        at
                    }
                };
                ode.mode.space.cut[e] = true;
                ode.mode.space.severed = true;
                self.tracker.s.severance_time_s = Some(t);
                let on: Vec<usize> = ode
                    .mode
                    .space
                    .contacts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| c.element == e)
                    .map(|(i, _)| i)
                    .collect();
                let why = if kind == EventKind::SeverTime {
                    format!("element {} cut at the set time", e + 1)
                } else {
                    format!("element {} broke at the breaking load", e + 1)
                };
                emit(obs, EventName::Severance, why);
                if !on.is_empty() {
                    self.release_contacts(ode, &on, t, "its element was cut", obs);
                }
            }
            EventKind::RetrievalStart => {
                let rt = p
                    .space
                    .retrieval
                    .expect("retrieval event without retrieval");
                ode.mode.space.retrieval_started = true;
                ode.mode.reel = ReelMode::Retrieving;
                if let RetrievalLaw::Rate { rate_m_s } = rt.law {
                    self.ybuf[r + 1] = -rate_m_s;
                }
                emit(obs, EventName::RetrievalStart, String::new());
            }
            EventKind::RetrievalStop => {
                ode.mode.reel = ReelMode::Locked;
                self.ybuf[r] = p.space.retrieval_stop_m;
                self.ybuf[r + 1] = 0.0;
                emit(
                    obs,
                    EventName::RetrievalStop,
                    format!("line out {:.4} m", p.space.retrieval_stop_m),
                );
            }
            EventKind::Absorb => {
                let m = ode.first_airborne();
                // The bead's momentum goes into the lead (a free lead).
                let s = self.ybuf[r];
                let m0 = ode.node_mass(0, s);
                let mb = ode.node_mass(m, s);
                let v0 = vel(&self.ybuf, 0);
                let vb = vel(&self.ybuf, m);
                if matches!(p.config.lead.motion, EndMotion::Free) && !ode.mode.down[0] {
                    let v = (v0 * m0 + vb * mb) / (m0 + mb);
                    set_vel(&mut self.ybuf, 0, &v);
                }
                let p0 = pos(&self.ybuf, 0);
                let v0 = vel(&self.ybuf, 0);
                set_pos(&mut self.ybuf, m, &p0);
                set_vel(&mut self.ybuf, m, &v0);
                // The exit element absorbs element m: its contacts were
                // measured from bead m, now from bead m + 1.
                let l = p.chain.rest_length_m[m];
                ode.move_contacts(0, 0, l);
                ode.move_contacts(m, 0, 0.0);
                ode.mode.released -= 1;
                self.tracker.s.beads_absorbed += 1;
                emit(obs, EventName::BeadAbsorbed, node_name(m, n));
            }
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
                        <= PASS_DISTANCE_FRACTION * rest + p.space.quads[quad].thickness_m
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
                            && t - rr.4 <= 1e-6 * t.abs().max(1.0)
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
                            .is_some_and(|(_, r)| r <= BEAD_PASS_FRACTION * l);
                        if g != 0.0 && g != c.side && !at_bead {
                            ode.mode.space.contacts[i].side = g;
                        } else {
                            self.release_contacts(ode, &[i], t, SWUNG_BACK, obs)
                        }
                    }
                }
            }
            EventKind::FacePlane { node, quad } => {
                let k = node * p.space.quads.len() + quad;
                ode.mode.space.face_side[k] = -ode.mode.space.face_side[k];
            }
            EventKind::FaceImpact { node, quad } => {
                let q = &p.space.quads[quad];
                let x = pos(&self.ybuf, node);
                let v = vel(&self.ybuf, node);
                let side = ode.mode.space.face_side[node * p.space.quads.len() + quad];
                let approach = -side * v.dot(&q.normal);
                if !q.contains_projection(&x)
                    || approach <= 0.0
                    || ode.carried_into_edge(&self.ybuf, node, quad)
                {
                    return;
                }
                let mut vr = rebound_velocity(&v, &q.normal, q.restitution);
                let rebound = side * vr.dot(&q.normal);
                let rests = rebound < REST_SPEED_M_S;
                if rests {
                    vr -= q.normal * vr.dot(&q.normal);
                    ode.mode.space.resting[node] = Some(quad);
                }
                set_vel(&mut self.ybuf, node, &vr);
                // On the face's surface exactly (a hair outside), so the next
                // approach is seen however small the bounce.
                let d = q.signed_distance_m(&x);
                let target = side * (q.thickness_m * (1.0 + 1e-12) + 1e-15);
                set_pos(&mut self.ybuf, node, &(x + q.normal * (target - d)));
                self.tracker.s.face_impacts += 1;
                emit(
                    obs,
                    EventName::FaceImpact,
                    format!(
                        "{} on {} at {:.6} m/s normal speed, {}",
                        node_name(node, n),
                        p.space.quad_name(quad),
                        approach,
                        if rests {
                            "comes to rest on the face".to_string()
                        } else {
                            format!("rebound {rebound:.6} m/s")
                        }
                    ),
                );
            }
            EventKind::RimImpact { node, quad } => {
                // The rim is the strip of the plate's edge within the
                // thickness of the plane, its normal the edge's outward
                // normal in the plane; a node striking it rebounds by eq. 22
                // with that normal (the Note's law for the face, applied to
                // the plate's side face). Entering through the face is the
                // face impact's.
                let q = &p.space.quads[quad];
                let x = pos(&self.ybuf, node);
                let v = vel(&self.ybuf, node);
                if q.signed_distance_m(&x).abs() >= q.thickness_m * (1.0 - 1e-9)
                    || ode.carried_into_edge(&self.ybuf, node, quad)
                {
                    return;
                }
                let k = q.nearest_edge(&x);
                let inward = q.normal.cross(&q.edges[k].unit);
                let approach = v.dot(&inward);
                // A node creeping into the rim (slower than a face's rest
                // speed) is pressed there by the line wrapped over the edge:
                // bouncing it would chatter without end (a Zeno sequence),
                // and the edge contact, not the rim, carries that load.
                if approach <= REST_SPEED_M_S {
                    return;
                }
                let vr = rebound_velocity(&v, &inward, q.restitution);
                set_vel(&mut self.ybuf, node, &vr);
                // On the rim exactly (a hair outside).
                let inset = q.inset_m(&x);
                let out = inset + q.thickness_m * 1e-12 + 1e-15;
                set_pos(&mut self.ybuf, node, &(x - inward * out));
                self.tracker.s.face_impacts += 1;
                emit(
                    obs,
                    EventName::FaceImpact,
                    format!(
                        "{} on {} rim at edge {k} at {:.6} m/s normal speed, rebound {:.6} m/s",
                        node_name(node, n),
                        p.space.quad_name(quad),
                        approach,
                        -vr.dot(&inward)
                    ),
                );
            }
            _ => unreachable!("not a space event: {kind:?}"),
        }
    }
}

/// Whether an event kind belongs to the space features (whose crossings may
/// coincide).
fn is_space(k: EventKind) -> bool {
    matches!(
        k,
        EventKind::EdgeCross { .. }
            | EventKind::ContactRelease(_)
            | EventKind::FacePlane { .. }
            | EventKind::FaceImpact { .. }
            | EventKind::RimImpact { .. }
    )
}
