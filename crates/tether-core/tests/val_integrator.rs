//! Validation of the DOPRI5 integrator against independent references:
//! closed-form solutions, the Arenstorf orbit's known period, and the work
//! counters of Hairer's Fortran `DOPRI5` and SciPy's `RK45` on that orbit.

use std::f64::consts::PI;

use tether_core::integrator::{
    Direction, Dopri5, IntegrationError, OdeSystem, PiController, StepOutcome, Stepper,
};

/// Runs to the end, calling `on_step` after every outcome.
fn run_to_end<S: OdeSystem>(
    s: &mut Stepper,
    sys: &mut S,
    mut on_step: impl FnMut(&Stepper, StepOutcome),
) -> Result<(), IntegrationError> {
    loop {
        let o = s.step(sys)?;
        on_step(s, o);
        if o == StepOutcome::Finished {
            return Ok(());
        }
    }
}

// ---------------------------------------------------------------- Arenstorf

use tether_core::integrator::problems::Arenstorf;
const AREN_Y0: [f64; 4] = Arenstorf::Y0;
const AREN_PERIOD: f64 = Arenstorf::PERIOD;

/// One period; returns (stepper, return error, largest distance from start).
fn arenstorf(method: &Dopri5) -> (Stepper, f64, f64) {
    let mut sys = Arenstorf;
    let mut s = Stepper::new(method, &mut sys, 0.0, &AREN_Y0, AREN_PERIOD).unwrap();
    let mut far = 0.0f64;
    run_to_end(&mut s, &mut sys, |s, _| {
        let y = s.y();
        far = far.max((y[0] - AREN_Y0[0]).hypot(y[1] - AREN_Y0[1]));
    })
    .unwrap();
    let y = s.y();
    let ret = (y[0] - AREN_Y0[0]).hypot(y[1] - AREN_Y0[1]);
    (s, ret, far)
}

#[test]
fn val_arenstorf_returns_to_start() {
    let (s, ret, far) = arenstorf(&Dopri5::new(1e-10, 1e-10).unwrap());
    assert_eq!(s.t(), AREN_PERIOD);
    // The orbit really travels (it reaches x ≈ -1.3, about 2.3 away) ...
    assert!(far > 2.0, "largest excursion {far}");
    // ... and closes: measured 1.6e-8 (Hairer's Fortran DOPRI5: 1.6e-8 too).
    // A method of order < 5 or a broken controller misses this by orders of
    // magnitude at this tolerance.
    assert!(ret < 1e-6, "return error {ret:e}");
    let st = s.stats();
    // Measured 5060 (Hairer's Fortran DOPRI5: 5060).
    assert!((4500..=5600).contains(&st.rhs_evals), "{st:?}");
}

/// Work counters of Hairer's Fortran DOPRI5 (default parameters: safety 0.9,
/// factors 0.2..10, beta 0.04, HINIT), run through `scipy.integrate.ode(f)
/// .set_integrator("dopri5", rtol=tol, atol=tol)` (SciPy 1.17.1; IWORK(17),
/// IWORK(19)). Same algorithm, so the counts agree up to round-off in the
/// last step choices; the slack allows for other libm `pow` implementations.
#[test]
fn val_arenstorf_work_matches_hairer_fortran_dopri5() {
    for (tol, nfcn, naccpt) in [(1e-6, 986, 139), (1e-8, 2168, 338), (1e-10, 5060, 841)] {
        let (s, _, _) = arenstorf(&Dopri5::new(tol, tol).unwrap());
        let st = s.stats();
        assert!(
            st.rhs_evals.abs_diff(nfcn) <= 30,
            "tol {tol:e}: {st:?} vs nfcn {nfcn}"
        );
        assert!(
            st.accepted.abs_diff(naccpt) <= 5,
            "tol {tol:e}: {st:?} vs naccpt {naccpt}"
        );
    }
}

/// With the PI term off (beta = 0, alpha = 0.2) the controller is the plain
/// I controller of SciPy's `solve_ivp(method="RK45")`, which is the same
/// Dormand–Prince pair: nfev and return error must match SciPy 1.17.1
/// (`scripts/arenstorf_scipy.py`).
#[test]
fn val_i_controller_reproduces_scipy_rk45() {
    let i_ctrl = PiController {
        beta: 0.0,
        ..PiController::default()
    };
    for (tol, nfev, ret_ref) in [(1e-6, 1004, 1.040e-4), (1e-8, 2114, 9.954e-7)] {
        let m = Dopri5::new(tol, tol)
            .unwrap()
            .with_controller(i_ctrl)
            .unwrap();
        let (s, ret, _) = arenstorf(&m);
        let st = s.stats();
        assert!(
            st.rhs_evals.abs_diff(nfev) <= 30,
            "tol {tol:e}: {st:?} vs nfev {nfev}"
        );
        assert!(
            (ret / ret_ref - 1.0).abs() < 0.2,
            "tol {tol:e}: {ret:e} vs {ret_ref:e}"
        );
    }
}

// ------------------------------------------------------ closed-form systems

/// `y' = -y` in three components with different initial values.
struct Decay;

impl OdeSystem for Decay {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        for (d, y) in dydt.iter_mut().zip(y) {
            *d = -y;
        }
    }
}

/// Largest relative global error of `y' = -y` on [0, 10] at step points.
fn decay_global_error(rtol: f64) -> f64 {
    let y0 = [1.0, -3.0, 0.5];
    let m = Dopri5::new(rtol, rtol * 1e-3).unwrap();
    let mut s = Stepper::new(&m, &mut Decay, 0.0, &y0, 10.0).unwrap();
    let mut worst = 0.0f64;
    run_to_end(&mut s, &mut Decay, |s, _| {
        for (y, y0) in s.y().iter().zip(y0) {
            worst = worst.max((y / (y0 * (-s.t()).exp()) - 1.0).abs());
        }
    })
    .unwrap();
    assert_eq!(s.t(), 10.0);
    worst
}

#[test]
fn val_exponential_decay_matches_closed_form() {
    let e6 = decay_global_error(1e-6);
    let e9 = decay_global_error(1e-9);
    // Global error of the order-5 solution with an order-4 error control is
    // proportional to the tolerance (measured: 4.6e-6 and 4.6e-9).
    assert!(e6 < 2e-5 && e9 < 2e-8, "{e6:e}, {e9:e}");
    let ratio = e6 / e9;
    assert!((300.0..3000.0).contains(&ratio), "error ratio {ratio}");
}

/// `y'' = -y` as `[y, y']`.
struct Oscillator;

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[1];
        dydt[1] = -y[0];
    }
}

#[test]
fn val_harmonic_oscillator_energy() {
    let m = Dopri5::new(1e-10, 1e-10).unwrap();
    let t_end = 200.0 * PI; // 100 periods
    let mut s = Stepper::new(&m, &mut Oscillator, 0.0, &[1.0, 0.0], t_end).unwrap();
    let (mut err, mut energy) = (0.0f64, 0.0f64);
    run_to_end(&mut s, &mut Oscillator, |s, _| {
        let (t, y) = (s.t(), s.y());
        err = err.max((y[0] - t.cos()).abs().max((y[1] + t.sin()).abs()));
        energy = energy.max((0.5 * (y[0] * y[0] + y[1] * y[1]) - 0.5).abs());
    })
    .unwrap();
    // Measured 1.9e-8 for both (linear growth of the phase error).
    assert!(err < 1e-7, "max deviation from (cos, -sin): {err:e}");
    assert!(energy < 1e-7, "energy drift {energy:e}");
    let y = s.y();
    assert!((y[0] - 1.0).abs() < 1e-7 && y[1].abs() < 1e-7, "{y:?}");
}

#[test]
fn val_dense_output_between_steps() {
    let tol = 1e-8;
    let m = Dopri5::new(tol, tol).unwrap();
    let mut s = Stepper::new(&m, &mut Oscillator, 0.0, &[1.0, 0.0], 20.0).unwrap();
    let mut out = [0.0; 2];
    let mut worst = 0.0f64;
    let mut samples = 0;
    run_to_end(&mut s, &mut Oscillator, |s, _| {
        let (a, b) = (s.t_prev(), s.t());
        assert!(b > a);
        for j in 0..=16 {
            let t = a + (b - a) * j as f64 / 16.0;
            s.dense_eval(t, &mut out);
            worst = worst.max((out[0] - t.cos()).abs().max((out[1] + t.sin()).abs()));
            samples += 1;
        }
        // The interpolant ends exactly at the step's end point.
        s.dense_eval(b, &mut out);
        assert!((out[0] - s.y()[0]).abs() < 1e-14 && (out[1] - s.y()[1]).abs() < 1e-14);
    })
    .unwrap();
    assert!(samples > 100);
    // Global error at step points is ~2e-9 here; the 4th-order interpolant
    // adds its own O(h^5) error, of the same size.
    assert!(worst < 10.0 * tol, "dense output error {worst:e}");
}

// ------------------------------------------------------------------- events

const G: f64 = 9.81;

/// Ball in free fall, `[z, v]`, event `z = 0` while falling; optional
/// restitution for bouncing.
struct Ball;

impl OdeSystem for Ball {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[1];
        dydt[1] = -G;
    }
    fn max_events(&self) -> usize {
        1
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        g[0] = y[0];
    }
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Falling
    }
}

#[test]
fn val_event_locates_free_fall_impact() {
    let z0 = 100.0;
    let t_hit = (2.0 * z0 / G).sqrt();
    let m = Dopri5::new(1e-10, 1e-10).unwrap();
    let mut s = Stepper::new(&m, &mut Ball, 0.0, &[z0, 0.0], 10.0).unwrap();
    let (index, t) = loop {
        match s.step(&mut Ball).unwrap() {
            StepOutcome::Event { index, t } => break (index, t),
            StepOutcome::Accepted => {}
            StepOutcome::Finished => panic!("no impact found"),
        }
    };
    assert_eq!(index, 0);
    assert!((t - t_hit).abs() < 1e-9, "t = {t}, analytic {t_hit}");
    assert_eq!(s.t(), t);
    // State at the event and dense output of the truncated step.
    let y = s.y();
    assert!(y[0].abs() < 1e-8 && y[0] <= 0.0, "z = {}", y[0]);
    assert!((y[1] + G * t_hit).abs() < 1e-8, "v = {}", y[1]);
    let mut out = [0.0; 2];
    let tm = 0.5 * (s.t_prev() + t);
    s.dense_eval(tm, &mut out);
    assert!((out[0] - (z0 - 0.5 * G * tm * tm)).abs() < 1e-9);
    assert!((out[1] + G * tm).abs() < 1e-9);
    // Right after the event, dydt() is the slope of the dense output.
    assert!((s.dydt()[0] - y[1]).abs() < 1e-9 && (s.dydt()[1] + G).abs() < 1e-9);
}

/// `[sin t, cos t]` with events on `sin t`: 0 rising, 1 falling, 2 either.
struct Sine;

impl OdeSystem for Sine {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[1];
        dydt[1] = -y[0];
    }
    fn max_events(&self) -> usize {
        3
    }
    fn n_events(&self) -> usize {
        3
    }
    fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        g.iter_mut().for_each(|g| *g = y[0]);
    }
    fn event_direction(&self, i: usize) -> Direction {
        [Direction::Rising, Direction::Falling, Direction::Either][i]
    }
}

#[test]
fn val_event_direction_filters() {
    let m = Dopri5::new(1e-10, 1e-10).unwrap();
    // Starts on g = 0: t = 0 must not fire.
    let mut s = Stepper::new(&m, &mut Sine, 0.0, &[0.0, 1.0], 6.5 * PI).unwrap();
    let mut fired: Vec<(usize, f64)> = vec![];
    run_to_end(&mut s, &mut Sine, |_, o| {
        if let StepOutcome::Event { index, t } = o {
            fired.push((index, t));
        }
    })
    .unwrap();
    // Roots of sin: falling at pi, 3pi, 5pi; rising at 2pi, 4pi, 6pi. The
    // "either" event (index 2) fires at every one, reported right after the
    // directional one at the same time.
    let mut expected = vec![];
    for k in 1..=6 {
        let dir = if k % 2 == 1 { 1 } else { 0 };
        expected.push((dir, k as f64 * PI));
        expected.push((2, k as f64 * PI));
    }
    assert_eq!(fired.len(), expected.len(), "{fired:?}");
    for ((i, t), (ie, te)) in fired.iter().zip(&expected) {
        assert_eq!(i, ie, "{fired:?}");
        assert!((t - te).abs() < 1e-8, "event {i} at {t}, expected {te}");
    }
}

#[test]
fn val_restart_after_state_change() {
    let (z0, e) = (10.0, 0.8);
    let m = Dopri5::new(1e-10, 1e-10).unwrap();
    let mut s = Stepper::new(&m, &mut Ball, 0.0, &[z0, 0.0], 12.0).unwrap();
    // Analytic impact times: t1 = sqrt(2 z0 / g), then flights of 2 e^k v1 / g.
    let t1 = (2.0 * z0 / G).sqrt();
    let v1 = G * t1;
    let mut expected = vec![t1];
    let mut flight = 2.0 * v1 / G;
    for _ in 0..9 {
        flight *= e;
        expected.push(expected.last().unwrap() + flight);
    }
    let mut impacts = vec![];
    while impacts.len() < expected.len() {
        match s.step(&mut Ball).unwrap() {
            StepOutcome::Event { t, .. } => {
                impacts.push(t);
                let v = s.y()[1];
                // Bounce: put the ball exactly on the ground, moving up.
                s.restart(&mut Ball, t, &[0.0, -e * v]).unwrap();
            }
            StepOutcome::Accepted => {}
            StepOutcome::Finished => break,
        }
    }
    assert_eq!(impacts.len(), expected.len(), "{impacts:?}");
    for (k, (t, te)) in impacts.iter().zip(&expected).enumerate() {
        assert!((t - te).abs() < 1e-8, "impact {k}: {t} vs {te}");
    }
    // Every restart costs exactly one RHS evaluation; the rest is 6 per
    // attempt plus the two at the start.
    let st = s.stats();
    assert_eq!(st.rhs_evals, 2 + 10 + 6 * (st.accepted + st.rejected));
}

// ------------------------------------------------------------------- errors

/// `y' = y^2`, `y(0) = 1`: blows up at `t = 1`.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = y[0] * y[0];
    }
}

#[test]
fn val_blow_up_returns_error_near_singularity() {
    let m = Dopri5::new(1e-8, 1e-8).unwrap();
    let mut s = Stepper::new(&m, &mut BlowUp, 0.0, &[1.0], 2.0).unwrap();
    let err = loop {
        match s.step(&mut BlowUp) {
            Ok(StepOutcome::Finished) => panic!("integrated through the singularity"),
            Ok(_) => {}
            Err(e) => break e,
        }
    };
    let t = match &err {
        IntegrationError::StepSizeUnderflow { t, .. } | IntegrationError::NonFinite { t, .. } => *t,
        other => panic!("unexpected error {other:?}"),
    };
    assert!((t - 1.0).abs() < 1e-3, "stopped at t = {t} ({err})");
    assert!(err.to_string().contains(" at t = "));
    // The solution was followed far up the singularity, 1 / (1 - t).
    assert!(s.y()[0] > 1e6, "y = {}", s.y()[0]);
}

/// A model that returns NaN in component 1 from `t = 0.5` on.
struct Broken;

impl OdeSystem for Broken {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&mut self, t: f64, _y: &[f64], dydt: &mut [f64]) {
        dydt[0] = 1.0;
        dydt[1] = if t > 0.5 { f64::NAN } else { 2.0 };
    }
    fn component_name(&self, i: usize) -> String {
        ["reel angle", "reel rate"][i].to_string()
    }
}

#[test]
fn nan_rhs_reports_component() {
    let m = Dopri5::new(1e-6, 1e-6).unwrap();
    let mut s = Stepper::new(&m, &mut Broken, 0.0, &[0.0, 0.0], 1.0).unwrap();
    let err = loop {
        match s.step(&mut Broken) {
            Ok(StepOutcome::Finished) => panic!("integrated through NaN"),
            Ok(_) => {}
            Err(e) => break e,
        }
    };
    match &err {
        IntegrationError::NonFinite { t, component } => {
            assert!((t - 0.5).abs() < 1e-6, "t = {t}");
            assert_eq!(component, "reel rate");
            let msg = err.to_string();
            assert!(msg.starts_with("non-finite state at t = 0.49999"), "{msg}");
            assert!(msg.ends_with(" s in reel rate"), "{msg}");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(s.y().iter().all(|y| y.is_finite()));
}

#[test]
fn invalid_tolerances_name_parameter() {
    for bad in [0.0, -1.0, f64::NAN] {
        for (rtol, atol, which) in [(bad, 1e-6, "rtol"), (1e-6, bad, "atol")] {
            match Dopri5::new(rtol, atol) {
                Err(IntegrationError::InvalidParameter { name, value, .. }) => {
                    assert_eq!(name, which);
                    assert!(value == bad || (value.is_nan() && bad.is_nan()));
                }
                other => panic!("rtol {rtol}, atol {atol}: {other:?}"),
            }
        }
    }
}

#[test]
fn reversed_or_infinite_interval_is_invalid() {
    let m = Dopri5::new(1e-6, 1e-6).unwrap();
    for (t0, t_end) in [
        (1.0, 1.0),
        (1.0, 0.0),
        (0.0, f64::INFINITY),
        (0.0, f64::NAN),
    ] {
        match Stepper::new(&m, &mut Decay, t0, &[1.0, 1.0, 1.0], t_end) {
            Err(IntegrationError::InvalidInterval { .. }) => {}
            other => panic!("t0 {t0}, t_end {t_end}: {other:?}"),
        }
    }
}
