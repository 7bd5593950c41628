//! The method description: tolerances, step-size limits and controller.

use super::{IntegrationError, PiController};

/// Smallest accepted relative tolerance (about 45 ulps of 1).
const RTOL_MIN: f64 = 1e-14;

/// Error tolerances: a component `i` of a step is acceptable when its local
/// error estimate is below `atol + rtol * max(|y_i|, |y_new_i|)` (in the
/// root-mean-square over components).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tolerances {
    /// Relative tolerance, finite and in `[1e-14, 1]`.
    pub rtol: f64,
    /// Absolute tolerance, finite and `> 0` (units of the state).
    pub atol: f64,
}

impl Tolerances {
    /// Checks both ranges; the error names the offending field.
    pub fn validate(&self) -> Result<(), IntegrationError> {
        if !(self.rtol >= RTOL_MIN && self.rtol <= 1.0) {
            return Err(IntegrationError::InvalidParameter {
                name: "rtol",
                value: self.rtol,
                expected: "finite, in [1e-14, 1]",
            });
        }
        if !(self.atol > 0.0 && self.atol.is_finite()) {
            return Err(IntegrationError::InvalidParameter {
                name: "atol",
                value: self.atol,
                expected: "finite and > 0",
            });
        }
        Ok(())
    }
}

/// The Dormand–Prince 5(4) method with its run parameters.
///
/// Immutable and cheap to clone; one `Dopri5` can drive any number of
/// [`Stepper`](super::Stepper)s, on any threads. Build it with
/// [`Dopri5::new`] and the `with_*` methods, each of which validates its
/// argument.
#[derive(Clone, Debug, PartialEq)]
pub struct Dopri5 {
    pub(crate) rtol: f64,
    pub(crate) atol: f64,
    pub(crate) h_init: Option<f64>,
    pub(crate) h_max: f64,
    pub(crate) h_min: f64,
    pub(crate) max_steps: u64,
    pub(crate) controller: PiController,
}

impl Dopri5 {
    /// The method with tolerances `rtol` (finite, in `[1e-14, 1]`) and
    /// `atol` (finite, `> 0`); no step-size limit, automatic initial step,
    /// at most 10 000 000 step attempts, Hairer's default controller.
    pub fn new(rtol: f64, atol: f64) -> Result<Self, IntegrationError> {
        Self::from_tolerances(Tolerances { rtol, atol })
    }

    /// Same as [`Dopri5::new`].
    pub fn from_tolerances(tol: Tolerances) -> Result<Self, IntegrationError> {
        tol.validate()?;
        Ok(Self {
            rtol: tol.rtol,
            atol: tol.atol,
            h_init: None,
            h_max: f64::INFINITY,
            h_min: 0.0,
            max_steps: 10_000_000,
            controller: PiController::default(),
        })
    }

    /// Largest step size, `> 0` (may be `+inf`, the default).
    pub fn with_h_max(mut self, h_max: f64) -> Result<Self, IntegrationError> {
        if h_max.is_nan() || h_max <= 0.0 {
            return Err(IntegrationError::InvalidParameter {
                name: "h_max",
                value: h_max,
                expected: "> 0 (may be +inf)",
            });
        }
        self.h_max = h_max;
        Ok(self)
    }

    /// Fixed first step size (finite, `> 0`) instead of Hairer's `HINIT`
    /// estimate; still capped by `h_max`.
    pub fn with_h_init(mut self, h0: f64) -> Result<Self, IntegrationError> {
        if !(h0 > 0.0 && h0.is_finite()) {
            return Err(IntegrationError::InvalidParameter {
                name: "h_init",
                value: h0,
                expected: "finite and > 0",
            });
        }
        self.h_init = Some(h0);
        Ok(self)
    }

    /// Smallest step size the controller may propose (finite, `>= 0`); a
    /// smaller one is a [`IntegrationError::StepSizeUnderflow`]. The default 0
    /// leaves only the round-off limit `16 eps max(1, |t|)`.
    pub fn with_h_min(mut self, h_min: f64) -> Result<Self, IntegrationError> {
        if !(h_min >= 0.0 && h_min.is_finite()) {
            return Err(IntegrationError::InvalidParameter {
                name: "h_min",
                value: h_min,
                expected: "finite and >= 0",
            });
        }
        self.h_min = h_min;
        Ok(self)
    }

    /// Budget of step attempts (accepted + rejected) per [`Stepper`](super::Stepper), `>= 1`.
    pub fn with_max_steps(mut self, n: u64) -> Result<Self, IntegrationError> {
        if n == 0 {
            return Err(IntegrationError::InvalidParameter {
                name: "max_steps",
                value: 0.0,
                expected: ">= 1",
            });
        }
        self.max_steps = n;
        Ok(self)
    }

    /// Replaces the step-size controller after checking its ranges
    /// ([`PiController::validate`]).
    pub fn with_controller(mut self, c: PiController) -> Result<Self, IntegrationError> {
        c.validate()?;
        self.controller = c;
        Ok(self)
    }

    /// Relative tolerance.
    pub fn rtol(&self) -> f64 {
        self.rtol
    }

    /// Absolute tolerance.
    pub fn atol(&self) -> f64 {
        self.atol
    }

    /// Both tolerances.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances {
            rtol: self.rtol,
            atol: self.atol,
        }
    }

    /// Largest step size.
    pub fn h_max(&self) -> f64 {
        self.h_max
    }

    /// Smallest step size the controller may propose (0: round-off limit only).
    pub fn h_min(&self) -> f64 {
        self.h_min
    }

    /// Fixed first step, if set.
    pub fn h_init(&self) -> Option<f64> {
        self.h_init
    }

    /// Budget of step attempts per run.
    pub fn max_steps(&self) -> u64 {
        self.max_steps
    }

    /// The step-size controller.
    pub fn controller(&self) -> PiController {
        self.controller
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn name_of(r: Result<Dopri5, IntegrationError>) -> &'static str {
        match r {
            Err(IntegrationError::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    }

    #[test]
    fn tolerances_are_validated() {
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e-16, 2.0] {
            assert_eq!(name_of(Dopri5::new(bad, 1e-9)), "rtol", "rtol = {bad}");
        }
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert_eq!(name_of(Dopri5::new(1e-6, bad)), "atol", "atol = {bad}");
        }
        let m = Dopri5::new(1e-6, 1e-9).unwrap();
        assert_eq!((m.rtol(), m.atol(), m.h_max()), (1e-6, 1e-9, f64::INFINITY));
        assert_eq!(
            m.tolerances(),
            Tolerances {
                rtol: 1e-6,
                atol: 1e-9
            }
        );
    }

    #[test]
    fn builders_validate() {
        let m = || Dopri5::new(1e-6, 1e-9).unwrap();
        assert_eq!(name_of(m().with_h_max(0.0)), "h_max");
        assert_eq!(name_of(m().with_h_max(f64::NAN)), "h_max");
        assert_eq!(name_of(m().with_h_init(-1.0)), "h_init");
        assert_eq!(name_of(m().with_h_init(f64::INFINITY)), "h_init");
        assert_eq!(name_of(m().with_h_min(-1.0)), "h_min");
        assert_eq!(name_of(m().with_max_steps(0)), "max_steps");
        let bad = PiController {
            fac_max: 0.5,
            ..PiController::default()
        };
        assert_eq!(name_of(m().with_controller(bad)), "fac_max");
        let ok = m()
            .with_h_max(0.5)
            .and_then(|m| m.with_h_init(1e-3))
            .and_then(|m| m.with_h_min(1e-12))
            .and_then(|m| m.with_max_steps(10))
            .unwrap();
        assert_eq!(ok.h_max(), 0.5);
        assert_eq!(ok.h_init(), Some(1e-3));
        assert_eq!(ok.h_min(), 1e-12);
        assert_eq!(ok.max_steps(), 10);
    }

    #[test]
    fn method_is_send_sync() {
        fn assert_send_sync<T: Send + Sync + Clone + std::fmt::Debug>() {}
        assert_send_sync::<Dopri5>();
    }
}
