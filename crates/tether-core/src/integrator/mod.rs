//! Time integration: the method interface, the methods, and the pieces
//! they share.
//!
//! The integrators are generic over [`OdeSystem`]: anything that can
//! evaluate `dy/dt = f(t, y)` into a caller-provided slice, and optionally a
//! set of event functions `g_i(t, y)` whose sign changes are located on the
//! dense output (and, for stiff methods, its Jacobian).
//!
//! The driver owns the loop. A [`Method`] is an immutable, shareable
//! description of a method and its run parameters (tolerances, step-size
//! limits, controller); [`Method::start`] gives its per-run state, a
//! [`MethodStepper`] (stage buffers, controller memory, dense output,
//! event bookkeeping, counters), which the caller advances one accepted
//! step at a time with [`MethodStepper::step`]. Between steps the caller
//! may sample the dense output of the last step with
//! [`MethodStepper::dense_eval`], and after an event it may change the
//! state and call [`MethodStepper::restart`]. Steppers are `Clone` and
//! serde-serialisable: a deserialised stepper continues bit for bit.
//! Drivers hold the enums [`AnyMethod`] and [`Stepper`], chosen by
//! [`MethodKind`] (`simulation.method` in scenario files).
//!
//! | file | what |
//! |---|---|
//! | `method.rs` | the [`Method`] and [`MethodStepper`] traits, [`MethodKind`], [`AnyMethod`], [`Stepper`], [`StepOutcome`] |
//! | `dopri5.rs` | Dormand–Prince 5(4): [`Dopri5`] and [`Dopri5Stepper`] |
//! | `tableau.rs` | the published Butcher tableaux ([`tableau::DOPRI5`]) as exact rationals, with their stability polynomials and radii |
//! | `controller.rs` | Hairer's PI step-size controller ([`PiController`]) and the initial step `HINIT` |
//! | `dense.rs` | DOPRI5's continuous extension (`CONTD5`) |
//! | `events.rs` | event detection and root location on the dense output ([`Direction`]) |
//! | `jacobian.rs` | the Jacobian door for stiff methods ([`BlockTridiagonal`], [`JacobianUnavailable`]) |
//! | `options.rs`, `stats.rs`, `error.rs` | [`Tolerances`], [`Stats`], [`IntegrationError`] |
//! | `problems.rs` | standard test problems |
//!
//! A new method is a new file here implementing [`Method`] and
//! [`MethodStepper`], plus one variant in each of [`MethodKind`],
//! [`AnyMethod`] and [`Stepper`]; the driver (`sim`) does not change. An
//! explicit Runge–Kutta pair puts its tableau in `tableau.rs`; an implicit
//! or Rosenbrock method gets the Jacobian through
//! [`OdeSystem::block_tridiagonal_jacobian`] or
//! [`OdeSystem::jacobian_vector_product`].
//!
//! Nothing here allocates after a stepper is created.

mod any;
mod coef;
mod controller;
mod dense;
mod dopri5;
mod error;
mod events;
mod jacobian;
mod method;
mod options;
pub mod problems;
mod stats;
pub mod tableau;

pub use any::{AnyMethod, Stepper};
pub use controller::PiController;
pub use dopri5::{Dopri5, Dopri5Stepper};
pub use error::IntegrationError;
pub use events::Direction;
pub use jacobian::{BlockTridiagonal, JacobianUnavailable};
pub use method::{Method, MethodKind, MethodStepper, StepOutcome};
pub use options::Tolerances;
pub use stats::Stats;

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
    /// only across a [`MethodStepper::restart`]. Default: 0.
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

    /// The Jacobian `J = ∂f/∂y` at `(t, y)` times `v`, into `jv` (all of
    /// length `dim()`): the matrix-free door for implicit and Rosenbrock
    /// methods (the explicit ones never call it). Default:
    /// [`JacobianUnavailable`].
    fn jacobian_vector_product(
        &mut self,
        _t: f64,
        _y: &[f64],
        _v: &[f64],
        _jv: &mut [f64],
    ) -> Result<(), JacobianUnavailable> {
        Err(JacobianUnavailable)
    }

    /// Block size of the block-tridiagonal Jacobian that
    /// [`OdeSystem::block_tridiagonal_jacobian`] fills (`dim()` must be a
    /// multiple of it), or `None` if the system does not provide one
    /// (default).
    fn jacobian_block_size(&self) -> Option<usize> {
        None
    }

    /// Writes the Jacobian `J = ∂f/∂y` at `(t, y)` into `jac` (sized by
    /// [`OdeSystem::jacobian_block_size`]): the door for stiff methods that
    /// factor `I − h γ J` block by block. Default: [`JacobianUnavailable`].
    fn block_tridiagonal_jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _jac: &mut BlockTridiagonal,
    ) -> Result<(), JacobianUnavailable> {
        Err(JacobianUnavailable)
    }
}
