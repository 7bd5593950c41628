//! Snatch detection: the first maximum of the lead–follower distance after
//! the line is fully out (the moment the line's stretch peaks; thesis §4's
//! snatch load).
//!
//! Armed by the reel's lock ([`super::reel`], `snatch_pending`). Event
//! `Snatch`: g = (x_n − x_0)·(v_n − v_0), the rate of change of half the
//! squared distance, falling through zero. The time goes to the summary
//! (`snatch_time_s`).

use super::Feature;
use super::RunState;
use crate::integrator::Direction;
use crate::model::{pos, vel, EventKind, TetherOde};
use crate::output::{Event, EventName, Observer};

/// The first maximum of the bodies' distance after full deployment.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Snatch;

impl Feature for Snatch {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        if !ode.mode.joined && ode.mode.snatch_pending {
            events.push(EventKind::Snatch);
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        kind == EventKind::Snatch
    }

    fn value(&self, ode: &TetherOde<'_>, _kind: EventKind, _t: f64, y: &[f64]) -> f64 {
        let n = ode.p.chain.elements;
        (pos(y, n) - pos(y, 0)).dot(&(vel(y, n) - vel(y, 0)))
    }

    fn direction(&self, _kind: EventKind) -> Direction {
        Direction::Falling
    }

    fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        _kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        ode.mode.snatch_pending = false;
        run.tracker.s.snatch_time_s = Some(t);
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::Snatch,
            detail: String::new(),
        });
    }
}
