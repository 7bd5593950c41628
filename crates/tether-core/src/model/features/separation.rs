//! Separation of the bodies.
//!
//! Before the separation time (`initial.separation_time`, s) the whole
//! system moves as one rigid body (the mode's `joined`; the right-hand side
//! gives every node the acceleration (sum of external forces)/(total mass))
//! and the reel is locked. Event `Separation`: the time reaches the
//! separation time, g = t − t_sep (rising). The bodies then fly apart and
//! the reel starts turning if the exit tension exceeds its resistance
//! ([`super::reel::mode_at_rest`]), unless the scenario has a retrieval:
//! then it stays locked until the retrieval starts.

use super::Feature;
use super::RunState;
use crate::model::{EventKind, Method, TetherOde};
use crate::output::{Event, EventName, Observer};

/// The bodies separate at the separation time.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Separation;

impl Feature for Separation {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        if ode.mode.joined {
            events.push(EventKind::Separation);
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        kind == EventKind::Separation
    }

    fn value(&self, ode: &TetherOde<'_>, _kind: EventKind, t: f64, _y: &[f64]) -> f64 {
        t - ode.p.config.initial.separation_time_s
    }

    fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        _kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        ode.mode.joined = false;
        // A fully deployed line stays locked; so does a reel waiting for
        // its retrieval to start.
        if ode.p.method != Method::FullyDeployed && ode.p.space.retrieval.is_none() {
            ode.mode.reel = super::reel::mode_at_rest(ode, t, &run.ybuf);
        }
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::Separation,
            detail: String::new(),
        });
    }
}
