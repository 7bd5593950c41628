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
//! [`MethodKind`] (`simulation.integrator` in scenario files; default
//! automatic switching).
//!
//! | file | what |
//! |---|---|
//! | `method.rs` | the [`Method`] and [`MethodStepper`] traits, [`MethodKind`], [`AnyMethod`], [`Stepper`], [`StepOutcome`] |
//! | `dopri5.rs` | Dormand–Prince 5(4): [`Dopri5`] and [`Dopri5Stepper`] |
//! | `tableau.rs` | the published tableaux: Butcher ([`tableau::DOPRI5`], exact rationals, with stability polynomials and radii) and Rosenbrock ([`tableau::ROS34PW2`], [`tableau::RODAS4P`]) |
//! | `controller.rs` | Hairer's PI step-size controller ([`PiController`]) and the initial step `HINIT` |
//! | `dense.rs` | DOPRI5's continuous extension (`CONTD5`) |
//! | `events.rs` | event detection and root location on the dense output ([`Direction`]) |
//! | `rosenbrock.rs` | Rosenbrock-W methods (ROS34PW2): [`Rosenbrock`] and [`RosenbrockStepper`] |
//! | `auto.rs` | automatic switching between DOPRI5 and the Rosenbrock method: [`Auto`], [`AutoStepper`] |
//! | `hermite.rs` | the cubic Hermite dense output of the Rosenbrock steps |
//! | `jacobian.rs` | the Jacobian door for stiff methods ([`WSupport`], [`WUpdate`]), the O(n) block-tridiagonal LU ([`BlockTridiagonal`]) and a dense LU |
//! | `options.rs`, `stats.rs`, `error.rs` | [`Tolerances`], [`Stats`], [`IntegrationError`] |
//! | `problems.rs` | standard test problems |
//!
//! A new method is a new file here implementing [`Method`] and
//! [`MethodStepper`], plus one variant in each of [`MethodKind`],
//! [`AnyMethod`] and [`Stepper`]; the driver (`sim`) does not change. An
//! explicit Runge–Kutta pair puts its tableau in `tableau.rs`; an implicit
//! or Rosenbrock method gets the Jacobian through
//! [`OdeSystem::w_support`] and its companions.
//!
//! Nothing here allocates after a stepper is created.

mod any;
mod auto;
mod coef;
mod controller;
mod dense;
mod dopri5;
mod error;
mod events;
mod hermite;
mod jacobian;
mod method;
mod options;
pub mod problems;
mod rosenbrock;
mod stats;
pub mod tableau;

pub use any::{AnyMethod, Stepper};
pub use auto::{Active, Auto, AutoStepper, Switching};
pub use controller::PiController;
pub use dopri5::{Dopri5, Dopri5Stepper, DEFAULT_STABILITY_GUARD, STABLE_H_RHO};
pub use error::IntegrationError;
pub use events::Direction;
pub use jacobian::{BlockTridiagonal, DenseLu, JacobianUnavailable, Singular, WSupport, WUpdate};
pub use method::{Method, MethodKind, MethodStepper, StepOutcome};
pub use options::Tolerances;
pub use rosenbrock::{Rosenbrock, RosenbrockKind, RosenbrockStepper};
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

    /// Where the state's second error-norm group begins (`<= dim()`).
    ///
    /// The integrators' scaled error norm sums the squared scaled errors of
    /// every component but takes the mean over `[0, split)` only,
    /// `√(Σ_all e_i² / split)` (Hairer's RMS when `split == dim()`, the
    /// default), and the initial step (`HINIT`) takes the smaller of the
    /// steps the two groups ask for (see `controller.rs`). The tether model
    /// puts its rigid ends' rotational states (`crate::rigid`) in the
    /// second group, so that a body that never turns leaves the step sizes
    /// of the translational state exactly as without it.
    fn error_norm_split(&self) -> usize {
        self.dim()
    }

    /// Human-readable name of state component `i` (e.g. "bead 17 velocity
    /// z"), used in error messages. Default: "component i".
    fn component_name(&self, i: usize) -> String {
        format!("component {i}")
    }

    /// How the system provides the matrix `W ≈ J = ∂f/∂y` that linearly
    /// implicit methods ([`Rosenbrock`]) factor as `σ I − W` once per step
    /// attempt: not at all (the default; such methods refuse the system),
    /// as a dense matrix ([`OdeSystem::dense_jacobian`]) that the method
    /// factors itself, or with its own structure-exploiting factorisation
    /// ([`OdeSystem::w_update`], [`OdeSystem::w_factor`],
    /// [`OdeSystem::w_solve`]; the bead chain's O(n) block-tridiagonal one).
    fn w_support(&self) -> WSupport {
        WSupport::None
    }

    /// For [`WSupport::Dense`]: writes `J = ∂f/∂y` at `(t, y)` (`f` =
    /// `f(t, y)`) row-major into `jac` (`dim()²` entries). Default:
    /// [`JacobianUnavailable`].
    fn dense_jacobian(
        &mut self,
        _t: f64,
        _y: &[f64],
        _f: &[f64],
        _jac: &mut [f64],
    ) -> Result<(), JacobianUnavailable> {
        Err(JacobianUnavailable)
    }

    /// For [`WSupport::Own`]: evaluates and keeps `W` at `(t, y)` (`f` =
    /// `f(t, y)`), for the next [`OdeSystem::w_factor`] calls. Returns what
    /// it cost and a bound on `W`'s spectral radius. Default:
    /// [`JacobianUnavailable`].
    fn w_update(
        &mut self,
        _t: f64,
        _y: &[f64],
        _f: &[f64],
    ) -> Result<WUpdate, JacobianUnavailable> {
        Err(JacobianUnavailable)
    }

    /// For [`WSupport::Own`]: factors `σ I − W` (`σ > 0`, 1/s) of the last
    /// [`OdeSystem::w_update`]. Default: [`JacobianUnavailable`].
    fn w_factor(&mut self, _sigma: f64) -> Result<(), JacobianUnavailable> {
        Err(JacobianUnavailable)
    }

    /// For [`WSupport::Own`]: overwrites `x` with `(σ I − W)⁻¹ x`, using the
    /// last [`OdeSystem::w_factor`]. Must not allocate.
    fn w_solve(&mut self, _x: &mut [f64]) {}

    /// A cheap upper bound on the spectral radius of `∂f/∂y` near `(t, y)`,
    /// 1/s, valid also where the system's stiff parts may switch on within
    /// a step (the bead chain: every element taut), without evaluating `f`;
    /// `None` (the default) if the system has none. Automatic switching
    /// uses it after a restart to choose the method for the next step.
    fn stiffness_bound(&mut self, _t: f64, _y: &[f64]) -> Option<f64> {
        None
    }
}
