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

use super::{Dopri5, Dopri5Stepper, IntegrationError, OdeSystem, Stats, Tolerances};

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
    /// [`Dopri5::with_h_max`]) below the shortest interval between crossings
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

/// Which integration method a run uses (`simulation.method` in scenario
/// files).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MethodKind {
    /// The Dormand–Prince 5(4) explicit Runge–Kutta pair with Hairer's PI
    /// step-size controller and 4th-order dense output ([`Dopri5`];
    /// `"dopri5"`, the default).
    #[default]
    Dopri5,
}

impl MethodKind {
    /// Every method, in the order of their scenario names.
    pub const ALL: [MethodKind; 1] = [MethodKind::Dopri5];

    /// The name used in scenario files, e.g. `"dopri5"`.
    pub fn as_str(self) -> &'static str {
        match self {
            MethodKind::Dopri5 => "dopri5",
        }
    }

    /// The method named `name` in scenario files, if any.
    pub fn from_name(name: &str) -> Option<MethodKind> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

impl fmt::Display for MethodKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Any of this crate's methods (what a driver holds); implements [`Method`]
/// by delegation, with [`Stepper`] as its per-run state.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyMethod {
    /// Dormand–Prince 5(4).
    Dopri5(Dopri5),
}

impl AnyMethod {
    /// Which method this is.
    pub fn kind(&self) -> MethodKind {
        match self {
            AnyMethod::Dopri5(_) => MethodKind::Dopri5,
        }
    }
}

impl From<Dopri5> for AnyMethod {
    fn from(m: Dopri5) -> Self {
        AnyMethod::Dopri5(m)
    }
}

impl Method for AnyMethod {
    type Stepper = Stepper;

    fn name(&self) -> &'static str {
        match self {
            AnyMethod::Dopri5(m) => m.name(),
        }
    }

    fn tolerances(&self) -> Tolerances {
        match self {
            AnyMethod::Dopri5(m) => m.tolerances(),
        }
    }

    fn start<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Stepper, IntegrationError> {
        match self {
            AnyMethod::Dopri5(m) => m.start(sys, t0, y0, t_end).map(Stepper::Dopri5),
        }
    }
}

/// The per-run state of any of this crate's methods: what a driver holds
/// and checkpoints. Implements [`MethodStepper`] by delegation, and has the
/// same calls as inherent methods (no trait import needed).
///
/// Serialised (serde) as the method's name in snake case with its
/// stepper's state, e.g. `{"dopri5": {...}}`.
///
/// # Example
///
/// ```
/// use tether_core::integrator::{Dopri5, OdeSystem, StepOutcome, Stepper};
///
/// struct Decay;
/// impl OdeSystem for Decay {
///     fn dim(&self) -> usize {
///         1
///     }
///     fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
///         dydt[0] = -y[0];
///     }
/// }
///
/// let method = Dopri5::new(1e-10, 1e-12)?;
/// let mut sys = Decay;
/// let mut stepper = Stepper::new(&method, &mut sys, 0.0, &[1.0], 1.0)?;
/// while stepper.step(&mut sys)? != StepOutcome::Finished {}
/// assert_eq!(stepper.t(), 1.0);
/// assert!((stepper.y()[0] - (-1.0f64).exp()).abs() < 1e-9);
/// # Ok::<(), tether_core::integrator::IntegrationError>(())
/// ```
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stepper {
    /// A run of [`Dopri5`].
    Dopri5(Dopri5Stepper),
}

impl From<Dopri5Stepper> for Stepper {
    fn from(s: Dopri5Stepper) -> Self {
        Stepper::Dopri5(s)
    }
}

/// Forwards a call to the stepper inside each variant.
macro_rules! delegate {
    ($self:expr, $s:ident => $call:expr) => {
        match $self {
            Stepper::Dopri5($s) => $call,
        }
    };
}

impl Stepper {
    /// Starts a run of `method` (any [`Method`] whose stepper converts into
    /// a `Stepper`, e.g. [`Dopri5`] or [`AnyMethod`]); see
    /// [`Method::start`].
    pub fn new<M, S>(
        method: &M,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Self, IntegrationError>
    where
        M: Method,
        M::Stepper: Into<Stepper>,
        S: OdeSystem + ?Sized,
    {
        method.start(sys, t0, y0, t_end).map(Into::into)
    }

    /// Which method this run uses.
    pub fn kind(&self) -> MethodKind {
        match self {
            Stepper::Dopri5(_) => MethodKind::Dopri5,
        }
    }

    /// See [`MethodStepper::step`].
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
    ) -> Result<StepOutcome, IntegrationError> {
        delegate!(self, s => s.step(sys))
    }

    /// See [`MethodStepper::restart`].
    pub fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError> {
        delegate!(self, s => s.restart(sys, t, y))
    }

    /// See [`MethodStepper::set_t_end`].
    pub fn set_t_end(&mut self, t_end: f64) -> Result<(), IntegrationError> {
        delegate!(self, s => s.set_t_end(t_end))
    }

    /// See [`MethodStepper::truncate`].
    pub fn truncate(&mut self, t: f64) -> Result<(), IntegrationError> {
        delegate!(self, s => s.truncate(t))
    }

    /// See [`MethodStepper::dense_eval`].
    pub fn dense_eval(&self, t: f64, out: &mut [f64]) {
        delegate!(self, s => s.dense_eval(t, out))
    }

    /// Current time, s.
    pub fn t(&self) -> f64 {
        delegate!(self, s => s.t())
    }

    /// Start of the last step, s.
    pub fn t_prev(&self) -> f64 {
        delegate!(self, s => s.t_prev())
    }

    /// End time, s.
    pub fn t_end(&self) -> f64 {
        delegate!(self, s => s.t_end())
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        delegate!(self, s => s.y())
    }

    /// See [`MethodStepper::dydt`].
    pub fn dydt(&self) -> &[f64] {
        delegate!(self, s => s.dydt())
    }

    /// Next proposed step size, s.
    pub fn h(&self) -> f64 {
        delegate!(self, s => s.h())
    }

    /// Work counters so far.
    pub fn stats(&self) -> Stats {
        delegate!(self, s => s.stats())
    }
}

impl MethodStepper for Stepper {
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
    ) -> Result<StepOutcome, IntegrationError> {
        Stepper::step(self, sys)
    }

    fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError> {
        Stepper::restart(self, sys, t, y)
    }

    fn set_t_end(&mut self, t_end: f64) -> Result<(), IntegrationError> {
        Stepper::set_t_end(self, t_end)
    }

    fn truncate(&mut self, t: f64) -> Result<(), IntegrationError> {
        Stepper::truncate(self, t)
    }

    fn dense_eval(&self, t: f64, out: &mut [f64]) {
        Stepper::dense_eval(self, t, out)
    }

    fn t(&self) -> f64 {
        Stepper::t(self)
    }

    fn t_prev(&self) -> f64 {
        Stepper::t_prev(self)
    }

    fn t_end(&self) -> f64 {
        Stepper::t_end(self)
    }

    fn y(&self) -> &[f64] {
        Stepper::y(self)
    }

    fn dydt(&self) -> &[f64] {
        Stepper::dydt(self)
    }

    fn h(&self) -> f64 {
        Stepper::h(self)
    }

    fn stats(&self) -> Stats {
        Stepper::stats(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn method_kind_names_round_trip() {
        for k in MethodKind::ALL {
            assert_eq!(MethodKind::from_name(k.as_str()), Some(k));
        }
        assert_eq!(MethodKind::default(), MethodKind::Dopri5);
        assert_eq!(MethodKind::from_name("rk4"), None);
        assert_eq!(MethodKind::Dopri5.to_string(), "dopri5");
    }

    /// The enum the driver checkpoints goes through serde tagged with the
    /// method's name and continues bit for bit.
    #[test]
    fn stepper_enum_round_trips_tagged() {
        use super::super::problems::Arenstorf;
        let m = AnyMethod::from(Dopri5::new(1e-8, 1e-8).unwrap());
        assert_eq!((m.kind(), m.name()), (MethodKind::Dopri5, "DOPRI5"));
        let mut sys = Arenstorf;
        let mut a = Stepper::new(&m, &mut sys, 0.0, &Arenstorf::Y0, 2.0).unwrap();
        for _ in 0..20 {
            a.step(&mut sys).unwrap();
        }
        let json = serde_json::to_string(&a).unwrap();
        assert!(json.starts_with("{\"dopri5\":{"), "{}", &json[..40]);
        let mut b: Stepper = serde_json::from_str(&json).unwrap();
        assert_eq!(b.kind(), MethodKind::Dopri5);
        loop {
            let (oa, ob) = (a.step(&mut sys).unwrap(), b.step(&mut sys).unwrap());
            assert_eq!(oa, ob);
            assert_eq!(a.t().to_bits(), b.t().to_bits());
            assert!(a
                .y()
                .iter()
                .zip(b.y())
                .all(|(x, y)| x.to_bits() == y.to_bits()));
            if oa == StepOutcome::Finished {
                break;
            }
        }
        assert_eq!(a.stats(), b.stats());
    }

    #[test]
    fn driver_types_are_send_and_methods_sync() {
        fn send<T: Send>() {}
        fn sync<T: Send + Sync>() {}
        send::<Stepper>();
        sync::<AnyMethod>();
    }
}
