//! The per-run state of a DOPRI5 integration and its step loop.

use super::controller::{initial_step, ERR_OLD_INIT};
use super::dense::DenseOutput;
use super::events::EventState;
use super::tableau::*;
use super::{Dopri5, IntegrationError, OdeSystem, PiController, Stats};

/// What [`Stepper::step`] did.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum StepOutcome {
    /// A step was accepted; `t()` advanced and the end is not reached yet.
    Accepted,
    /// Event function `index` fired; the step was truncated at its root `t`
    /// (which is now [`Stepper::t`]).
    Event {
        /// Index of the event function.
        index: usize,
        /// Located time of the sign change.
        t: f64,
    },
    /// `t()` equals the end time; further calls return `Finished` again.
    Finished,
}

/// One integration run of [`Dopri5`]: the current point, the stage buffers,
/// the controller memory, the dense output of the last step and the event
/// bookkeeping.
///
/// All memory is allocated in [`Stepper::new`]; [`Stepper::step`],
/// [`Stepper::restart`] and [`Stepper::dense_eval`] do not allocate (as long
/// as the system's own methods do not).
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
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Stepper {
    rtol: f64,
    atol: f64,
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
    /// Whether `k[0]` holds `f(t, y)`.
    f_valid: bool,
    y: Vec<f64>,
    y_new: Vec<f64>,
    y_stage: Vec<f64>,
    k: [Vec<f64>; 7],
    dense: DenseOutput,
    events: EventState,
    stats: Stats,
}

fn first_non_finite(v: &[f64]) -> Option<usize> {
    v.iter().position(|x| !x.is_finite())
}

fn check_interval(t0: f64, t_end: f64) -> Result<(), IntegrationError> {
    if t0.is_finite() && t_end.is_finite() && t_end > t0 {
        Ok(())
    } else {
        Err(IntegrationError::InvalidInterval { t0, t_end })
    }
}

impl Stepper {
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
        let mut s = Stepper {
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
            y_new: vec![0.0; n],
            y_stage: vec![0.0; n],
            k: std::array::from_fn(|_| vec![0.0; n]),
            dense: DenseOutput::new(n),
            events: EventState::new(max_events, n),
            stats: Stats::default(),
        };
        s.dense.set_constant(t0, y0);
        s.events.reset(sys, t0, y0, &mut s.stats)?;
        s.eval_f(sys)?;
        let h = match method.h_init {
            Some(h0) => h0,
            None => {
                let [k1, k2, ..] = &mut s.k;
                initial_step(
                    sys,
                    t0,
                    &s.y,
                    k1,
                    s.rtol,
                    s.atol,
                    s.h_max,
                    &mut s.y_new,
                    k2,
                    &mut s.stats,
                )
            }
        };
        s.h = h.min(s.h_max).max(s.h_min);
        Ok(s)
    }

    /// Evaluates `f(t, y)` into `k[0]` (counted); errors if it is not finite.
    fn eval_f<S: OdeSystem + ?Sized>(&mut self, sys: &mut S) -> Result<(), IntegrationError> {
        sys.rhs(self.t, &self.y, &mut self.k[0]);
        self.stats.rhs_evals += 1;
        self.f_valid = false;
        if let Some(i) = first_non_finite(&self.k[0]) {
            return Err(IntegrationError::NonFinite {
                t: self.t,
                component: sys.component_name(i),
            });
        }
        self.f_valid = true;
        Ok(())
    }

    /// Advances by one accepted step (trying smaller steps after rejections),
    /// the last one clipped to land exactly on the end time.
    ///
    /// Then checks the active events between [`Stepper::t_prev`] and the new
    /// point. If some event functions changed sign in their
    /// [`Direction`](super::Direction), the roots are located on the dense
    /// output to `|dt| <= 1e-12 max(1, |t|)` and the step is truncated at the
    /// earliest one (`t = t_event`, `y = dense(t_event)`; `f` is evaluated
    /// there by the next call), which is returned as [`StepOutcome::Event`].
    /// Other events that crossed within that tolerance of the same time are
    /// returned by the following calls, lowest index first, unless
    /// [`Stepper::restart`] intervenes. Calling `step` again without a
    /// restart continues from the truncated point.
    ///
    /// An event function that is exactly 0 at the start of a step takes its
    /// reference sign just after the start, so a state left on the surface
    /// does not re-fire, while coming back to it does. Only sign changes
    /// between the ends of a step are seen: a step that crosses the same
    /// surface twice reports nothing, so bound the step with
    /// [`Dopri5::with_h_max`] below the shortest interval between crossings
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
    pub fn step<S: OdeSystem + ?Sized>(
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
            let (ok, h_next) = self
                .controller
                .accept(err, self.err_old, h, self.last_rejected);
            if ok {
                self.stats.accepted += 1;
                self.err_old = err.max(ERR_OLD_INIT);
                self.last_rejected = false;
                self.dense.prepare(t, h, &self.y, &self.y_new, &self.k);
                std::mem::swap(&mut self.y, &mut self.y_new);
                self.k.swap(0, 6);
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
                self.dense.eval_derivative(t_ev, &mut self.k[0]);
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

    /// One trial step of size `h` from `(t, y)` (with `k[0] = f(t, y)`) to
    /// `t_new`: fills `k[1..7]` and `y_new`, returns Hairer's scaled error
    /// norm (NaN or infinite if something was not finite).
    #[allow(clippy::needless_range_loop)] // several arrays indexed in step
    fn attempt<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, t: f64, h: f64, t_new: f64) -> f64 {
        let n = self.n;
        let y = &self.y[..n];
        let ys = &mut self.y_stage[..n];
        let yn = &mut self.y_new[..n];
        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.k;
        let (k1, k2, k3, k4, k5, k6, k7) = (
            &mut k1[..n],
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
        let mut sum = 0.0;
        for i in 0..n {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = self.atol + self.rtol * y[i].abs().max(yn[i].abs());
            sum += (e / sk).powi(2);
        }
        (sum / n as f64).sqrt()
    }

    /// First component that is not finite in the last trial (new state, then
    /// stages), if any.
    fn non_finite_component(&self) -> Option<usize> {
        first_non_finite(&self.y_new)
            .or_else(|| self.k[1..].iter().filter_map(|k| first_non_finite(k)).min())
    }

    /// Continues from a state changed by the caller (a discrete event):
    /// evaluates `f(t, y)` (counted), forgets the controller's error memory,
    /// keeps the current step-size proposal (capped by `h_max` and the
    /// remaining interval) and takes the event values at `(t, y)` as the new
    /// reference signs (`sys.n_events()` may have changed, up to
    /// `sys.max_events()`). Forgets events pending from the last step.
    ///
    /// Normally `t` is the current [`Stepper::t`]; another time is accepted
    /// (it must be finite and `<= t_end`), in which case the dense output
    /// becomes the constant `y`.
    ///
    /// # Errors
    /// [`IntegrationError::InvalidInterval`],
    /// [`IntegrationError::DimensionMismatch`],
    /// [`IntegrationError::NonFinite`] (for `y` or `f(t, y)`),
    /// [`IntegrationError::InvalidParameter`] (`n_events` too large). On an
    /// error other than a non-finite `f`, nothing is changed.
    pub fn restart<S: OdeSystem + ?Sized>(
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

    /// Cuts the last step short at `t` (`t_prev() <= t <= t()`), as an
    /// event does: the current point becomes the dense output's value at
    /// `t`, the dense output still covers `[t_prev, t]`, and `f` is
    /// evaluated by the next [`Stepper::step`] (until then [`Stepper::dydt`]
    /// is the slope of the dense output). Used when the caller changes the
    /// system at a time inside the last step; it normally calls
    /// [`Stepper::restart`] next.
    ///
    /// # Errors
    /// [`IntegrationError::InvalidInterval`] if `t` is outside the last step.
    pub fn truncate(&mut self, t: f64) -> Result<(), IntegrationError> {
        if !(t >= self.t_prev && t <= self.t) {
            return Err(IntegrationError::InvalidInterval {
                t0: self.t_prev,
                t_end: t,
            });
        }
        if t < self.t {
            self.t = t;
            self.dense.eval(t, &mut self.y);
            self.dense.eval_derivative(t, &mut self.k[0]);
            self.f_valid = false;
        }
        Ok(())
    }

    /// Moves the end time (finite, `>= t()`); e.g. to extend a finished run.
    pub fn set_t_end(&mut self, t_end: f64) -> Result<(), IntegrationError> {
        if !(t_end.is_finite() && t_end >= self.t) {
            return Err(IntegrationError::InvalidInterval { t0: self.t, t_end });
        }
        self.t_end = t_end;
        Ok(())
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Start of the last step (the dense output covers `[t_prev, t]`).
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }

    /// End time.
    pub fn t_end(&self) -> f64 {
        self.t_end
    }

    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }

    /// `f(t, y)` at the current point. Exception: right after a
    /// [`StepOutcome::Event`] that truncated a step (until the next `step`
    /// or `restart`, which evaluate `f`), it is the slope of the dense
    /// output at the event, a 4th-order approximation of `f` that saves an
    /// RHS evaluation when the caller restarts anyway.
    pub fn dydt(&self) -> &[f64] {
        &self.k[0]
    }

    /// Next proposed step size.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// Evaluates the 4th-order continuous extension of the last step
    /// (Hairer's `CONTD5`) at `t`, meant for `t` in `[t_prev, t]` (outside,
    /// the polynomial is extrapolated), into `out[..min(dim, out.len())]`.
    pub fn dense_eval(&self, t: f64, out: &mut [f64]) {
        self.dense.eval(t, out);
    }

    /// Work counters so far.
    pub fn stats(&self) -> Stats {
        self.stats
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
        let mut s = Stepper::new(&method(), &mut sys, 0.0, &[1.0], 5.0).unwrap();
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
        let mut s = Stepper::new(&m, &mut sys, 0.0, &[1.0], 1.0).unwrap();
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
        let mut s = Stepper::new(&method(), &mut sys, 0.0, &[1.0], 2.0).unwrap();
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
        let mut s = Stepper::new(&method(), &mut sys, 0.0, &[1.0], 1.0).unwrap();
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
        let mut s = Stepper::new(&method(), &mut sys, 0.0, &[1.0], 1.0).unwrap();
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
        let mut s = Stepper::new(&method(), &mut sys, 0.0, &[1.0], 1.0).unwrap();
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
        let mut s = Stepper::new(&method(), &mut sys, 0.0, &[], 1.0).unwrap();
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
                Stepper::new(&m, &mut sys, t0, &[1.0], t_end),
                Err(IntegrationError::InvalidInterval { .. })
            ));
        }
        assert!(matches!(
            Stepper::new(&m, &mut sys, 0.0, &[1.0, 2.0], 1.0),
            Err(IntegrationError::DimensionMismatch {
                expected: 1,
                got: 2
            })
        ));
        match Stepper::new(&m, &mut sys, 0.0, &[f64::NAN], 1.0) {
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
        let mut s = Stepper::new(&m, &mut sys, 0.0, &[1.0], 1.0).unwrap();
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
        let mut s = Stepper::new(&m, &mut Twin, 0.0, &[1.0], 3.0).unwrap();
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
        let mut s = Stepper::new(&m, &mut Twin, 0.0, &[1.0], 3.0).unwrap();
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
            Stepper::new(&m, &mut Decay { level: None }, 0.0, &[1.0], 1.0),
            Err(IntegrationError::InvalidParameter { name: "h_min", .. })
        ));
    }

    #[test]
    fn stepper_is_send() {
        fn assert_send<T: Send>() {}
        assert_send::<Stepper>();
    }
}
