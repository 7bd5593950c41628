//! The Rosenbrock-W method on its own: the published tableau against the
//! order conditions and L-stability, and the stepper on standard stiff test
//! problems against their published reference solutions.

use nalgebra::Complex;
use tether_core::integrator::problems::{Hires, Robertson, VanDerPol};
use tether_core::integrator::tableau::{RosenbrockTableau, RODAS4P, ROS34PW2};
use tether_core::integrator::{
    Direction, JacobianUnavailable, MethodStepper, OdeSystem, Rosenbrock, RosenbrockKind,
    RosenbrockStepper, StepOutcome, WSupport,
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
    assert_l_stable(t);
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
    run_with(RosenbrockKind::Ros34pw2, sys, y0, t_end, tol)
}

fn run_with<S: OdeSystem>(
    kind: RosenbrockKind,
    sys: &mut S,
    y0: &[f64],
    t_end: f64,
    tol: f64,
) -> RosenbrockStepper {
    let m = Rosenbrock::new(tol, tol).unwrap().with_kind(kind);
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

/// The order conditions of Rosenbrock methods up to order 4 (Hairer &
/// Wanner II, §IV.7, Table 7.1; `β_ij = α_ij + γ_ij` below the diagonal,
/// `β'_i = Σ_{j<i} β_ij`, `α_i = Σ_j α_ij`): RODAS4P's `b` satisfy all
/// eight (order 4), its `b̂` the first four (order 3) and not the rest.
#[test]
fn val_rodas4p_order_conditions() {
    let t = &RODAS4P;
    let residuals = |w: &[f64; 6]| -> [f64; 8] {
        let s = 6;
        let g = t.gamma;
        let beta = |i: usize, j: usize| t.alpha[i][j] + t.gamma_ij[i][j];
        let bp: Vec<f64> = (0..s).map(|i| (0..i).map(|j| beta(i, j)).sum()).collect();
        let al: Vec<f64> = (0..s).map(|i| t.alpha[i].iter().sum()).collect();
        let sum = |f: &dyn Fn(usize) -> f64| (0..s).map(|i| w[i] * f(i)).sum::<f64>();
        [
            sum(&|_| 1.0) - 1.0,
            sum(&|i| bp[i]) - (0.5 - g),
            sum(&|i| al[i] * al[i]) - 1.0 / 3.0,
            sum(&|i| (0..i).map(|j| beta(i, j) * bp[j]).sum()) - (1.0 / 6.0 - g + g * g),
            sum(&|i| al[i].powi(3)) - 0.25,
            sum(&|i| al[i] * (0..i).map(|j| t.alpha[i][j] * bp[j]).sum::<f64>())
                - (1.0 / 8.0 - g / 3.0),
            sum(&|i| (0..i).map(|j| beta(i, j) * al[j] * al[j]).sum()) - (1.0 / 12.0 - g / 3.0),
            sum(&|i| {
                (0..i)
                    .map(|j| beta(i, j) * (0..j).map(|k| beta(j, k) * bp[k]).sum::<f64>())
                    .sum()
            }) - (1.0 / 24.0 - g / 2.0 + 1.5 * g * g - g.powi(3)),
        ]
    };
    let rb = residuals(&t.b);
    assert!(rb.iter().all(|r| r.abs() < 1e-13), "b: {rb:?}");
    let rh = residuals(&t.b_hat);
    assert!(rh[..4].iter().all(|r| r.abs() < 1e-13), "b̂: {rh:?}");
    assert!(
        rh[4..].iter().any(|r| r.abs() > 1e-3),
        "b̂ is not of order 4: {rh:?}"
    );
}

/// The converted RODAS4P gives back the transformed coefficients as
/// published (Steinebach 1995; Hairer's rodas.f): `a_ij`, `c_ij`, the
/// stage times `α_i` and `γ_i = Σ_j γ_ij`.
#[test]
fn val_rodas4p_reproduces_the_published_transformed_coefficients() {
    let c = RODAS4P.transformed();
    let a5 = [
        -7.170454962423024,
        -4.741636671481785,
        -16.31002631330971,
        -1.062004044111401,
    ];
    let published_a: [(usize, usize, f64); 15] = [
        (1, 0, 3.0),
        (2, 0, 1.831036793486759),
        (2, 1, 0.4955183967433795),
        (3, 0, 2.304376582692669),
        (3, 1, -0.05249275245743001),
        (3, 2, -1.176798761832782),
        (4, 0, a5[0]),
        (4, 1, a5[1]),
        (4, 2, a5[2]),
        (4, 3, a5[3]),
        (5, 0, a5[0]),
        (5, 1, a5[1]),
        (5, 2, a5[2]),
        (5, 3, a5[3]),
        (5, 4, 1.0),
    ];
    let published_c: [(usize, usize, f64); 15] = [
        (1, 0, -12.0),
        (2, 0, -8.791795173947035),
        (2, 1, -2.207865586973518),
        (3, 0, 10.81793056857153),
        (3, 1, 6.780270611428266),
        (3, 2, 19.5348594464241),
        (4, 0, 34.19095006749676),
        (4, 1, 15.49671153725963),
        (4, 2, 54.7476087596413),
        (4, 3, 14.16005392148534),
        (5, 0, 34.62605830930532),
        (5, 1, 15.30084976114473),
        (5, 2, 56.99955578662667),
        (5, 3, 18.40807009793095),
        (5, 4, -5.714285714285717),
    ];
    let close = |got: f64, want: f64| (got - want).abs() <= 1e-13 * want.abs().max(1.0);
    for (i, j, want) in published_a {
        assert!(close(c.a[i][j], want), "a_{i}{j} = {} vs {want}", c.a[i][j]);
    }
    for (i, j, want) in published_c {
        assert!(close(c.c[i][j], want), "c_{i}{j} = {} vs {want}", c.c[i][j]);
    }
    for (i, want) in [0.0, 0.75, 0.21, 0.63, 1.0, 1.0].into_iter().enumerate() {
        assert!(close(c.alpha_sum[i], want), "α_{i} = {}", c.alpha_sum[i]);
    }
    let g = RODAS4P.gamma_matrix();
    for (i, want) in [0.25, -0.5, -0.023504, -0.0362, 0.0, 0.0]
        .into_iter()
        .enumerate()
    {
        let gi: f64 = g[i][..=i].iter().sum();
        assert!((gi - want).abs() < 1e-13, "γ_{i} = {gi} vs {want}");
    }
    // Stiffly accurate in the transformed form: y_new is the last stage's
    // value plus u_6, the error estimate is u_6.
    let mut m = a5.to_vec();
    m.extend([1.0, 1.0]);
    for (i, want) in m.into_iter().enumerate() {
        assert!(close(c.m[i], want), "m_{i} = {} vs {want}", c.m[i]);
    }
    assert!(
        c.e[..5].iter().all(|e| e.abs() < 1e-13) && close(c.e[5], 1.0),
        "{:?}",
        c.e
    );
}

fn assert_l_stable<const S: usize>(t: &RosenbrockTableau<S>) {
    assert!(t.stability_at_infinity(&t.b).abs() < 1e-13, "{}", t.name);
    for k in 0..=2000 {
        let y = 10f64.powf(-3.0 + 9.0 * k as f64 / 2000.0);
        for z in [
            Complex::new(0.0, y),
            Complex::new(-y, y),
            Complex::new(-y, 0.1 * y),
        ] {
            let r = t.stability_function(&t.b, z).norm();
            assert!(r <= 1.0 + 1e-12, "{}: |R({z})| = {r}", t.name);
        }
    }
}

/// RODAS4P is L-stable (|R| ≤ 1 on the left half-plane, R(∞) = 0) and
/// stiffly accurate (b_i = α_6i + γ_6i).
#[test]
fn val_rodas4p_is_l_stable_and_stiffly_accurate() {
    let t = &RODAS4P;
    assert_l_stable(t);
    for j in 0..6 {
        let last = t.alpha[5][j] + if j == 5 { t.gamma } else { t.gamma_ij[5][j] };
        assert!(
            (t.b[j] - last).abs() < 1e-15,
            "b_{j} = {} vs {last}",
            t.b[j]
        );
    }
}

/// The harmonic oscillator `y'' = −y` with its exact Jacobian, solved
/// with a fixed step: the error at t = 2π against cos/sin falls as h^p
/// with p = 4 for RODAS4P and p = 3 for ROS34PW2.
#[test]
fn val_observed_order_on_the_oscillator() {
    struct Oscillator;
    impl OdeSystem for Oscillator {
        fn dim(&self) -> usize {
            2
        }
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) {
            d[0] = y[1];
            d[1] = -y[0];
        }
        fn w_support(&self) -> WSupport {
            WSupport::Dense
        }
        fn dense_jacobian(
            &mut self,
            _t: f64,
            _y: &[f64],
            _f: &[f64],
            j: &mut [f64],
        ) -> Result<(), JacobianUnavailable> {
            j.copy_from_slice(&[0.0, 1.0, -1.0, 0.0]);
            Ok(())
        }
    }
    let t_end = 2.0 * std::f64::consts::PI;
    for (kind, order) in [
        (RosenbrockKind::Rodas4p, 4.0),
        (RosenbrockKind::Ros34pw2, 3.0),
    ] {
        let err = |steps: u32| {
            let h = t_end / steps as f64;
            let m = Rosenbrock::new(1.0, 1.0)
                .unwrap()
                .with_kind(kind)
                .with_h_init(h)
                .unwrap()
                .with_h_max(h)
                .unwrap();
            let mut sys = Oscillator;
            let mut st = RosenbrockStepper::new(&m, &mut sys, 0.0, &[1.0, 0.0], t_end).unwrap();
            while st.step(&mut sys).unwrap() != StepOutcome::Finished {}
            assert_eq!(st.stats().rejected, 0);
            let y = st.y();
            ((y[0] - t_end.cos()).powi(2) + (y[1] + t_end.sin()).powi(2)).sqrt()
        };
        let (e1, e2) = (err(64), err(128));
        let p = (e1 / e2).log2();
        assert!(
            (p - order).abs() < 0.25,
            "{kind:?}: observed order {p} ({e1:e}, {e2:e})"
        );
    }
}

/// RODAS4P on the three stiff test problems against their references
/// (Van der Pol μ = 1000 at t = 2, Robertson at 10¹¹ with its invariant,
/// HIRES at t = 321.8122), in fewer steps than ROS34PW2 at the same
/// tolerance where the accuracy is high.
#[test]
fn val_rodas4p_on_the_stiff_test_problems() {
    let mut sys = VanDerPol::default();
    let st = run_with(RosenbrockKind::Rodas4p, &mut sys, &VanDerPol::Y0, 2.0, 1e-7);
    for (k, (a, b)) in st.y().iter().zip(VanDerPol::Y_AT_2).enumerate() {
        assert!((a - b).abs() < 2e-4 * b.abs(), "y{k}: {a} vs {b}");
    }
    let mut sys = VanDerPol::default();
    let ros = run_to(&mut sys, &VanDerPol::Y0, 2.0, 1e-7);
    assert!(
        st.stats().accepted < ros.stats().accepted,
        "RODAS4P {:?} vs ROS34PW2 {:?}",
        st.stats(),
        ros.stats()
    );

    let mut sys = Robertson;
    let m = Rosenbrock::new(1e-6, 1e-12)
        .unwrap()
        .with_kind(RosenbrockKind::Rodas4p);
    let mut st = RosenbrockStepper::new(&m, &mut sys, 0.0, &Robertson::Y0, 1e11).unwrap();
    while st.step(&mut sys).unwrap() != StepOutcome::Finished {
        let y = st.y();
        assert!((y[0] + y[1] + y[2] - 1.0).abs() < 1e-12, "{y:?}");
    }
    let (y, r) = (st.y(), Robertson::Y_AT_1E11);
    assert!((y[0] - r[0]).abs() < 0.01 * r[0], "y1 {} vs {}", y[0], r[0]);
    assert!((y[1] - r[1]).abs() < 0.01 * r[1], "y2 {} vs {}", y[1], r[1]);
    assert!((y[2] - r[2]).abs() < 1e-9, "y3 {} vs {}", y[2], r[2]);

    let mut sys = Hires;
    let st = run_with(
        RosenbrockKind::Rodas4p,
        &mut sys,
        &Hires::Y0,
        Hires::T_END,
        1e-9,
    );
    let err = st
        .y()
        .iter()
        .zip(Hires::Y_END)
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max);
    assert!(err < 1e-5, "HIRES max relative error {err}");
}
