//! Ground impact (`environment.ground`): a free node that reaches the
//! ground z = 0 stops there.
//!
//! Event `Ground(i)` for every flying node with free motion: g = z_i,
//! falling. The node is set on the ground (z = 0, velocity 0) and is no
//! longer integrated; an end body's impact time and point go to the
//! summary (ranges, impact times) and close the steady-state window. The
//! run ends when every free end body is down.
//!
//! This is the default (`environment.ground_contact = "stop"`); with
//! `"contact"` the feature is off and the ground acts through the penalty
//! contact with friction of
//! [`forces::ground_contact`](crate::forces::ground_contact).

use super::Feature;
use super::RunState;
use crate::config::EndMotion;
use crate::integrator::Direction;
use crate::model::{node_name, pos, EventKind, TetherOde};
use crate::output::{Event, EventName, Observer};

/// Nodes stop on the ground.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ground;

impl Feature for Ground {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        let p = ode.p;
        for i in 0..=p.chain.elements {
            if ode.is_flying(i) && matches!(p.motion(i), EndMotion::Free) {
                events.push(EventKind::Ground(i));
            }
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        matches!(kind, EventKind::Ground(_))
    }

    fn value(&self, _ode: &TetherOde<'_>, kind: EventKind, _t: f64, y: &[f64]) -> f64 {
        let EventKind::Ground(i) = kind else {
            unreachable!("not a ground impact: {kind:?}")
        };
        y[6 * i + 2]
    }

    fn direction(&self, _kind: EventKind) -> Direction {
        Direction::Falling
    }

    fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        run: &mut RunState,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let EventKind::Ground(i) = kind else {
            unreachable!("not a ground impact: {kind:?}")
        };
        let n = ode.p.chain.elements;
        ode.mode.down[i] = true;
        run.ybuf[6 * i + 2] = 0.0;
        run.ybuf[6 * i + 3..6 * i + 6].fill(0.0);
        let point = pos(&run.ybuf, i);
        if i == 0 {
            run.impacts[0] = Some((t, point));
            run.tracker.close_window();
        } else if i == n {
            run.impacts[1] = Some((t, point));
            run.tracker.close_window();
        }
        obs.on_event(&Event {
            time_s: t,
            kind: EventName::GroundImpact,
            detail: node_name(i, n),
        });
    }

    /// Every free end body is down (and there is at least one).
    fn ends_run(&self, ode: &TetherOde<'_>) -> bool {
        let p = ode.p;
        let n = p.chain.elements;
        let free: Vec<usize> = [0, n]
            .into_iter()
            .filter(|&i| matches!(p.motion(i), EndMotion::Free))
            .collect();
        !free.is_empty() && free.iter().all(|&i| ode.mode.down[i])
    }
}
