//! Snatch detection: the first maximum of the lead–follower distance after
//! the line is fully out (the moment the line's stretch peaks; thesis §4's
//! snatch load), the snatch transient's window and its load, and later
//! re-snatches after the line went slack (definitions in
//! [`crate::summary`]).
//!
//! Armed by the reel's lock ([`super::reel`], `snatch_pending`). Event
//! `Snatch`: g = (x_n − x_0)·(v_n − v_0), the rate of change of half the
//! squared distance, falling through zero. The time goes to the summary
//! (`snatch_time_s`). At every point after it ([`Feature::at_point`]) the
//! sign of g closes the window at the next distance minimum (reporting a
//! `snatch-load` event) and finds re-snatches; these are measurements of
//! the points reached, so they change no step of the integration.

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
        run.tracker.snatched(t);
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::Snatch,
            detail: String::new(),
        });
    }

    fn at_point(&self, ode: &TetherOde<'_>, run: &mut RunState, t: f64, obs: &mut dyn Observer) {
        if run.tracker.lock_time.is_none() {
            return;
        }
        let y = &run.ybuf;
        let n = ode.p.chain.elements;
        let rate = (pos(y, n) - pos(y, 0)).dot(&(vel(y, n) - vel(y, 0)));
        let over = ode.mode.joined
            || run.impacts.iter().any(Option::is_some)
            || run.tracker.s.severance_time_s.is_some();
        let (resnatch, load) = run.tracker.snatch_point(t, rate, over);
        if let Some(ts) = resnatch {
            obs.on_event(&Event {
                time_s: ts,
                kind: EventName::Snatch,
                detail: format!("re-snatch {}", run.tracker.s.snatches),
            });
        }
        if let Some(load) = load {
            obs.on_event(&Event {
                time_s: t,
                kind: EventName::SnatchLoad,
                detail: load.detail(),
            });
        }
    }
}
