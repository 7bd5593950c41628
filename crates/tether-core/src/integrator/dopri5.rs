//! The Dormand–Prince 5(4) method, DOPRI5: its description ([`Dopri5`]:
//! tolerances, step-size limits, controller) and its per-run state
//! ([`Dopri5Stepper`]: the step loop, with the trial step unrolled on the
//! coefficients of [`tableau::DOPRI5`](super::tableau::DOPRI5)).
//!
//! Each step evaluates 6 new stages (the 7th is the next step's first,
//! FSAL), advances with the 5th-order weights (local extrapolation), takes
//! the RMS norm of the difference to the embedded 4th-order solution scaled
//! by `atol + rtol max(|y|, |y_new|)` as the error, and lets Hairer's PI
//! controller ([`PiController`]) accept or reject it and choose the next
//! step. The first step is Hairer's `HINIT` estimate unless one is given.
//! Dense output: Hairer's `CONTD5` (see `dense.rs`).

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::controller::{error_norm, initial_step, ERR_OLD_INIT};
use super::dense::DenseOutput;
use super::events::EventState;
use super::method::{Method, MethodStepper, StepOutcome};
use super::tableau::DOPRI5;
use super::{IntegrationError, OdeSystem, PiController, Stats, Tolerances};

use super::coef::*;

/// The Dormand–Prince 5(4) method with its run parameters.
///
/// Immutable and cheap to clone; one `Dopri5` can drive any number of
/// [`Dopri5Stepper`]s, on any threads. Build it with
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
    pub(crate) stability_guard: f64,
}

/// The `h ρ` a step is retried with after the stability guard rejected it:
/// 0.9 × DOPRI5's stability boundary on the negative real axis (3.307).
pub const STABLE_H_RHO: f64 = 0.9 * 3.307;

/// Default stability guard: an accepted step whose stiffness estimate `h ρ`
/// exceeds this is rejected (see [`Dopri5::with_stability_guard`]).
pub const DEFAULT_STABILITY_GUARD: f64 = 5.0;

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
            stability_guard: DEFAULT_STABILITY_GUARD,
        })
    }

    /// The stability guard: an accepted step whose stiffness estimate `h ρ`
    /// (Hairer's, see [`Dopri5Stepper::h_rho`]) exceeds `limit` is rejected
    /// and retried with `h ρ` = [`STABLE_H_RHO`], so that a step that left
    /// the stability region, where the embedded error estimate may not see
    /// a growing stiff mode, is never kept. `limit > 0`; `+inf` turns the
    /// guard off. Default [`DEFAULT_STABILITY_GUARD`]: 1.5 × the largest
    /// radius of DOPRI5's stability region (3.40, at 120° from the positive
    /// real axis), so the step is outside the region in every direction.
    /// The estimate jumps for one step where the right-hand side has a kink
    /// (an element going slack or taut), so the guard acts on the second of
    /// two consecutive accepted steps beyond the limit.
    pub fn with_stability_guard(mut self, limit: f64) -> Result<Self, IntegrationError> {
        if limit.is_nan() || limit <= 0.0 {
            return Err(IntegrationError::InvalidParameter {
                name: "stability_guard",
                value: limit,
                expected: "> 0 (may be +inf)",
            });
        }
        self.stability_guard = limit;
        Ok(self)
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

    /// Budget of step attempts (accepted + rejected) per run, `>= 1`.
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

impl Method for Dopri5 {
    type Stepper = Dopri5Stepper;

    fn name(&self) -> &'static str {
        DOPRI5.name
    }

    fn tolerances(&self) -> Tolerances {
        Dopri5::tolerances(self)
    }

    fn start<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Dopri5Stepper, IntegrationError> {
        Dopri5Stepper::new(self, sys, t0, y0, t_end)
    }
}

/// One integration run of [`Dopri5`]: the current point, the stage buffers,
/// the controller memory, the dense output of the last step and the event
/// bookkeeping. Its calls are those of [`MethodStepper`].
///
/// All memory is allocated in [`Dopri5Stepper::new`] (or when it is
/// deserialised); `step`, `restart` and `dense_eval` do not allocate (as
/// long as the system's own methods do not).
///
/// # Serialised form
/// Every field that decides the continuation: the method parameters
/// (`rtol`, `atol`, `h_max` (`null` when unbounded), `h_min`, `max_steps`,
/// `controller`), the point (`t`, `t_prev`, `t_end`, `y`, `f` = f(t, y)),
/// the controller memory (`h`, `err_old`, `last_rejected`, `f_valid`), the
/// dense output of the last step, the event bookkeeping (reference signs
/// and pending events) and the work counters. The stage buffers are
/// scratch and are not written. Deserialising checks that the lengths are
/// consistent. Floats must go through the format exactly (e.g. serde_json
/// with its `float_roundtrip` feature, or a binary format); event values
/// may be non-finite, which JSON cannot carry.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(remote = "Self")]
pub struct Dopri5Stepper {
    rtol: f64,
    atol: f64,
    #[serde(with = "unbounded")]
    h_max: f64,
    h_min: f64,
    max_steps: u64,
    controller: PiController,
    n: usize,
    t: f64,
    t_prev: f64,
    t_end: f64,
    /// Next proposed step size.
    h: f64,
    err_old: f64,
    last_rejected: bool,
    /// Whether `f` holds `f(t, y)`.
    f_valid: bool,
    y: Vec<f64>,
    /// `f(t, y)`: the first stage of the next step (FSAL).
    f: Vec<f64>,
    dense: DenseOutput,
    events: EventState,
    stats: Stats,
    /// Hairer's stiffness estimate `h ρ` of the last accepted step
    /// (`h ‖f(y_new) − f(y₆)‖ / ‖y_new − y₆‖`, y₆ the 6th stage's state),
    /// 0 when it could not be formed.
    h_rho: f64,
    /// `h ρ` above which an accepted step is rejected ([`Dopri5::with_stability_guard`]).
    stability_guard: f64,
    #[serde(skip)]
    y_new: Vec<f64>,
    #[serde(skip)]
    y_stage: Vec<f64>,
    /// Stages `k2..k7`.
    #[serde(skip)]
    k: [Vec<f64>; 6],
}

/// `h_max = +inf` (no limit) as `None`, so that JSON can carry it.
pub(super) mod unbounded {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub(crate) fn serialize<S: Serializer>(h: &f64, s: S) -> Result<S::Ok, S::Error> {
        (*h != f64::INFINITY).then_some(*h).serialize(s)
    }

    pub(crate) fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

impl Serialize for Dopri5Stepper {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        Dopri5Stepper::serialize(self, s)
    }
}

impl<'de> Deserialize<'de> for Dopri5Stepper {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut s = Dopri5Stepper::deserialize(d)?;
        s.restore_scratch().map_err(serde::de::Error::custom)?;
        Ok(s)
    }
}

pub(super) fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

fn check_interval(t0: f64, t_end: f64) -> Result<(), IntegrationError> {
    if t0.is_finite() && t_end.is_finite() && t_end > t0 {
        Ok(())
    } else {
        Err(IntegrationError::InvalidInterval { t0, t_end })
    }
}

impl Dopri5Stepper {
    /// Starts a run of `method` on `sys` from `(t0, y0)` towards `t_end`.
    ///
    /// Validates `t0 < t_end` (both finite), `y0.len() == sys.dim()`, `y0`
    /// finite and `sys.n_events() <= sys.max_events()`; evaluates `f(t0, y0)`
    /// (which must be finite), chooses the first step by Hairer's `HINIT`
    /// (one more RHS evaluation) unless [`Dopri5::with_h_init`] was given,
    /// and evaluates the event functions at `t0` as the reference signs.
    pub fn new<S: OdeSystem + ?Sized>(
        method: &Dopri5,
        sys: &mut S,
        t0: f64,
        y0: &[f64],
        t_end: f64,
    ) -> Result<Self, IntegrationError> {
        check_interval(t0, t_end)?;
        let n = sys.dim();
        if y0.len() != n {
            return Err(IntegrationError::DimensionMismatch {
                expected: n,
                got: y0.len(),
            });
        }
        if let Some(i) = first_non_finite(y0) {
            return Err(IntegrationError::NonFinite {
                t: t0,
                component: sys.component_name(i),
            });
        }
        if method.h_min > method.h_max {
            return Err(IntegrationError::InvalidParameter {
                name: "h_min",
                value: method.h_min,
                expected: "<= h_max",
            });
        }
        let max_events = sys.max_events();
        let mut s = Dopri5Stepper {
            rtol: method.rtol,
            atol: method.atol,
            h_max: method.h_max,
            h_min: method.h_min,
            max_steps: method.max_steps,
            controller: method.controller,
            n,
            t: t0,
            t_prev: t0,
            t_end,
            h: 0.0,
            err_old: ERR_OLD_INIT,
            last_rejected: false,
            f_valid: false,
            y: y0.to_vec(),
            f: vec![0.0; n],
            dense: DenseOutput::new(n),
            events: EventState::new(max_events, n),
            stats: Stats::default(),
            h_rho: 0.0,
            stability_guard: method.stability_guard,
            y_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            k: std::array::from_fn(|_| vec![0.0; n]),
        };
        s.dense.set_constant(t0, y0);
        s.events.reset(sys, t0, y0, &mut s.stats)?;
        s.eval_f(sys)?;
        let h = match method.h_init {
            Some(h0) => h0,
            None => initial_step(
                sys,
                t0,
                &s.y,
                &s.f,
                s.rtol,
                s.atol,
                s.h_max,
                &mut s.y_new,
                &mut s.k[0],
                &mut s.stats,
            ),
        };
        s.h = h.min(s.h_max).max(s.h_min);
        Ok(s)
    }

    /// Allocates the scratch buffers of a deserialised stepper, after
    /// checking that the lengths of its state agree.
    fn restore_scratch(&mut self) -> Result<(), String> {
        let n = self.n;
        for (name, len) in [("y", self.y.len()), ("f", self.f.len())] {
            if len != n {
                return Err(format!(
                    "DOPRI5 stepper: {name} has {len} components, expected n = {n}"
                ));
            }
        }
        self.dense.check_dim(n)?;
        self.events.restore_scratch(n)?;
        self.y_new = vec![0.0; n];
        self.y_stage = vec![0.0; n];
        self.k = std::array::from_fn(|_| vec![0.0; n]);
        Ok(())
    }

    /// Evaluates `f(t, y)` into `f` (counted); errors if it is not finite.
    fn eval_f<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> Result<(), IntegrationError> {
        sys.rhs(self.t, &self.y, &mut self.f);
        self.stats.rhs_evals += 1;
        self.f_valid = false;
        if let Some(i) = first_non_finite(&self.f) {
            return Err(IntegrationError::NonFinite {
                t: self.t,
                component: sys.component_name(i),
            });
        }
        self.f_valid = true;
        Ok(())
    }

    /// One trial step of size `h` from `(t, y)` (with `f = f(t, y)`) to
    /// `t_new`: fills the stages `k2..k7` and `y_new`, returns Hairer's scaled error
    /// norm (NaN or infinite if something was not finite).
    #[allow(clippy::needless_range_loop)] // several arrays indexed in step
    fn attempt<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, t_new: f64) -> f64 {
        let n = self.n;
        let y = &self.y[..n];
        let ys = &mut self.y_stage[..n];
        let yn = &mut self.y_new[..n];
        let k1 = &self.f[..n];
        let [k2, k3, k4, k5, k6, k7] = &mut self.k;
        let (k2, k3, k4, k5, k6, k7) = (
            &mut k2[..n],
            &mut k3[..n],
            &mut k4[..n],
            &mut k5[..n],
            &mut k6[..n],
            &mut k7[..n],
        );
        for ((s, &y), &a) in ys.iter_mut().zip(y).zip(k1.iter()) {
            *s = y + h * (A21 * a);
        }
        sys.rhs(t + C2 * h, ys, k2);
        for (((s, &y), &a), &b) in ys.iter_mut().zip(y).zip(k1.iter()).zip(k2.iter()) {
            *s = y + h * (A31 * a + A32 * b);
        }
        sys.rhs(t + C3 * h, ys, k3);
        for ((((s, &y), &a), &b), &c) in ys
            .iter_mut()
            .zip(y)
            .zip(k1.iter())
            .zip(k2.iter())
            .zip(k3.iter())
        {
            *s = y + h * (A41 * a + A42 * b + A43 * c);
        }
        sys.rhs(t + C4 * h, ys, k4);
        for (((((s, &y), &a), &b), &c), &d) in ys
            .iter_mut()
            .zip(y)
            .zip(k1.iter())
            .zip(k2.iter())
            .zip(k3.iter())
            .zip(k4.iter())
        {
            *s = y + h * (A51 * a + A52 * b + A53 * c + A54 * d);
        }
        sys.rhs(t + C5 * h, ys, k5);
        for ((((((s, &y), &a), &b), &c), &d), &e) in ys
            .iter_mut()
            .zip(y)
            .zip(k1.iter())
            .zip(k2.iter())
            .zip(k3.iter())
            .zip(k4.iter())
            .zip(k5.iter())
        {
            *s = y + h * (A61 * a + A62 * b + A63 * c + A64 * d + A65 * e);
        }
        sys.rhs(t_new, ys, k6);
        for ((((((s, &y), &a), &c), &d), &e), &f) in yn
            .iter_mut()
            .zip(y)
            .zip(k1.iter())
            .zip(k3.iter())
            .zip(k4.iter())
            .zip(k5.iter())
            .zip(k6.iter())
        {
            *s = y + h * (B1 * a + B3 * c + B4 * d + B5 * e + B6 * f);
        }
        sys.rhs(t_new, yn, k7);
        self.stats.rhs_evals += 6;
        if n == 0 {
            return 0.0;
        }
        let split = sys.error_norm_split().min(n);
        let mut sums = [0.0; 2];
        for i in 0..n {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = self.atol + self.rtol * y[i].abs().max(yn[i].abs());
            sums[usize::from(i >= split)] += (e / sk).powi(2);
        }
        error_norm(sums[0], split, sums[1], n - split)
    }

    /// Hairer's stiffness estimate of the last trial, `h ρ = h ‖k₇ − k₆‖ /
    /// ‖y_new − y₆‖` (both stages are at `t + h`; Hairer & Wanner II,
    /// §IV.2, and `DOPRI5`'s `STNUM / STDEN`): an estimate of `|hλ|` for the
    /// dominant eigenvalue, which leaves the stability region (`|hλ| ≈
    /// 3.3`) when the step is limited by stability. 0 if not formed.
    fn stiffness_estimate(&self, h: f64) -> f64 {
        let (mut num, mut den) = (0.0, 0.0);
        for i in 0..self.n {
            let a = self.k[5][i] - self.k[4][i];
            let b = self.y_new[i] - self.y_stage[i];
            num += a * a;
            den += b * b;
        }
        if den > 0.0 && num.is_finite() {
            h * (num / den).sqrt()
        } else {
            0.0
        }
    }

    /// First component that is not finite in the last trial (new state, then
    /// stages), if any.
    fn non_finite_component(&self) -> Option<usize> {
        first_non_finite(&self.y_new)
            .or_else(|| self.k.iter().filter_map(|k| first_non_finite(k)).min())
    }
}

impl MethodStepper for Dopri5Stepper {
    fn step<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
    ) -> Result<StepOutcome, IntegrationError> {
        if let Some(index) = self.events.take_pending() {
            return Ok(StepOutcome::Event { index, t: self.t });
        }
        if self.t >= self.t_end {
            return Ok(StepOutcome::Finished);
        }
        if sys.dim() != self.n {
            return Err(IntegrationError::DimensionMismatch {
                expected: self.n,
                got: sys.dim(),
            });
        }
        if !self.f_valid {
            self.eval_f(sys)?;
        }
        let mut non_finite: Option<usize> = None;
        loop {
            let t = self.t;
            let attempts = self.stats.attempts();
            if attempts >= self.max_steps {
                return Err(IntegrationError::MaxSteps { t, steps: attempts });
            }
            let h_prop = self.h.min(self.h_max);
            let limit = (16.0 * f64::EPSILON * t.abs().max(1.0)).max(self.h_min);
            if h_prop.is_nan() || h_prop < limit {
                return Err(match non_finite {
                    Some(i) => IntegrationError::NonFinite {
                        t,
                        component: sys.component_name(i),
                    },
                    None => IntegrationError::StepSizeUnderflow { t, h: h_prop },
                });
            }
            let (h, t_new) = if t + 1.01 * h_prop >= self.t_end {
                (self.t_end - t, self.t_end)
            } else {
                (h_prop, t + h_prop)
            };
            let err = self.attempt(sys, t, h, t_new);
            non_finite = if err.is_finite() {
                None
            } else {
                self.non_finite_component()
            };
            let (mut ok, mut h_next) =
                self.controller
                    .accept(err, self.err_old, h, self.last_rejected);
            let h_rho = if ok { self.stiffness_estimate(h) } else { 0.0 };
            if ok && h_rho > self.stability_guard && self.h_rho > self.stability_guard {
                // Outside the stability region: the error estimate cannot be
                // trusted (a growing stiff mode), so the step is retried at
                // the stability limit.
                ok = false;
                h_next = h * STABLE_H_RHO / h_rho;
                self.stats.stability_limited += 1;
            }
            if ok {
                self.h_rho = h_rho;
                self.stats.accepted += 1;
                self.err_old = err.max(ERR_OLD_INIT);
                self.last_rejected = false;
                self.dense
                    .prepare(t, h, &self.y, &self.y_new, &self.f, &self.k);
                std::mem::swap(&mut self.y, &mut self.y_new);
                std::mem::swap(&mut self.f, &mut self.k[5]);
                self.t_prev = t;
                self.t = t_new;
                self.h = h_next.min(self.h_max);
                break;
            }
            self.stats.rejected += 1;
            self.last_rejected = true;
            self.h = h_next;
        }
        let found = self.events.detect(
            sys,
            &self.dense,
            self.t_prev,
            self.t,
            &self.y,
            &mut self.stats,
        );
        if let Some((index, t_ev)) = found {
            if t_ev < self.t {
                self.t = t_ev;
                self.dense.eval(t_ev, &mut self.y);
                // The exact f(t, y) is computed by the next step() (a restart
                // usually replaces the state first); until then dydt() is the
                // slope of the dense output.
                self.dense.eval_derivative(t_ev, &mut self.f);
                self.f_valid = false;
            }
            return Ok(StepOutcome::Event { index, t: self.t });
        }
        Ok(if self.t >= self.t_end {
            StepOutcome::Finished
        } else {
            StepOutcome::Accepted
        })
    }

    fn restart<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Result<(), IntegrationError> {
        if !(t.is_finite() && t <= self.t_end) {
            return Err(IntegrationError::InvalidInterval {
                t0: t,
                t_end: self.t_end,
            });
        }
        for got in [sys.dim(), y.len()] {
            if got != self.n {
                return Err(IntegrationError::DimensionMismatch {
                    expected: self.n,
                    got,
                });
            }
        }
        if let Some(i) = first_non_finite(y) {
            return Err(IntegrationError::NonFinite {
                t,
                component: sys.component_name(i),
            });
        }
        self.events.check_capacity(sys)?;
        if t != self.t {
            self.t_prev = t;
            self.dense.set_constant(t, y);
        }
        self.t = t;
        self.y.copy_from_slice(y);
        self.err_old = ERR_OLD_INIT;
        self.last_rejected = false;
        self.h = self.h.min(self.h_max);
        let remaining = self.t_end - t;
        if remaining > 0.0 {
            self.h = self.h.min(remaining);
        }
        self.events.reset(sys, t, y, &mut self.stats)?;
        self.eval_f(sys)
    }

    fn set_t_end(&mut self, t_end: f64) -> Result<(), IntegrationError> {
        if !(t_end.is_finite() && t_end >= self.t) {
            return Err(IntegrationError::InvalidInterval { t0: self.t, t_end });
        }
        self.t_end = t_end;
        Ok(())
    }

    fn truncate(&mut self, t: f64) -> Result<(), IntegrationError> {
        if !(t >= self.t_prev && t <= self.t) {
            return Err(IntegrationError::InvalidInterval {
                t0: self.t_prev,
                t_end: t,
            });
        }
        if t < self.t {
            self.t = t;
            self.dense.eval(t, &mut self.y);
            self.dense.eval_derivative(t, &mut self.f);
            self.f_valid = false;
        }
        Ok(())
    }

    fn t(&self) -> f64 {
        self.t
    }

    fn t_prev(&self) -> f64 {
        self.t_prev
    }

    fn t_end(&self) -> f64 {
        self.t_end
    }

    fn y(&self) -> &[f64] {
        &self.y
    }

    fn dydt(&self) -> &[f64] {
        &self.f
    }

    fn h(&self) -> f64 {
        self.h
    }

    fn dense_eval(&self, t: f64, out: &mut [f64]) {
        self.dense.eval(t, out);
    }

    fn stats(&self) -> Stats {
        self.stats
    }
}

impl Dopri5Stepper {
    /// The tolerances of the run.
    pub fn tolerances(&self) -> Tolerances {
        Tolerances {
            rtol: self.rtol,
            atol: self.atol,
        }
    }

    /// Largest step size of the run, s.
    pub fn h_max(&self) -> f64 {
        self.h_max
    }

    /// Hairer's stiffness estimate `h ρ` of the last accepted step (0 if it
    /// could not be formed): near or above DOPRI5's stability boundary
    /// (≈ 3.3) the step is limited by stability, not accuracy.
    pub fn h_rho(&self) -> f64 {
        self.h_rho
    }

    /// Continues another method's run from its current point without
    /// evaluating `f` again (automatic switching): `(t, y, f = f(t, y))`,
    /// the proposed step `h`, the end time and the event bookkeeping.
    pub(crate) fn adopt(
        &mut self,
        t: f64,
        y: &[f64],
        f: &[f64],
        h: f64,
        t_end: f64,
        events: &EventState,
    ) {
        self.t = t;
        self.t_prev = t;
        self.t_end = t_end;
        self.y.copy_from_slice(y);
        self.f.copy_from_slice(f);
        self.f_valid = true;
        self.h = h.min(self.h_max);
        self.err_old = ERR_OLD_INIT;
        self.last_rejected = false;
        self.h_rho = 0.0;
        self.dense.set_constant(t, y);
        self.events.clone_from(events);
    }

    /// The event bookkeeping (automatic switching).
    pub(crate) fn events(&self) -> &EventState {
        &self.events
    }

    /// Whether `dydt()` is `f(t, y)` (not a dense-output slope).
    pub(crate) fn f_valid(&self) -> bool {
        self.f_valid
    }
}

#[cfg(test)]
mod tests {
    use super::super::Direction;
    use super::*;

    /// `y' = -y`, with optional event `g = y - level` (falling).
    struct Decay {
        level: Option<f64>,
    }
    impl OdeSystem for Decay {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
            dydt[0] = -y[0];
        }
        fn max_events(&self) -> usize {
            1
        }
        fn n_events(&self) -> usize {
            usize::from(self.level.is_some())
        }
        fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
            if let Some(l) = self.level {
                g[0] = y[0] - l;
            }
        }
        fn event_direction(&self, _i: usize) -> Direction {
            Direction::Falling
        }
    }

    fn method() -> Dopri5 {
        Dopri5::new(1e-8, 1e-10).unwrap()
    }

    #[test]
    fn fsal_costs_six_evaluations_per_attempt() {
        let mut sys = Decay { level: None };
        let mut s = Dopri5Stepper::new(&method(), &mut sys, 0.0, &[1.0], 5.0).unwrap();
        assert_eq!(s.stats().rhs_evals, 2); // f(t0) and HINIT
        while s.step(&mut sys).unwrap() != StepOutcome::Finished {}
        let st = s.stats();
        assert_eq!(st.rhs_evals, 2 + 6 * (st.accepted + st.rejected));
        assert_eq!(s.t(), 5.0);
        assert!((s.y()[0] - (-5.0f64).exp()).abs() < 1e-8);
        assert!((s.dydt()[0] + s.y()[0]).abs() < 1e-15);
        // Finished is sticky and changes nothing.
        assert_eq!(s.step(&mut sys).unwrap(), StepOutcome::Finished);
        assert_eq!(s.stats(), st);
    }

    #[test]
    fn given_initial_step_skips_hinit_and_respects_h_max() {
        let mut sys = Decay { level: None };
        let m = method().with_h_init(0.5).unwrap().with_h_max(0.1).unwrap();
        let mut s = Dopri5Stepper::new(&m, &mut sys, 0.0, &[1.0], 1.0).unwrap();
        assert_eq!(s.stats().rhs_evals, 1);
        assert_eq!(s.h(), 0.1);
        while s.step(&mut sys).unwrap() != StepOutcome::Finished {
            assert!(s.t() - s.t_prev() <= 0.1 + 1e-15);
        }
        assert!(s.stats().accepted >= 10);
    }

    #[test]
    fn event_then_continue_without_restart() {
        let mut sys = Decay { level: Some(0.5) };
        let mut s = Dopri5Stepper::new(&method(), &mut sys, 0.0, &[1.0], 2.0).unwrap();
        let mut events = vec![];
        loop {
            match s.step(&mut sys).unwrap() {
                StepOutcome::Event { index, t } => {
                    assert_eq!(t, s.t());
                    events.push((index, t));
                }
                StepOutcome::Finished => break,
                StepOutcome::Accepted => {}
            }
        }
        assert_eq!(events.len(), 1);
        let (i, t) = events[0];
        assert_eq!(i, 0);
        assert!((t - 2f64.ln()).abs() < 1e-9, "t = {t}");
        assert!((s.y()[0] - (-2.0f64).exp()).abs() < 1e-8);
        // The continuation from the truncated point recomputed f once.
        let st = s.stats();
        assert_eq!(st.rhs_evals, 3 + 6 * (st.accepted + st.rejected));
    }

    #[test]
    fn state_on_event_surface_does_not_refire() {
        // Start exactly on g = 0 (y = level): falling through zero right away
        // must not count as a crossing.
        let mut sys = Decay { level: Some(1.0) };
        let mut s = Dopri5Stepper::new(&method(), &mut sys, 0.0, &[1.0], 1.0).unwrap();
        while let Ok(o) = s.step(&mut sys) {
            assert!(!matches!(o, StepOutcome::Event { .. }), "{o:?}");
            if o == StepOutcome::Finished {
                break;
            }
        }
        assert_eq!(s.t(), 1.0);
    }

    #[test]
    fn restart_resets_memory_and_clamps_step() {
        let mut sys = Decay { level: None };
        let mut s = Dopri5Stepper::new(&method(), &mut sys, 0.0, &[1.0], 1.0).unwrap();
        s.step(&mut sys).unwrap();
        let before = s.stats().rhs_evals;
        let t = s.t();
        s.restart(&mut sys, t, &[2.0]).unwrap();
        assert_eq!(s.stats().rhs_evals, before + 1);
        assert_eq!(s.dydt(), &[-2.0]);
        assert!(s.h() <= 1.0 - t);
        assert!(matches!(
            s.restart(&mut sys, t, &[1.0, 2.0]),
            Err(IntegrationError::DimensionMismatch {
                expected: 1,
                got: 2
            })
        ));
        assert!(matches!(
            s.restart(&mut sys, t, &[f64::NAN]),
            Err(IntegrationError::NonFinite { .. })
        ));
        assert!(matches!(
            s.restart(&mut sys, 5.0, &[1.0]),
            Err(IntegrationError::InvalidInterval { .. })
        ));
        while s.step(&mut sys).unwrap() != StepOutcome::Finished {}
        assert!((s.y()[0] - 2.0 * (t - 1.0).exp()).abs() < 1e-8);
    }

    #[test]
    fn set_t_end_extends_a_finished_run() {
        let mut sys = Decay { level: None };
        let mut s = Dopri5Stepper::new(&method(), &mut sys, 0.0, &[1.0], 1.0).unwrap();
        while s.step(&mut sys).unwrap() != StepOutcome::Finished {}
        assert!(s.set_t_end(0.5).is_err());
        assert!(s.set_t_end(f64::INFINITY).is_err());
        s.set_t_end(2.0).unwrap();
        while s.step(&mut sys).unwrap() != StepOutcome::Finished {}
        assert_eq!(s.t(), 2.0);
        assert!((s.y()[0] - (-2.0f64).exp()).abs() < 1e-8);
    }

    #[test]
    fn zero_dimensional_system_runs() {
        struct Empty;
        impl OdeSystem for Empty {
            fn dim(&self) -> usize {
                0
            }
            fn rhs(&mut self, _t: f64, _y: &[f64], _dydt: &mut [f64]) {}
        }
        let mut sys = Empty;
        let mut s = Dopri5Stepper::new(&method(), &mut sys, 0.0, &[], 1.0).unwrap();
        while s.step(&mut sys).unwrap() != StepOutcome::Finished {}
        assert_eq!(s.t(), 1.0);
    }

    #[test]
    fn bad_inputs_are_errors() {
        let mut sys = Decay { level: None };
        let m = method();
        for (t0, t_end) in [
            (0.0, 0.0),
            (1.0, 0.0),
            (0.0, f64::INFINITY),
            (f64::NAN, 1.0),
        ] {
            assert!(matches!(
                Dopri5Stepper::new(&m, &mut sys, t0, &[1.0], t_end),
                Err(IntegrationError::InvalidInterval { .. })
            ));
        }
        assert!(matches!(
            Dopri5Stepper::new(&m, &mut sys, 0.0, &[1.0, 2.0], 1.0),
            Err(IntegrationError::DimensionMismatch {
                expected: 1,
                got: 2
            })
        ));
        match Dopri5Stepper::new(&m, &mut sys, 0.0, &[f64::NAN], 1.0) {
            Err(IntegrationError::NonFinite { t, component }) => {
                assert_eq!(t, 0.0);
                assert_eq!(component, "component 0");
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn max_steps_is_enforced() {
        let mut sys = Decay { level: None };
        let m = method()
            .with_max_steps(3)
            .unwrap()
            .with_h_max(0.01)
            .unwrap();
        let mut s = Dopri5Stepper::new(&m, &mut sys, 0.0, &[1.0], 1.0).unwrap();
        let err = loop {
            match s.step(&mut sys) {
                Ok(_) => {}
                Err(e) => break e,
            }
        };
        assert!(
            matches!(err, IntegrationError::MaxSteps { steps: 3, .. }),
            "{err:?}"
        );
    }

    /// Two identical falling events on `y = 1 - t`.
    struct Twin;
    impl OdeSystem for Twin {
        fn dim(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, _y: &[f64], dydt: &mut [f64]) {
            dydt[0] = -1.0;
        }
        fn max_events(&self) -> usize {
            2
        }
        fn n_events(&self) -> usize {
            2
        }
        fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
            g[0] = y[0];
            g[1] = y[0];
        }
    }

    #[test]
    fn simultaneous_events_are_reported_in_turn_unless_restarted() {
        let m = method();
        let mut s = Dopri5Stepper::new(&m, &mut Twin, 0.0, &[1.0], 3.0).unwrap();
        let mut fired = vec![];
        while fired.len() < 2 {
            if let StepOutcome::Event { index, t } = s.step(&mut Twin).unwrap() {
                fired.push((index, t));
            }
        }
        assert_eq!(fired[0].0, 0);
        assert_eq!(fired[1], (1, fired[0].1));
        assert!((fired[0].1 - 1.0).abs() < 1e-11);
        while s.step(&mut Twin).unwrap() != StepOutcome::Finished {}

        // A restart forgets the pending one.
        let mut s = Dopri5Stepper::new(&m, &mut Twin, 0.0, &[1.0], 3.0).unwrap();
        let t = loop {
            if let StepOutcome::Event { t, .. } = s.step(&mut Twin).unwrap() {
                break t;
            }
        };
        s.restart(&mut Twin, t, &[0.0]).unwrap();
        loop {
            match s.step(&mut Twin).unwrap() {
                StepOutcome::Event { index, .. } => panic!("event {index} re-fired"),
                StepOutcome::Accepted => {}
                StepOutcome::Finished => break,
            }
        }
        assert!((s.y()[0] - (t - 3.0)).abs() < 1e-12);
    }

    #[test]
    fn h_min_above_h_max_is_rejected() {
        let m = method().with_h_max(0.1).unwrap().with_h_min(0.2).unwrap();
        assert!(matches!(
            Dopri5Stepper::new(&m, &mut Decay { level: None }, 0.0, &[1.0], 1.0),
            Err(IntegrationError::InvalidParameter { name: "h_min", .. })
        ));
    }

    #[test]
    fn stepper_is_send() {
        fn assert_send<T: Send>() {}
        assert_send::<Dopri5Stepper>();
    }

    /// Steps `s` to the end, returning every outcome with the time, state
    /// and step size after it (the continuation to compare bit for bit).
    fn trajectory<S: OdeSystem>(
        s: &mut Dopri5Stepper,
        sys: &mut S,
    ) -> Vec<(StepOutcome, u64, Vec<u64>, u64)> {
        let mut out = vec![];
        loop {
            let o = s.step(sys).unwrap();
            let y = s.y().iter().map(|v| v.to_bits()).collect();
            out.push((o, s.t().to_bits(), y, s.h().to_bits()));
            if o == StepOutcome::Finished {
                return out;
            }
        }
    }

    /// A checkpoint taken mid-run (after a rejection, at an event with
    /// another one pending, with the default unbounded `h_max`) and
    /// restored through JSON continues bit for bit like the original.
    #[test]
    fn serde_round_trip_continues_bit_identically() {
        // Oscillator y'' = -100 y, events on y = 0 in both directions.
        #[derive(Clone)]
        struct Osc;
        impl OdeSystem for Osc {
            fn dim(&self) -> usize {
                2
            }
            fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
                d[0] = y[1];
                d[1] = -100.0 * y[0];
            }
            fn max_events(&self) -> usize {
                2
            }
            fn n_events(&self) -> usize {
                2
            }
            fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
                g[0] = y[0];
                g[1] = y[0];
            }
        }
        // A large first step forces a rejection at the start.
        let m = Dopri5::new(1e-9, 1e-9).unwrap().with_h_init(1.0).unwrap();
        let mut a = Dopri5Stepper::new(&m, &mut Osc, 0.0, &[1.0, 0.0], 2.0).unwrap();
        let mut checkpoints = 0;
        for _ in 0..200 {
            let o = a.step(&mut Osc).unwrap();
            let interesting = a.stats().rejected > 0
                && (matches!(o, StepOutcome::Event { index: 0, .. }) || a.stats().accepted == 1);
            if interesting {
                let json = serde_json::to_string(&a).unwrap();
                assert!(json.contains("\"h_max\":null"), "{json}");
                let mut b: Dopri5Stepper = serde_json::from_str(&json).unwrap();
                let mut c = a.clone();
                let (tb, tc) = (trajectory(&mut b, &mut Osc), trajectory(&mut c, &mut Osc));
                assert_eq!(tb, tc);
                assert!(tb
                    .iter()
                    .any(|(o, ..)| matches!(o, StepOutcome::Event { index: 1, .. })));
                assert_eq!(b.stats(), c.stats());
                checkpoints += 1;
            }
            if o == StepOutcome::Finished || checkpoints >= 3 {
                break;
            }
        }
        assert!(checkpoints >= 2, "{checkpoints}");
    }

    #[test]
    fn inconsistent_checkpoint_is_an_error() {
        let mut sys = Decay { level: None };
        let s = Dopri5Stepper::new(&method(), &mut sys, 0.0, &[1.0], 1.0).unwrap();
        let json = serde_json::to_string(&s).unwrap();
        let bad = json.replace("\"y\":[1.0]", "\"y\":[1.0,2.0]");
        assert_ne!(bad, json);
        let e = serde_json::from_str::<Dopri5Stepper>(&bad).unwrap_err();
        assert!(e.to_string().contains("y has 2 components"), "{e}");
    }
}

#[cfg(test)]
mod description_tests {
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
