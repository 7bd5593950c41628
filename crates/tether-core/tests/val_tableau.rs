//! Validation of the public DOPRI5 tableau and of the controller settings
//! against independent references: Butcher's order conditions, the
//! published stability polynomial and real-axis stability boundary (Hairer
//! & Wanner, *Solving ODEs II*, §IV.2), and a step sequence of the classical
//! I controller computed here from the coefficients as printed in Hairer,
//! Nørsett & Wanner I, Table II.5.2.

use tether_core::config::SolverConfig;
use tether_core::integrator::problems::Arenstorf;
use tether_core::integrator::tableau::{ButcherTableau, Ratio, DOPRI5};
use tether_core::integrator::{AnyMethod, MethodKind, OdeSystem, StepOutcome, Stepper};

type R = Ratio;

fn dot(u: &[R], v: &[R]) -> R {
    u.iter().zip(v).fold(R::ZERO, |s, (a, b)| s.add(a.mul(*b)))
}

fn times<const S: usize>(t: &ButcherTableau<S>, v: &[R]) -> Vec<R> {
    (0..S).map(|i| dot(&t.a[i], v)).collect()
}

fn hadamard(u: &[R], v: &[R]) -> Vec<R> {
    u.iter().zip(v).map(|(a, b)| a.mul(*b)).collect()
}

/// The order conditions `Φ(t) = 1/γ(t)` of the rooted trees up to order
/// `order` for weights `w` (Butcher; HNW I, Table II.2.2), each as
/// (tree, Φ, 1/γ). Written out tree by tree, with `c` the nodes.
fn conditions<const S: usize>(
    t: &ButcherTableau<S>,
    w: &[R],
    order: usize,
) -> Vec<(&'static str, R, R)> {
    let c: Vec<R> = t.c.to_vec();
    let one = vec![R::ONE; S];
    let c2 = hadamard(&c, &c);
    let c3 = hadamard(&c2, &c);
    let c4 = hadamard(&c3, &c);
    let ac = times(t, &c);
    let ac2 = times(t, &c2);
    let ac3 = times(t, &c3);
    let aac = times(t, &ac);
    let aac2 = times(t, &ac2);
    let aaac = times(t, &aac);
    let a_cac = times(t, &hadamard(&c, &ac));
    let q = |n: i128, d: i128| R::new(n, d);
    let mut out = vec![("τ", dot(w, &one), q(1, 1))];
    if order >= 2 {
        out.push(("[τ]", dot(w, &c), q(1, 2)));
    }
    if order >= 3 {
        out.push(("[τ,τ]", dot(w, &c2), q(1, 3)));
        out.push(("[[τ]]", dot(w, &ac), q(1, 6)));
    }
    if order >= 4 {
        out.push(("[τ,τ,τ]", dot(w, &c3), q(1, 4)));
        out.push(("[τ,[τ]]", dot(w, &hadamard(&c, &ac)), q(1, 8)));
        out.push(("[[τ,τ]]", dot(w, &ac2), q(1, 12)));
        out.push(("[[[τ]]]", dot(w, &aac), q(1, 24)));
    }
    if order >= 5 {
        out.push(("[τ,τ,τ,τ]", dot(w, &c4), q(1, 5)));
        out.push(("[τ,τ,[τ]]", dot(w, &hadamard(&c2, &ac)), q(1, 10)));
        out.push(("[τ,[τ,τ]]", dot(w, &hadamard(&c, &ac2)), q(1, 15)));
        out.push(("[τ,[[τ]]]", dot(w, &hadamard(&c, &aac)), q(1, 30)));
        out.push(("[[τ],[τ]]", dot(w, &hadamard(&ac, &ac)), q(1, 20)));
        out.push(("[[τ,τ,τ]]", dot(w, &ac3), q(1, 20)));
        out.push(("[[τ,[τ]]]", dot(w, &a_cac), q(1, 40)));
        out.push(("[[[τ,τ]]]", dot(w, &aac2), q(1, 60)));
        out.push(("[[[[τ]]]]", dot(w, &aaac), q(1, 120)));
    }
    out
}

#[test]
fn val_dopri5_is_explicit_consistent_and_fsal() {
    let t = &DOPRI5;
    assert_eq!(t.stages(), 7);
    for i in 0..7 {
        for j in i..7 {
            assert_eq!(t.a[i][j], R::ZERO, "a[{i}][{j}]: not explicit");
        }
        // Row sums equal the nodes (exactly).
        let s = t.a[i].iter().fold(R::ZERO, |s, a| s.add(*a));
        assert_eq!(s, t.c[i], "row {i}");
    }
    assert!(t.fsal);
    assert_eq!(t.c[6], R::ONE);
    assert_eq!(t.a[6], t.b);
    assert_eq!((t.order, t.embedded_order), (5, 4));
    assert!(t.source.contains("Dormand") && t.source.contains("Table II.5.2"));
}

/// All 17 conditions up to order 5 hold exactly for b; b̂ satisfies the 8
/// up to order 4 and misses order 5 (else the error estimate would vanish).
#[test]
fn val_dopri5_order_conditions_exactly() {
    let b = conditions(&DOPRI5, &DOPRI5.b, 5);
    assert_eq!(b.len(), 17);
    for (tree, phi, want) in &b {
        assert_eq!(phi, want, "b, tree {tree}: {phi} vs {want}");
    }
    let bh = conditions(&DOPRI5, &DOPRI5.b_hat, 5);
    for (tree, phi, want) in &bh[..8] {
        assert_eq!(phi, want, "b̂, tree {tree}: {phi} vs {want}");
    }
    assert!(
        bh[8..].iter().any(|(_, phi, want)| phi != want),
        "b̂ is of order 5"
    );
    // The error weights are b − b̂, as printed by Hairer (E1..E7 of DOPRI5).
    let e_hairer = [
        R::new(71, 57600),
        R::ZERO,
        R::new(-71, 16695),
        R::new(71, 1920),
        R::new(-17253, 339200),
        R::new(22, 525),
        R::new(-1, 40),
    ];
    assert_eq!(DOPRI5.error_weights(), e_hairer);
}

/// `R(z) = 1 + z + z²/2 + z³/6 + z⁴/24 + z⁵/120 + z⁶/600` (HNW II, §IV.2),
/// computed exactly from the tableau.
#[test]
fn val_dopri5_stability_polynomial_is_the_published_one() {
    let p = DOPRI5.stability_polynomial();
    let published = [1, 1, 2, 6, 24, 120, 600].map(|d| R::new(1, d));
    assert_eq!(p.exact_coefficients(), &published);
    assert_eq!(p.degree(), 6);
    let f: Vec<f64> = published.iter().map(|c| c.to_f64()).collect();
    assert_eq!(p.coefficients(), &f[..]);
    // |R| at a point, against the polynomial typed here.
    let z = nalgebra::Complex::new(-1.3, 2.1);
    let mut want = nalgebra::Complex::new(0.0, 0.0);
    for (k, d) in [1.0, 1.0, 2.0, 6.0, 24.0, 120.0, 600.0].iter().enumerate() {
        want += z.powi(k as i32) / *d;
    }
    assert!((p.abs(z) - want.norm()).abs() < 1e-13 * want.norm());
}

/// The stability interval on the negative real axis is [−3.3066, 0]
/// (HNW II, §IV.2, Fig. 2.1 and the stability-domain tables); along the
/// imaginary axis the region reaches just below 1.
#[test]
fn val_dopri5_real_axis_stability_boundary() {
    let p = DOPRI5.stability_polynomial();
    let r = p.radius_for_damping_ratio(1.0);
    assert!((r - 3.3066).abs() < 5e-5, "{r}");
    // Overdamped ratios map to the real axis too.
    assert_eq!(p.radius_for_damping_ratio(2.0), r);
    // Independently: |R(x)| of the published polynomial crosses 1 there.
    let r_pub = |x: f64| {
        1.0 + x
            + x * x / 2.0
            + x.powi(3) / 6.0
            + x.powi(4) / 24.0
            + x.powi(5) / 120.0
            + x.powi(6) / 600.0
    };
    assert!(r_pub(-3.3065).abs() < 1.0 && r_pub(-3.3067).abs() > 1.0);
    let r0 = p.radius_for_damping_ratio(0.0);
    assert!((0.99..1.0).contains(&r0), "{r0}");
}

/// The classical I controller (β = 0, α = 1/5; HNW I, §II.4, eqs. 4.12–
/// 4.13) driving DOPRI5, written out here from the published coefficients:
/// returns every accepted `(t, h)` and the rejections.
fn i_controller_run(rtol: f64, atol: f64, h0: f64) -> (Vec<(f64, f64)>, usize) {
    let c = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
    let a: [&[f64]; 7] = [
        &[],
        &[1.0 / 5.0],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    let b = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
        0.0,
    ];
    let bh = [
        5179.0 / 57600.0,
        0.0,
        7571.0 / 16695.0,
        393.0 / 640.0,
        -92097.0 / 339200.0,
        187.0 / 2100.0,
        1.0 / 40.0,
    ];
    let mut sys = Arenstorf;
    let t_end = Arenstorf::PERIOD;
    let (mut t, mut y, mut h) = (0.0, Arenstorf::Y0.to_vec(), h0);
    let mut accepted = vec![];
    let mut rejected = 0;
    let mut last_rejected = false;
    while t < t_end {
        if t + 1.01 * h >= t_end {
            h = t_end - t;
        }
        let mut k = vec![vec![0.0; 4]; 7];
        for s in 0..7 {
            let ys: Vec<f64> = (0..4)
                .map(|i| y[i] + h * (0..s).map(|j| a[s][j] * k[j][i]).sum::<f64>())
                .collect();
            sys.rhs(t + c[s] * h, &ys, &mut k[s]);
        }
        let y_new: Vec<f64> = (0..4)
            .map(|i| y[i] + h * (0..7).map(|j| b[j] * k[j][i]).sum::<f64>())
            .collect();
        let err = ((0..4)
            .map(|i| {
                let e = h * (0..7).map(|j| (b[j] - bh[j]) * k[j][i]).sum::<f64>();
                let sk = atol + rtol * y[i].abs().max(y_new[i].abs());
                (e / sk).powi(2)
            })
            .sum::<f64>()
            / 4.0)
            .sqrt();
        // h_new = h min(10, max(0.2, 0.9 err^(-1/5))).
        let fac = (0.9 * err.powf(-0.2)).clamp(0.2, 10.0);
        if err <= 1.0 {
            accepted.push((t, h));
            t += h;
            y = y_new;
            h *= if last_rejected { fac.min(1.0) } else { fac };
            last_rejected = false;
        } else {
            rejected += 1;
            h *= fac;
            last_rejected = true;
        }
    }
    (accepted, rejected)
}

/// `simulation.controller_beta = 0` reaches the stepper: the engine's run
/// from the method that `SolverConfig` builds follows the I-controller
/// step sequence computed above, step for step; the default β = 0.04 does
/// not.
#[test]
fn val_controller_beta_zero_is_the_i_controller() {
    let (rtol, atol, h0) = (1e-7, 1e-7, 1e-3);
    let (reference, ref_rejected) = i_controller_run(rtol, atol, h0);
    assert!(ref_rejected > 0 && reference.len() > 100);
    let run = |beta: f64| {
        let cfg = SolverConfig {
            rtol,
            atol,
            controller_beta: beta,
            method: MethodKind::Dopri5,
            ..SolverConfig::default()
        };
        let AnyMethod::Dopri5(m) = cfg.build_method().unwrap() else {
            panic!("simulation.integrator = \"dopri5\" builds DOPRI5");
        };
        let m = AnyMethod::from(m.with_h_init(h0).unwrap());
        let mut sys = Arenstorf;
        let mut s = Stepper::new(&m, &mut sys, 0.0, &Arenstorf::Y0, Arenstorf::PERIOD).unwrap();
        let mut steps = vec![];
        loop {
            let o = s.step(&mut sys).unwrap();
            steps.push((s.t_prev(), s.t() - s.t_prev()));
            if o == StepOutcome::Finished {
                return (steps, s.stats().rejected as usize);
            }
        }
    };
    let (steps, rejected) = run(0.0);
    assert_eq!(steps.len(), reference.len());
    assert_eq!(rejected, ref_rejected);
    for (k, ((t, h), (tr, hr))) in steps.iter().zip(&reference).enumerate() {
        assert!(
            (t - tr).abs() <= 1e-9 * tr.abs().max(1.0) && (h / hr - 1.0).abs() < 1e-6,
            "step {k}: ({t}, {h}) vs ({tr}, {hr})"
        );
    }
    let (pi_steps, _) = run(0.04);
    assert_ne!(pi_steps.len(), reference.len());
}
