//! The reel's discrete states (thesis eqs. 21–24 give its motion while it
//! turns, [`crate::reel::Reel`]): running, stalled, locked.
//!
//! Events, watched while the bodies are apart:
//! - `LineFullyOut` (running): line out s reaches the tether length L,
//!   g = s − L rising. The reel locks (s = L, s' = 0) and the snatch is
//!   armed ([`super::snatch`]); the summary records the lock time.
//! - `ReelStall` (running): the line-out rate falls to zero, g = s'
//!   falling. The reel stops (s' = 0) — in all-out deployment stalled only
//!   if the exit tension does not exceed the resistance at rest
//!   ([`mode_at_rest`]); otherwise it keeps running from s' = 0 and no
//!   event is recorded.
//! - `ReelRestart` (stalled): the exit tension exceeds the resistance at
//!   rest, g = T_exit − R(s, 0) rising. The reel turns again.
//!
//! A reel at rest starts turning only if the exit tension exceeds its
//! resistance (a brake cannot drive the reel backwards): [`mode_at_rest`],
//! used at the start of a run, at separation and when a host changes the
//! resistance.

use super::Feature;
use super::RunState;
use crate::integrator::Direction;
use crate::model::{EventKind, TetherOde};
use crate::output::{Event, EventName, Observer};
use crate::reel::ReelMode;

/// Whether a reel at rest (s' = 0) starts turning: only if the exit tension
/// exceeds the resistance (a brake cannot drive the reel backwards).
pub(crate) fn mode_at_rest(ode: &TetherOde<'_>, t: f64, y: &[f64]) -> ReelMode {
    let r = ode.p.reel_index();
    let resist = ode.reel_resistance_n(t, y[r], 0.0);
    if resist == 0.0 || ode.exit_tension(y) > resist {
        ReelMode::Running
    } else {
        ReelMode::Stalled
    }
}

/// The reel locks when the line is fully out, stalls and restarts.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ReelLock;

impl Feature for ReelLock {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        if ode.mode.joined {
            return;
        }
        match ode.mode.reel {
            ReelMode::Running => {
                events.push(EventKind::LineFullyOut);
                events.push(EventKind::ReelStall);
            }
            ReelMode::Stalled => events.push(EventKind::ReelRestart),
            ReelMode::Locked | ReelMode::Retrieving => {}
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        matches!(
            kind,
            EventKind::LineFullyOut | EventKind::ReelStall | EventKind::ReelRestart
        )
    }

    fn value(&self, ode: &TetherOde<'_>, kind: EventKind, t: f64, y: &[f64]) -> f64 {
        let p = ode.p;
        match kind {
            EventKind::LineFullyOut => y[p.reel_index()] - p.config.tether.length_m,
            EventKind::ReelStall => y[p.reel_index() + 1],
            EventKind::ReelRestart => {
                let (s, _) = ode.line_out_at(y);
                ode.exit_tension(y) - ode.reel_resistance_n(t, s, 0.0)
            }
            _ => unreachable!("not a reel event: {kind:?}"),
        }
    }

    fn direction(&self, kind: EventKind) -> Direction {
        match kind {
            EventKind::ReelStall => Direction::Falling,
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
        let p = ode.p;
        let r = p.reel_index();
        let name = match kind {
            EventKind::LineFullyOut => {
                run.ybuf[r] = p.config.tether.length_m;
                run.ybuf[r + 1] = 0.0;
                ode.mode.reel = ReelMode::Locked;
                ode.mode.snatch_pending = true;
                run.tracker.line_locked(t);
                EventName::LineFullyOut
            }
            EventKind::ReelStall => {
                run.ybuf[r + 1] = 0.0;
                // A reel at rest stalls only if the exit tension does not
                // exceed its resistance: with more tension it accelerates
                // at once (s'' > 0), so the rate cannot really have fallen
                // through zero — the integrator's stages dipped below it
                // (DOPRI5 has a negative weight), e.g. at the start of an
                // all-out run from zero line out, where the rate starts at
                // 0. Without a resistance law (R = 0) the reel never stalls:
                // a stalled reel restarts only when `T − R` rises through
                // zero, which `T ≥ 0` never does, so such a stall would hold
                // the line at its length for good.
                //
                // Applied in all-out deployment only for now: in pop-out the
                // nominal drop at rtol = atol = 10⁻² relies on such a stall
                // to stop with the strain-limit error (without it the run
                // finishes with a snatch load 31 % off; see
                // tests/regress_loose_tolerance.rs).
                if ode.p.method == crate::model::Method::AllOut
                    && mode_at_rest(ode, t, &run.ybuf) == ReelMode::Running
                {
                    return;
                }
                ode.mode.reel = ReelMode::Stalled;
                EventName::ReelStall
            }
            EventKind::ReelRestart => {
                ode.mode.reel = ReelMode::Running;
                EventName::ReelRestart
            }
            _ => unreachable!("not a reel event: {kind:?}"),
        };
        obs.on_event(&Event {
            time_s: t,
            kind: name,
            detail: String::new(),
        });
    }

    /// A running reel at rest when the bodies start apart turns only if the
    /// exit tension exceeds its resistance.
    fn start(&self, ode: &mut TetherOde<'_>, y0: &[f64]) {
        if !ode.mode.joined && ode.mode.reel == ReelMode::Running {
            ode.mode.reel = mode_at_rest(ode, 0.0, y0);
        }
    }
}
