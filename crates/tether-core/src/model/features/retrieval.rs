//! Retrieval and bead absorption (`[retrieval]`: the reverse of pop-out
//! deployment; the collision Note's retrieval case).
//!
//! Events, watched once the bodies are apart:
//! - `RetrievalStart`: g = t − t_start rising (at 0, applied before the
//!   first step). Until then the reel is locked (set up so in
//!   [`crate::model::TetherOde::new`] and kept so at separation): a pop-out
//!   line pays nothing out first. The reel hauls in ([`crate::reel::ReelMode::Retrieving`];
//!   a rate law sets s' = −rate at once, a torque law drives the reel).
//! - `RetrievalStop` (retrieving): line out falls to the stop length,
//!   g = s − s_stop falling. The reel locks there (s' = 0). A retrieval
//!   that starts with no more line out than the stop length stops at once
//!   (both events at the start time; the reel stays locked).
//! - `Absorb` (retrieving, beads in the air): the exit element shrinks to
//!   half the shortest exit length, g = (s − line beyond bead m) −
//!   l_exit,min / 2 falling. The reel takes in the first airborne bead m:
//!   its momentum goes into a free lead (m₀v₀ + m_b v_b)/(m₀ + m_b), the
//!   bead is set on the lead, and the exit element takes over element m's
//!   contacts. The count goes to the summary (`beads_absorbed`).

use super::Feature;
use super::RunState;
use crate::config::{EndMotion, RetrievalLaw};
use crate::integrator::Direction;
use crate::model::{node_name, pos, set_pos, set_vel, vel, EventKind, TetherOde};
use crate::output::{Event, EventName, Observer};
use crate::reel::ReelMode;

/// The reel hauls the line in and absorbs the beads.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Retrieval;

impl Feature for Retrieval {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        if ode.mode.joined || ode.p.space.retrieval.is_none() {
            return;
        }
        if !ode.mode.space.retrieval_started {
            events.push(EventKind::RetrievalStart);
        } else if ode.mode.reel == ReelMode::Retrieving {
            events.push(EventKind::RetrievalStop);
            if ode.first_airborne() < ode.p.chain.elements {
                events.push(EventKind::Absorb);
            }
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        matches!(
            kind,
            EventKind::RetrievalStart | EventKind::RetrievalStop | EventKind::Absorb
        )
    }

    fn value(&self, ode: &TetherOde<'_>, kind: EventKind, t: f64, y: &[f64]) -> f64 {
        let p = ode.p;
        let sp = &p.space;
        match kind {
            EventKind::RetrievalStart => {
                t - sp
                    .retrieval
                    .map(|r| r.start_time_s)
                    .unwrap_or(f64::INFINITY)
            }
            EventKind::RetrievalStop => y[p.reel_index()] - sp.retrieval_stop_m,
            EventKind::Absorb => {
                let (s, _) = ode.line_out_at(y);
                let m = ode.first_airborne();
                (s - p.chain.suffix_length_m[m]) - 0.5 * p.exit_min_length_m
            }
            _ => unreachable!("not a retrieval event: {kind:?}"),
        }
    }

    fn direction(&self, kind: EventKind) -> Direction {
        match kind {
            EventKind::RetrievalStart => Direction::Rising,
            _ => Direction::Falling,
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
        let p = ode.p;
        let n = p.chain.elements;
        let r = p.reel_index();
        let mut emit = |kind: EventName, detail: String| {
            obs.on_event(&Event {
                time_s: t,
                kind,
                detail,
            })
        };
        match kind {
            EventKind::RetrievalStart => {
                let rt = p
                    .space
                    .retrieval
                    .expect("retrieval event without retrieval");
                ode.mode.space.retrieval_started = true;
                emit(EventName::RetrievalStart, String::new());
                if run.ybuf[r] <= p.space.retrieval_stop_m {
                    // Already at (or below) the stop length: nothing to
                    // haul; the reel stays locked.
                    ode.mode.reel = ReelMode::Locked;
                    run.ybuf[r + 1] = 0.0;
                    emit(
                        EventName::RetrievalStop,
                        format!("line out {:.4} m", run.ybuf[r]),
                    );
                    return;
                }
                ode.mode.reel = ReelMode::Retrieving;
                if let RetrievalLaw::Rate { rate_m_s } = rt.law {
                    run.ybuf[r + 1] = -rate_m_s;
                }
            }
            EventKind::RetrievalStop => {
                ode.mode.reel = ReelMode::Locked;
                run.ybuf[r] = p.space.retrieval_stop_m;
                run.ybuf[r + 1] = 0.0;
                emit(
                    EventName::RetrievalStop,
                    format!("line out {:.4} m", p.space.retrieval_stop_m),
                );
            }
            EventKind::Absorb => {
                let y = &mut run.ybuf;
                let m = ode.first_airborne();
                // The bead's momentum goes into the lead (a free lead).
                let s = y[r];
                let m0 = ode.node_mass(0, s);
                let mb = ode.node_mass(m, s);
                let v0 = vel(y, 0);
                let vb = vel(y, m);
                if matches!(p.config.lead.motion, EndMotion::Free) && !ode.mode.down[0] {
                    let v = (v0 * m0 + vb * mb) / (m0 + mb);
                    set_vel(y, 0, &v);
                }
                let p0 = pos(y, 0);
                let v0 = vel(y, 0);
                set_pos(y, m, &p0);
                set_vel(y, m, &v0);
                // The exit element absorbs element m: its contacts were
                // measured from bead m, now from bead m + 1.
                let l = p.chain.rest_length_m[m];
                ode.move_contacts(0, 0, l);
                ode.move_contacts(m, 0, 0.0);
                ode.mode.released -= 1;
                run.tracker.s.beads_absorbed += 1;
                emit(EventName::BeadAbsorbed, node_name(m, n));
            }
            _ => unreachable!("not a retrieval event: {kind:?}"),
        }
    }

    /// Hauling from time 0 starts before the first step.
    fn due_at_start(&self, ode: &mut TetherOde<'_>, due: &mut Vec<EventKind>) {
        if ode.p.space.retrieval.is_some_and(|r| r.start_time_s <= 0.0) {
            due.push(EventKind::RetrievalStart);
        }
    }
}
