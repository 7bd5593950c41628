//! Bending stiffness (`tether.bending_stiffness`, `forces::bending`)
//! against Euler–Bernoulli beam theory: a horizontal line clamped at a
//! fixed lead (`tether.lead_tangent`) and free at the follower, in vacuum,
//! released straight from rest under gravity. Undamped in bending, it
//! oscillates about its static shape, so
//! - the tip deflection averaged over whole periods is the static one,
//!   `δ = w L⁴/(8 EI) + P L³/(3 EI)` (own weight w = ρ g, plus the
//!   follower's weight P at the tip, by superposition);
//! - the tip oscillates at the first natural frequency of a clamped–free
//!   beam with a tip mass M, `ω₁ = β² √(EI/(ρ L⁴))` with β the first root of
//!   `1 + cos β cosh β + μ β (cos β sinh β − sin β cosh β) = 0`, μ = M/(ρ L);
//!
//! both converging as the bead count grows; and DOPRI5, the Rosenbrock-W
//! method (bending explicit) and "auto" agree.

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Deployment, EndMotion};
use tether_core::integrator::MethodKind;
use tether_core::output::NoOutput;
use tether_core::sim::RunOptions;
use tether_core::{Simulation, SystemConfig};

const L: f64 = 1.0;
const RHO: f64 = 0.1;
const EI: f64 = 100.0;
const TIP_KG: f64 = 0.005;

fn cantilever(beads: usize, method: MethodKind) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.ground = false;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([1.0, 0.0, 0.0]),
    };
    c.lead.motion = EndMotion::Fixed;
    c.initial.lead_position_m = [0.0; 3];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = None;
    c.follower.mass_kg = TIP_KG;
    c.tether.length_m = L;
    c.tether.linear_density_kg_m = RHO;
    c.tether.axial_stiffness_n = 1.0e5;
    c.tether.beads = beads;
    c.tether.bending_stiffness_n_m2 = EI;
    c.tether.lead_tangent = Some([1.0, 0.0, 0.0]);
    c.solver.rtol = 1e-8;
    c.solver.atol = 1e-10;
    c.solver.method = method;
    c
}

/// The first root β of the clamped–free characteristic equation with tip
/// mass ratio `mu`, by bisection on [1, 2] (1.8751 without a tip mass).
fn beta1(mu: f64) -> f64 {
    let f = |b: f64| 1.0 + b.cos() * b.cosh() + mu * b * (b.cos() * b.sinh() - b.sin() * b.cosh());
    let (mut lo, mut hi) = (1.0, 2.0);
    assert!(f(lo) * f(hi) < 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(lo) * f(mid) <= 0.0 {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Tip depth samples, m, every `dt` s over `periods` periods of `omega`.
fn tip_history(c: &SystemConfig, omega: f64, periods: usize, per_period: usize) -> Vec<f64> {
    let sim = Simulation::new(c).unwrap();
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    let dt = 2.0 * std::f64::consts::PI / omega / per_period as f64;
    let mut out = vec![0.0];
    for k in 1..=periods * per_period {
        run.step_to(k as f64 * dt).unwrap();
        let x = run.positions_m();
        out.push(-x[x.len() - 1][2]);
    }
    out
}

/// Mean (over whole periods) and the period measured from the upward
/// crossings of the mean, in samples.
fn mean_and_period(z: &[f64]) -> (f64, f64) {
    let body = &z[..z.len() - 1];
    let mean = body.iter().sum::<f64>() / body.len() as f64;
    let mut crossings = Vec::new();
    for k in 1..z.len() {
        let (a, b) = (z[k - 1] - mean, z[k] - mean);
        if a < 0.0 && b >= 0.0 {
            crossings.push(k as f64 - 1.0 + a / (a - b));
        }
    }
    let n = crossings.len();
    assert!(n >= 3, "{n} crossings");
    (mean, (crossings[n - 1] - crossings[0]) / (n - 1) as f64)
}

#[test]
fn val_cantilever_deflection_and_frequency_converge_to_beam_theory() {
    let g = SystemConfig::frost1999_nominal().environment.gravity_m_s2;
    let delta = (RHO * g * L.powi(4) / 8.0 + TIP_KG * g * L.powi(3) / 3.0) / EI;
    let b = beta1(TIP_KG / (RHO * L));
    let omega = b * b * (EI / (RHO * L.powi(4))).sqrt();
    let (periods, per_period) = (8, 64);
    let mut errors = Vec::new();
    for beads in [5, 10, 20] {
        let c = cantilever(beads, MethodKind::Dopri5);
        let z = tip_history(&c, omega, periods, per_period);
        let (mean, period) = mean_and_period(&z);
        // Samples are T₁/per_period apart.
        let omega_got = omega * per_period as f64 / period;
        let (ed, ew) = (
            (mean - delta).abs() / delta,
            (omega_got - omega).abs() / omega,
        );
        eprintln!("{beads} beads: δ {mean} m (beam {delta}), ω {omega_got} (beam {omega}); errors {ed:.2e} {ew:.2e}");
        errors.push((ed, ew));
    }
    // Second order: each halving of the bead spacing divides the errors by
    // about 4 (measured 3.6–4.7 on the deflection).
    for w in errors.windows(2) {
        assert!(
            w[1].0 < w[0].0 / 3.0 && w[1].1 < w[0].1 / 3.0,
            "not second order: {errors:?}"
        );
    }
    let (ed, ew) = errors[2];
    assert!(ed < 3e-3 && ew < 1e-3, "20 beads: {errors:?}");
}

/// DOPRI5, the Rosenbrock-W method and "auto" follow the same oscillation.
#[test]
fn val_bending_runs_agree_across_integrators() {
    let g = SystemConfig::frost1999_nominal().environment.gravity_m_s2;
    let delta = (RHO * g * L.powi(4) / 8.0 + TIP_KG * g * L.powi(3) / 3.0) / EI;
    let b = beta1(TIP_KG / (RHO * L));
    let omega = b * b * (EI / (RHO * L.powi(4))).sqrt();
    let reference = tip_history(&cantilever(10, MethodKind::Dopri5), omega, 3, 16);
    for method in [MethodKind::Rosenbrock, MethodKind::Auto] {
        let z = tip_history(&cantilever(10, method), omega, 3, 16);
        for (k, (a, r)) in z.iter().zip(&reference).enumerate() {
            assert!(
                (a - r).abs() < 1e-3 * delta,
                "{method:?}, sample {k}: tip {a} m, DOPRI5 {r} m"
            );
        }
    }
}
