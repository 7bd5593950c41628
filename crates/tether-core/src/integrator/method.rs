//! The interface between a driver and an integration method.
//!
//! - [`Method`]: the immutable, shareable description of a method and its
//!   run parameters (tolerances, controller, limits); it starts runs.
//! - [`MethodStepper`]: the per-run state of one method, advanced one
//!   accepted step at a time. It is `Clone` and serde-serialisable, so a
//!   run can be checkpointed and resumed bit for bit.
//! - [`AnyMethod`] and [`Stepper`]: the enums of this crate's methods and
//!   steppers, which a driver holds (they implement the traits by
//!   delegation), chosen by [`MethodKind`].
//!
//! Adding a method: write its description and stepper in a new file under
//! `integrator/`, implement the two traits, and add a variant to
//! [`MethodKind`], [`AnyMethod`] and [`Stepper`] (the `delegate!` macro
//! below forwards every call). The driver in `sim` does not change.

use std::fmt;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::{IntegrationError, OdeSystem, Stats, Tolerances};

/// What [`MethodStepper::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum StepOutcome {
    /// A step was accepted; `t()` advanced and the end is not reached yet.
    Accepted,
    /// Event function `index` fired; the step was truncated at its root `t`
    /// (which is now [`MethodStepper::t`]).
    Event {
        /// Index of the event function.
        index: usize,
        /// Located time of the sign change, s.
        t: f64,
    },
    /// `t()` equals the end time; further calls return `Finished` again.
    Finished,
}

/// An integration method with its run parameters: immutable, cheap to
/// clone, shareable between threads; one description drives any number of
/// runs.
pub trait Method: Clone + fmt::Debug + Send + Sync {
    /// The per-run state this method creates.
    type Stepper: MethodStepper;

    /// Short name of the method, e.g. `"DOPRI5"`.
    fn name(&self) -> &'static str;

    /// The error tolerances.
    fn tolerances(&self) -> Tolerances;

    /// Starts a run on `sys` from `(t0, y0)` towards `t_end` (times in s).
    ///
    /// Validates `t0 < t_end` (both finite), `y0.len() == sys.dim()`, `y0`
    /// finite and `sys.n_events() <= sys.max_events()`; evaluates
    /// `f(t0, y0)` (which must be finite), chooses the first step and takes
    /// the event functions' values at `t0` as the reference signs.
    fn start<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Self::Stepper, IntegrationError>;
}

/// The per-run state of a method: the current point, the controller's
/// memory, the dense output of the last step, the event bookkeeping and
/// the work counters.
///
/// `Clone` and serde-serialisable: a deserialised stepper continues exactly
/// as the original would (bit-identical steps), given the same system.
/// Scratch memory is not part of the serialised form; it is allocated again
/// when the stepper is deserialised.
pub trait MethodStepper: Clone + fmt::Debug + Send + Serialize + DeserializeOwned {
    /// Advances by one accepted step (trying smaller steps after
    /// rejections), the last one clipped to land exactly on the end time.
    ///
    /// Then checks the active events between [`MethodStepper::t_prev`] and
    /// the new point. If some event functions changed sign in their
    /// [`Direction`](super::Direction), the roots are located on the dense
    /// output to `|dt| <= 1e-12 max(1, |t|)` (s) and the step is truncated
    /// at the earliest one (`t = t_event`, `y = dense(t_event)`; `f` is
    /// evaluated there by the next call), which is returned as
    /// [`StepOutcome::Event`]. Other events that crossed within that
    /// tolerance of the same time are returned by the following calls,
    /// lowest index first, unless [`MethodStepper::restart`] intervenes.
    /// Calling `step` again without a restart continues from the truncated
    /// point.
    ///
    /// An event function that is exactly 0 at the start of a step takes its
    /// reference sign just after the start, so a state left on the surface
    /// does not re-fire, while coming back to it does. Only sign changes
    /// between the ends of a step are seen: a step that crosses the same
    /// surface twice reports nothing, so bound the step (e.g.
    /// [`Dopri5::with_h_max`](super::Dopri5::with_h_max)) below the shortest interval between crossings
    /// that matters.
    ///
    /// Returns [`StepOutcome::Finished`] when the end time is reached (and
    /// on every later call). The dense output stays valid for
    /// `[t_prev, t]` after every outcome.
    ///
    /// # Errors
    /// [`IntegrationError::StepSizeUnderflow`] or
    /// [`IntegrationError::NonFinite`] when the step size falls below
    /// `max(h_min, 16 eps max(1, |t|))` (the latter when the last trial
    /// produced NaN or infinity), [`IntegrationError::MaxSteps`] when the
    /// step budget is spent, [`IntegrationError::DimensionMismatch`] if
    /// `sys.dim()` changed. The state is left at the last accepted point.
    fn step<S: OdeSystem + ?Sized>(&mut self, sys: &mut S)
        -> Result<StepOutcome, IntegrationError>;

    /// Continues from a state changed by the caller (a discrete event):
    /// evaluates `f(t, y)` (counted), forgets the controller's error memory,
    /// keeps the current step-size proposal (capped by the largest step and
    /// the remaining interval) and takes the event values at `(t, y)` as the
    /// new reference signs (`sys.n_events()` may have changed, up to
    /// `sys.max_events()`). Forgets events pending from the last step.
    ///
    /// Normally `t` is the current [`MethodStepper::t`]; another time is
    /// accepted (it must be finite and `<= t_end`), in which case the dense
    /// output becomes the constant `y`.
    ///
    /// # Errors
    /// [`IntegrationError::InvalidInterval`],
    /// [`IntegrationError::DimensionMismatch`],
    /// [`IntegrationError::NonFinite`] (for `y` or `f(t, y)`),
    /// [`IntegrationError::InvalidParameter`] (`n_events` too large). On an
    /// error other than a non-finite `f`, nothing is changed.
    fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError>;

    /// Moves the end time, s (finite, `>= t()`); e.g. to extend a finished
    /// run.
    fn set_t_end(&mut self, t_end: f64) -> Result<(), IntegrationError>;

    /// Cuts the last step short at `t`, s (`t_prev() <= t <= t()`), as an
    /// event does: the current point becomes the dense output's value at
    /// `t`, the dense output still covers `[t_prev, t]`, and `f` is
    /// evaluated by the next [`MethodStepper::step`] or
    /// [`MethodStepper::restart`]. Used when the caller changes the system at
    /// a time inside the last step (the run's inputs); it then restarts.
    ///
    /// # Errors
    /// [`IntegrationError::InvalidInterval`] if `t` is outside the last
    /// step; nothing is changed.
    fn truncate(&mut self, t: f64) -> Result<(), IntegrationError>;

    /// Evaluates the dense output (continuous extension) of the last step
    /// at `t`, s, meant for `t` in `[t_prev, t]` (outside, the polynomial is
    /// extrapolated), into `out[..min(dim, out.len())]`.
    fn dense_eval(&self, t: f64, out: &mut [f64]);

    /// Current time, s.
    fn t(&self) -> f64;

    /// Start of the last step, s (the dense output covers `[t_prev, t]`).
    fn t_prev(&self) -> f64;

    /// End time, s.
    fn t_end(&self) -> f64;

    /// Current state.
    fn y(&self) -> &[f64];

    /// `f(t, y)` at the current point. Exception: right after a
    /// [`StepOutcome::Event`] that truncated a step (until the next `step`
    /// or `restart`, which evaluate `f`), a method may return the slope of
    /// its dense output at the event instead (DOPRI5 does: a 4th-order
    /// approximation of `f` that saves an RHS evaluation when the caller
    /// restarts anyway).
    fn dydt(&self) -> &[f64];

    /// Next proposed step size, s.
    fn h(&self) -> f64;

    /// Work counters so far.
    fn stats(&self) -> Stats;
}

/// Which integration method a run uses (`simulation.integrator` in
/// scenario files).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodKind {
    /// Automatic switching ([`Auto`](super::Auto)): DOPRI5 while the step
    /// is set by accuracy, the Rosenbrock-W method while DOPRI5 would sit at
    /// its stability limit (`"auto"`, the default). Systems without a
    /// Jacobian run DOPRI5 only.
    #[default]
    Auto,
    /// The Dormand–Prince 5(4) explicit Runge–Kutta pair with Hairer's PI
    /// step-size controller and 4th-order dense output ([`Dopri5`](super::Dopri5);
    /// `"dopri5"`).
    Dopri5,
    /// The Rosenbrock-W method ROS34PW2 ([`Rosenbrock`](super::Rosenbrock);
    /// `"rosenbrock"`, also accepted as `"ros34pw2"`).
    Rosenbrock,
    /// The order-4 Rosenbrock method RODAS4P ([`Rosenbrock`](super::Rosenbrock)
    /// with [`RosenbrockKind::Rodas4p`](super::RosenbrockKind::Rodas4p);
    /// `"rodas4p"`).
    Rodas4p,
}

impl MethodKind {
    /// Every method, in the order of their scenario names.
    pub const ALL: [MethodKind; 4] = [
        MethodKind::Auto,
        MethodKind::Dopri5,
        MethodKind::Rosenbrock,
        MethodKind::Rodas4p,
    ];

    /// Every name accepted in scenario files, with the method it means
    /// (the methods' own names as aliases).
    pub const NAMES: [(&'static str, MethodKind); 5] = [
        ("auto", MethodKind::Auto),
        ("dopri5", MethodKind::Dopri5),
        ("rosenbrock", MethodKind::Rosenbrock),
        ("ros34pw2", MethodKind::Rosenbrock),
        ("rodas4p", MethodKind::Rodas4p),
    ];

    /// The name used in scenario files, e.g. `"dopri5"`.
    pub fn as_str(self) -> &'static str {
        match self {
            MethodKind::Auto => "auto",
            MethodKind::Dopri5 => "dopri5",
            MethodKind::Rosenbrock => "rosenbrock",
            MethodKind::Rodas4p => "rodas4p",
        }
    }

    /// The method named `name` in scenario files (any of
    /// [`MethodKind::NAMES`]), if any.
    pub fn from_name(name: &str) -> Option<MethodKind> {
        Self::NAMES
            .into_iter()
            .find(|(n, _)| *n == name)
            .map(|(_, k)| k)
    }
}

impl fmt::Display for MethodKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}
