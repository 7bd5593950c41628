//! The enums of this crate's methods and steppers, [`AnyMethod`] and
//! [`Stepper`]: what a driver holds (and checkpoints), implementing
//! [`Method`] and [`MethodStepper`] by delegation to the method chosen by
//! [`MethodKind`]. Adding a method adds a variant here.

use serde::{Deserialize, Serialize};

use super::method::{Method, MethodKind, MethodStepper, StepOutcome};
use super::{
    Auto, AutoStepper, Dopri5, Dopri5Stepper, IntegrationError, OdeSystem, Rosenbrock,
    RosenbrockStepper, Stats, Tolerances,
};

/// Any of this crate's methods (what a driver holds); implements [`Method`]
/// by delegation, with [`Stepper`] as its per-run state.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyMethod {
    /// Dormand–Prince 5(4).
    Dopri5(Dopri5),
    /// A Rosenbrock-W method.
    Rosenbrock(Rosenbrock),
    /// Automatic switching between the two.
    Auto(Box<Auto>),
}

impl AnyMethod {
    /// Which method this is.
    pub fn kind(&self) -> MethodKind {
        match self {
            AnyMethod::Dopri5(_) => MethodKind::Dopri5,
            AnyMethod::Rosenbrock(m) => m.kind().into(),
            AnyMethod::Auto(_) => MethodKind::Auto,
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
            AnyMethod::Rosenbrock(m) => m.name(),
            AnyMethod::Auto(m) => m.name(),
        }
    }

    fn tolerances(&self) -> Tolerances {
        match self {
            AnyMethod::Dopri5(m) => m.tolerances(),
            AnyMethod::Rosenbrock(m) => m.tolerances(),
            AnyMethod::Auto(m) => m.tolerances(),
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
            AnyMethod::Rosenbrock(m) => m
                .start(sys, t0, y0, t_end)
                .map(|s| Stepper::Rosenbrock(Box::new(s))),
            AnyMethod::Auto(m) => m
                .start(sys, t0, y0, t_end)
                .map(|s| Stepper::Auto(Box::new(s))),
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
// The variants' sizes differ (DOPRI5's state inline, the others boxed): the
// run holds one stepper, so the size does not matter, and the explicit
// method is not put behind an indirection.
#[allow(clippy::large_enum_variant)]
pub enum Stepper {
    /// A run of [`Dopri5`].
    Dopri5(Dopri5Stepper),
    /// A run of [`Rosenbrock`].
    Rosenbrock(Box<RosenbrockStepper>),
    /// A run of [`Auto`].
    Auto(Box<AutoStepper>),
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
            Stepper::Rosenbrock($s) => $call,
            Stepper::Auto($s) => $call,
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
            Stepper::Rosenbrock(s) => s.kind().into(),
            Stepper::Auto(_) => MethodKind::Auto,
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
        assert_eq!(MethodKind::default(), MethodKind::Auto);
        assert_eq!(MethodKind::from_name("rk4"), None);
        assert_eq!(
            MethodKind::from_name("ros34pw2"),
            Some(MethodKind::Rosenbrock)
        );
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
