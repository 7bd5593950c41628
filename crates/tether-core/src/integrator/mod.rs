//! Dormand–Prince 5(4) adaptive integrator with dense output and event location.
//!
//! The integrator is generic over [`OdeSystem`]: anything that can evaluate
//! `dy/dt = f(t, y)` into a caller-provided slice, and optionally a set of
//! event functions `g_i(t, y)` whose sign changes are located on the dense
//! output.
//!
//! The driver owns the loop: [`Dopri5`] is an immutable, shareable
//! description of the method and its tolerances; [`Stepper`] is the per-run
//! state (stage buffers, controller memory, counters) that the caller advances
//! one accepted step at a time with [`Stepper::step`]. Between steps the
//! caller may sample the dense output of the last step with
//! [`Stepper::dense_eval`], and after an event it may change the state and
//! call [`Stepper::restart`].
//!
//! Nothing here allocates after [`Stepper::new`].

mod controller;
mod dense;
mod error;
mod events;
mod options;
pub mod problems;
mod stats;
mod stepper;
mod tableau;

pub use controller::PiController;
pub use error::IntegrationError;
pub use events::Direction;
pub use options::{Dopri5, Tolerances};
pub use stats::Stats;
pub use stepper::{StepOutcome, Stepper};

/// A system of first-order ordinary differential equations `dy/dt = f(t, y)`,
/// with optional event functions.
///
/// `rhs` takes `&mut self` so that implementations can keep scratch memory
/// (and must not allocate in it).
pub trait OdeSystem {
    /// Number of state components.
    fn dim(&self) -> usize;

    /// Writes `f(t, y)` into `dydt` (`y.len() == dydt.len() == self.dim()`).
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]);

    /// Largest number of event functions this system will ever report
    /// (used to size buffers once). Default: 0.
    fn max_events(&self) -> usize {
        0
    }

    /// Number of event functions active now (`<= max_events()`); may change
    /// only across a [`Stepper::restart`]. Default: 0.
    fn n_events(&self) -> usize {
        0
    }

    /// Writes the values of the active event functions at `(t, y)` into
    /// `g[..self.n_events()]`. An event fires where `g_i` changes sign in
    /// the direction given by [`OdeSystem::event_direction`].
    fn events(&mut self, _t: f64, _y: &[f64], _g: &mut [f64]) {}

    /// Which sign changes of event `i` count. Default: both.
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Either
    }

    /// Human-readable name of state component `i` (e.g. "bead 17 velocity
    /// z"), used in error messages. Default: "component i".
    fn component_name(&self, i: usize) -> String {
        format!("component {i}")
    }
}
