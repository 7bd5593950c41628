//! Switching times of the applied forces (`[[applied_force]]`, each a
//! constant force over a window [start, end)) and the acceleration jumps of
//! a prescribed path given as velocities (`crate::history`).
//!
//! An applied force switches on or off at a time, not at a state: the
//! right-hand side is discontinuous there, so the integrator must stop on
//! it. Event `Mark`: g = t − t_k for the next switching time t_k (sorted,
//! unique, `SpaceModel::marks`), rising; applying it moves on to the next
//! time after t. Times at or before 0 are passed at the start.

use super::Feature;
use super::RunState;
use crate::model::{EventKind, TetherOde};
use crate::output::Observer;

/// Stops the integrator where an applied force switches.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Marks;

impl Feature for Marks {
    fn schedule(&self, ode: &TetherOde<'_>, events: &mut Vec<EventKind>) {
        if !ode.mode.joined && ode.mode.space.next_mark < ode.p.space.marks.len() {
            events.push(EventKind::Mark);
        }
    }

    fn owns(&self, kind: EventKind) -> bool {
        kind == EventKind::Mark
    }

    fn value(&self, ode: &TetherOde<'_>, _kind: EventKind, t: f64, _y: &[f64]) -> f64 {
        t - ode.p.space.marks[ode.mode.space.next_mark]
    }

    fn apply(
        &self,
        ode: &mut TetherOde<'_>,
        _run: &mut RunState,
        _kind: EventKind,
        t: f64,
        _obs: &mut dyn Observer,
    ) {
        let marks = &ode.p.space.marks;
        let sp = &mut ode.mode.space;
        while sp.next_mark < marks.len() && marks[sp.next_mark] <= t {
            sp.next_mark += 1;
        }
    }

    /// Passes the switching times at or before the start.
    fn due_at_start(&self, ode: &mut TetherOde<'_>, _due: &mut Vec<EventKind>) {
        let marks = &ode.p.space.marks;
        let sp = &mut ode.mode.space;
        while sp.next_mark < marks.len() && marks[sp.next_mark] <= 0.0 {
            sp.next_mark += 1;
        }
    }
}
