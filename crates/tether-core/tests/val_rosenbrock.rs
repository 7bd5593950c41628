//! The Rosenbrock-W method on its own: the published tableau against the
//! order conditions and L-stability, and the stepper on standard stiff test
//! problems against their published reference solutions.

use nalgebra::Complex;
use tether_core::integrator::problems::{Hires, Robertson, VanDerPol};
use tether_core::integrator::tableau::ROS34PW2;
use tether_core::integrator::{
    Direction, MethodStepper, OdeSystem, Rosenbrock, RosenbrockStepper, StepOutcome,
};

/// The order conditions of Rosenbrock methods up to order 3 (Hairer &
/// Wanner II, §IV.7, Table 7.1), with `β_ij = α_ij + γ_ij`, `β'_i = Σ_{j<i}
/// β_ij`, `α_i = Σ_j α_ij`, and of a W-method of order 3 (the extra
/// conditions of Table 7.3 that hold for arbitrary W).
#[test]
fn val_ros34pw2_order_conditions() {
    let t = &ROS34PW2;
    let s = 4;
    let g = t.gamma;
    let beta = |i: usize, j: usize| t.alpha[i][j] + t.gamma_ij[i][j];
    let beta_p: Vec<f64> = (0..s).map(|i| (0..i).map(|j| beta(i, j)).sum()).collect();
    let alpha: Vec<f64> = (0..s).map(|i| t.alpha[i].iter().sum()).collect();
    for (w, order) in [(&t.b, 3), (&t.b_hat, 2)] {
        let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(|i| w[i] * f(i)).sum::<f64>();
        let conds: Vec<(&str, f64, f64)> = {
            let mut c = vec![("Σb = 1", sum(&|_| 1.0), 1.0)];
            if order >= 2 {
                c.push(("Σb β' = 1/2 − γ", sum(&|i| beta_p[i]), 0.5 - g));
            }
            if order >= 3 {
                c.push(("Σb α² = 1/3", sum(&|i| alpha[i] * alpha[i]), 1.0 / 3.0));
                c.push((
                    "Σb β_ij β'_j = 1/6 − γ + γ²",
                    sum(&|i| (0..i).map(|j| beta(i, j) * beta_p[j]).sum()),
                    1.0 / 6.0 - g + g * g,
                ));
                // W-method conditions (arbitrary W): the α and γ parts
                // separately.
                c.push((
                    "Σb α_ij α_j = 1/6",
                    sum(&|i| (0..i).map(|j| t.alpha[i][j] * alpha[j]).sum()),
                    1.0 / 6.0,
                ));
                c.push(("Σb α = 1/2", sum(&|i| alpha[i]), 0.5));
            }
            c
        };
        for (name, got, want) in conds {
            assert!(
                (got - want).abs() < 1e-14,
                "{} weights order {order}: {name}: {got} vs {want}",
                if std::ptr::eq(w, &t.b) { "b" } else { "b̂" }
            );
        }
    }
}

/// L-stability: |R(z)| ≤ 1 on the left half-plane (sampled on the
/// imaginary axis and rays, where the maximum of an A-stable R sits) and
/// R(∞) = 0; stiffly accurate: b_i = α_si + γ_si.
#[test]
fn val_ros34pw2_is_l_stable_and_stiffly_accurate() {
    let t = &ROS34PW2;
    assert!(t.stability_at_infinity(&t.b).abs() < 1e-14);
    for k in 0..=2000 {
        let y = 10f64.powf(-3.0 + 9.0 * k as f64 / 2000.0);
        for z in [
            Complex::new(0.0, y),
            Complex::new(-y, y),
            Complex::new(-y, 0.1 * y),
        ] {
            let r = t.stability_function(&t.b, z).norm();
            assert!(r <= 1.0 + 1e-12, "|R({z})| = {r}");
        }
    }
    let far = t.stability_function(&t.b, Complex::new(-1e12, 0.0)).norm();
    assert!(far < 1e-9, "R(-1e12) = {far}");
    for j in 0..4 {
        let last = t.alpha[3][j] + if j == 3 { t.gamma } else { t.gamma_ij[3][j] };
        assert!(
            (t.b[j] - last).abs() < 1e-15,
            "b_{j} = {} vs {last}",
            t.b[j]
        );
    }
}

fn run_to<S: OdeSystem>(sys: &mut S, y0: &[f64], t_end: f64, tol: f64) -> RosenbrockStepper {
    let m = Rosenbrock::new(tol, tol).unwrap();
    let mut st = RosenbrockStepper::new(&m, sys, 0.0, y0, t_end).unwrap();
    while st.step(sys).unwrap() != StepOutcome::Finished {}
    st
}

/// Van der Pol at μ = 1000 (ε = 10⁻⁶) to t = 2 against Hairer's reference.
/// On the slow manifold |∂f₂/∂y₂| = (y₁² − 1)/ε ≈ 3·10⁶ 1/s, so an
/// explicit method's stability bound (|hλ| ≲ 3.3) needs ≳ 10⁶ steps; this
/// takes fewer than 10⁴.
#[test]
fn val_van_der_pol_mu_1000() {
    let mut sys = VanDerPol::default();
    let st = run_to(&mut sys, &VanDerPol::Y0, 2.0, 1e-7);
    let y = st.y();
    for (k, (a, b)) in y.iter().zip(VanDerPol::Y_AT_2).enumerate() {
        assert!((a - b).abs() < 2e-4 * b.abs(), "y{k}: {a} vs {b}");
    }
    let s = st.stats();
    assert!(s.accepted < 10_000, "{s:?}");
    assert_eq!(s.factorizations, s.attempts());
}

/// Robertson to t = 10¹¹ against the IVP test set; the invariant
/// y₁ + y₂ + y₃ = 1 holds to round-off (Rosenbrock methods preserve linear
/// invariants).
#[test]
fn val_robertson_to_1e11() {
    let mut sys = Robertson;
    let m = Rosenbrock::new(1e-6, 1e-12).unwrap();
    let mut st = RosenbrockStepper::new(&m, &mut sys, 0.0, &Robertson::Y0, 1e11).unwrap();
    while st.step(&mut sys).unwrap() != StepOutcome::Finished {
        let y = st.y();
        assert!((y[0] + y[1] + y[2] - 1.0).abs() < 1e-12, "{y:?}");
    }
    let y = st.y();
    let r = Robertson::Y_AT_1E11;
    assert!((y[0] - r[0]).abs() < 0.01 * r[0], "y1 {} vs {}", y[0], r[0]);
    assert!((y[1] - r[1]).abs() < 0.01 * r[1], "y2 {} vs {}", y[1], r[1]);
    assert!((y[2] - r[2]).abs() < 1e-9, "y3 {} vs {}", y[2], r[2]);
    assert!(st.stats().accepted < 2000, "{:?}", st.stats());
}

/// HIRES against the IVP test set: the error falls with the tolerance at
/// about the method's order.
#[test]
fn val_hires_converges_to_the_reference() {
    let mut errs = Vec::new();
    for tol in [1e-5, 1e-7, 1e-9] {
        let mut sys = Hires;
        let st = run_to(&mut sys, &Hires::Y0, Hires::T_END, tol);
        let err = st
            .y()
            .iter()
            .zip(Hires::Y_END)
            .map(|(a, b)| ((a - b) / b).abs())
            .fold(0.0, f64::max);
        errs.push((tol, err, st.stats().accepted));
    }
    assert!(errs[2].1 < 1e-5, "{errs:?}");
    assert!(errs[0].1 > errs[1].1 && errs[1].1 > errs[2].1, "{errs:?}");
}

/// A run interrupted, serialised and restored continues bit for bit; an
/// event is located on the dense output.
#[test]
fn val_restored_run_continues_bit_for_bit_and_finds_events() {
    struct Vdp(VanDerPol);
    impl OdeSystem for Vdp {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, t: f64, y: &[f64], d: &mut [f64]) {
            self.0.rhs(t, y, d)
        }
        fn w_support(&self) -> tether_core::integrator::WSupport {
            self.0.w_support()
        }
        fn dense_jacobian(
            &mut self,
            t: f64,
            y: &[f64],
            f: &[f64],
            j: &mut [f64],
        ) -> Result<(), tether_core::integrator::JacobianUnavailable> {
            self.0.dense_jacobian(t, y, f, j)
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
    let mut sys = Vdp(VanDerPol::default());
    let m = Rosenbrock::new(1e-6, 1e-6).unwrap();
    let mut a = RosenbrockStepper::new(&m, &mut sys, 0.0, &VanDerPol::Y0, 1.5).unwrap();
    for _ in 0..30 {
        a.step(&mut sys).unwrap();
    }
    let json = serde_json::to_string(&a).unwrap();
    let mut b: RosenbrockStepper = serde_json::from_str(&json).unwrap();
    let mut zero = None;
    loop {
        let (oa, ob) = (a.step(&mut sys).unwrap(), b.step(&mut sys).unwrap());
        assert_eq!(oa, ob);
        assert_eq!(a.t().to_bits(), b.t().to_bits());
        assert!(a
            .y()
            .iter()
            .zip(b.y())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
        match oa {
            StepOutcome::Event { t, .. } => {
                zero.get_or_insert(t);
                assert!(a.y()[0].abs() < 1e-6, "y1 at the event {}", a.y()[0]);
            }
            StepOutcome::Finished => break,
            StepOutcome::Accepted => {}
        }
    }
    // The relaxation oscillation's first zero crossing of y1 (falling) is
    // near t ≈ 0.807 for ε = 1e-6 (the slow manifold reaches |y1| = 1 and
    // jumps).
    let tz = zero.expect("y1 crosses zero before t = 1.5");
    assert!(tz > 0.7 && tz < 0.9, "{tz}");
    assert_eq!(a.stats(), b.stats());
}
