//! Faces and rims of the structure's quads: nodes striking a panel (the
//! collision Note, eqs. 20–22).
//!
//! Every free flying node carries three events per quad it does not rest
//! on, watched once the bodies are apart:
//! - `FacePlane { node, quad }`: the node's signed distance from the quad's
//!   plane M̂·LM − d (eqs. 20–21), either direction: it tracks which side of
//!   the plane the node is on (`SpaceMode::face_side`).
//! - `FaceImpact { node, quad }`: that distance on the node's side falls to
//!   the thickness, falling. If the node's projection lies on the quad, it
//!   approaches and the line is not carrying it into an edge contact point
//!   (see `TetherOde::carried_into_edge`), it rebounds with
//!   V_R = V_I − M̂(V_I·M̂)(1 + RC) (eq. 22) and is set on the face's surface;
//!   slower than `rest_speed_m_s` it comes to rest on the face instead
//!   (its normal velocity removed; the face then takes the push into it).
//! - `RimImpact { node, quad }`: the node enters the plate's slab through
//!   its rim (the slab depth rises through 0): eq. 22 with the edge's
//!   outward normal in the plane, unless it creeps in slower than the rest
//!   speed (the edge contact carries that load).
//!
//! After every accepted step a resting node lifts off when the forces no
//! longer push it into its face or it leaves the quad, and one still
//! resting is held on the surface.

use super::Feature;
use super::RunState;
use crate::config::EndMotion;
use crate::contact::rebound_velocity;
use crate::integrator::{Direction, OdeSystem, StepOutcome};
use crate::model::{node_name, pos, set_pos, set_vel, vel, EventKind, TetherOde};
use crate::output::{Event, EventName, Observer};

/// Nodes striking the quads' faces and rims, and resting on faces.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Faces;

impl Feature for Faces {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        let p = ode.p;
        let sp = &p.space;
        if ode.mode.joined || sp.quads.is_empty() {
            return;
        }
        for i in 0..p.nodes() {
            if !ode.is_flying(i) || !matches!(p.motion(i), EndMotion::Free) {
                continue;
            }
            for q in 0..sp.quads.len() {
                if ode.mode.space.resting.get(i) == Some(&Some(q)) {
                    continue;
                }
                events.push(EventKind::FacePlane { node: i, quad: q });
                events.push(EventKind::FaceImpact { node: i, quad: q });
                events.push(EventKind::RimImpact { node: i, quad: q });
            }
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        matches!(
            kind,
            EventKind::FacePlane { .. }
                | EventKind::FaceImpact { .. }
                | EventKind::RimImpact { .. }
        )
    }

    fn value(&self, ode: &TetherOde<'_>, kind: EventKind, _t: f64, y: &[f64]) -> f64 {
        let sp = &ode.p.space;
        match kind {
            EventKind::FacePlane { node, quad } => sp.quads[quad].signed_distance_m(&pos(y, node)),
            EventKind::FaceImpact { node, quad } => {
                let q = &sp.quads[quad];
                let s = ode.mode.space.face_side[node * sp.quads.len() + quad];
                s * q.signed_distance_m(&pos(y, node)) - q.thickness_m
            }
            EventKind::RimImpact { node, quad } => sp.quads[quad].slab_depth_m(&pos(y, node)),
            _ => unreachable!("not a face event: {kind:?}"),
        }
    }

    fn direction(&self, kind: EventKind) -> Direction {
        match kind {
            EventKind::FacePlane { .. } => Direction::Either,
            EventKind::FaceImpact { .. } => Direction::Falling,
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
        run.apply_face_event(ode, kind, t, obs);
    }

    /// Which side of each quad's plane each node starts on.
    fn start(&self, ode: &mut TetherOde<'_>, y0: &[f64]) {
        let p = ode.p;
        let q = p.space.quads.len();
        let side = &mut ode.mode.space.face_side;
        for i in 0..p.nodes() {
            for (k, quad) in p.space.quads.iter().enumerate() {
                side[i * q + k] = if quad.signed_distance_m(&pos(y0, i)) < 0.0 {
                    -1.0
                } else {
                    1.0
                };
            }
        }
    }

    /// Resting nodes lift off or are held on their faces (judged on the
    /// forces at the step's end; the last evaluation may have been for an
    /// output sample).
    fn after_point(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        outcome: StepOutcome,
        t: f64,
        _obs: &mut dyn Observer,
    ) -> bool {
        if !ode.any_resting() || !matches!(outcome, StepOutcome::Accepted) {
            return false;
        }
        let mut y = std::mem::take(&mut run.ybuf);
        ode.rhs(t, &y, &mut run.dbuf);
        let lifted = ode.lift_resting(&y);
        let settled = ode.settle_resting(&mut y);
        run.ybuf = y;
        !lifted.is_empty() || settled
    }

    fn coincident(&self) -> bool {
        true
    }
}

impl TetherOde<'_> {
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
                    set_pos(y, i, &(x + n_out * (quad.thickness_m - d)));
                }
                set_vel(y, i, &(v - n_out * v_in));
                changed = true;
            }
        }
        changed
    }
}

impl RunState {
    /// Applies a face or rim event at time `t` to `self.ybuf` and the mode.
    fn apply_face_event(
        &mut self,
        ode: &mut TetherOde<'_>,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let p = ode.p;
        let n = p.chain.elements;
        let emit = |obs: &mut dyn Observer, kind: EventName, detail: String| {
            obs.on_event(&Event {
                time_s: t,
                kind,
                detail,
            })
        };
        match kind {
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
                let rests = rebound < p.space.contact.rest_speed_m_s;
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
                if approach <= p.space.contact.rest_speed_m_s {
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
            _ => unreachable!("not a face event: {kind:?}"),
        }
    }
}
