//! The non-linear axial laws (`tether.law`, `config::AxialLaw`) against
//! independent references:
//! - a weight hanging from a fixed point on a line with a tabulated
//!   strain–tension curve settles at the length the table's inverse gives
//!   (each element's static tension is the weight below it; its strain is
//!   read back off the table here, by inverse interpolation written in this
//!   file), with each integrator;
//! - the energy a viscoelastic element dissipates over one cycle of a
//!   sinusoidal stretch equals the law's closed form `π (1 + α ε₀) c ω a²`
//!   (the elastic part `EA (ε + α ε²/2)` is conservative);
//! - the tabulated law's Jacobian blocks (the stiff integrator's `W`) are
//!   the central differences of its forces.

use std::f64::consts::PI;

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{AxialLaw, Damping, Deployment, EndMotion};
use tether_core::forces::tension::{element_jacobian_law, element_law, Law};
use tether_core::integrator::MethodKind;
use tether_core::output::NoOutput;
use tether_core::sim::RunOptions;
use tether_core::{Simulation, SystemConfig};

const STRAIN: [f64; 4] = [0.0, 0.01, 0.03, 0.06];
const TENSION_N: [f64; 4] = [0.0, 50.0, 300.0, 900.0];

/// The strain at tension `t` (N) by inverse interpolation of the table
/// (extended beyond its last point with the last segment's slope).
fn strain_at(t: f64) -> f64 {
    let i = (1..TENSION_N.len())
        .find(|&i| t <= TENSION_N[i])
        .unwrap_or(TENSION_N.len() - 1);
    let (t0, t1, e0, e1) = (TENSION_N[i - 1], TENSION_N[i], STRAIN[i - 1], STRAIN[i]);
    e0 + (t - t0) * (e1 - e0) / (t1 - t0)
}

/// A follower of `mass_kg` hanging in vacuum on a 10 m line from a fixed
/// lead at the origin, straight down, with the tabulated law and enough
/// damping to come to rest within the run.
fn hanging(mass_kg: f64, method: MethodKind) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.ground = false;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([0.0, 0.0, -1.0]),
    };
    c.lead.motion = EndMotion::Fixed;
    c.initial.lead_position_m = [0.0; 3];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = None;
    c.follower.mass_kg = mass_kg;
    c.tether.length_m = 10.0;
    c.tether.linear_density_kg_m = 0.1;
    c.tether.beads = 2;
    c.tether.axial_law = AxialLaw::Table {
        strain: STRAIN.to_vec(),
        tension_n: TENSION_N.to_vec(),
    };
    // EA = the table's steepest slope (20 kN), as the scenario default.
    c.tether.axial_stiffness_n = 20_000.0;
    // The global mode: k = EA_t/L with EA_t the table's slope at the
    // static tension; ηA / L = 2 ζ √(k M) damps it at ζ ≈ 0.8.
    let slope = (1..STRAIN.len())
        .map(|i| (TENSION_N[i] - TENSION_N[i - 1]) / (STRAIN[i] - STRAIN[i - 1]))
        .nth(
            (1..TENSION_N.len())
                .find(|&i| mass_kg * 9.8 <= TENSION_N[i])
                .unwrap_or(3)
                - 1,
        )
        .unwrap();
    let m = mass_kg + 0.5;
    c.tether.damping = Damping::Viscous {
        coefficient_n_s: 2.0 * 0.8 * 10.0 * (slope / 10.0 * m).sqrt(),
    };
    c.solver.end_time_s = 8.0;
    c.solver.rtol = 1e-9;
    c.solver.atol = 1e-9;
    c.solver.method = method;
    c
}

/// The static follower depth, m: Σ l_e (1 + ε(T_e)) with `T_e` the weight
/// of the nodes below element e.
fn expected_depth(c: &SystemConfig) -> f64 {
    let sim = Simulation::new(c).unwrap();
    let p = sim.params();
    let n = p.chain.elements;
    let g = c.environment.gravity_m_s2;
    (0..n)
        .map(|e| {
            let beads_below = (n - 1 - e) as f64;
            let t = g * (c.follower.mass_kg + beads_below * p.chain.bead_mass_kg);
            p.chain.rest_length_m[e] * (1.0 + strain_at(t))
        })
        .sum()
}

fn settled_depth(c: &SystemConfig) -> (f64, f64) {
    let sim = Simulation::new(c).unwrap();
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    run.step_to(c.solver.end_time_s).unwrap();
    let x = run.positions_m();
    let v = run.velocities_m_s();
    let n = x.len() - 1;
    (-x[n][2], v[n][2].abs())
}

/// Hanging weights on the three table segments and on the extrapolation
/// beyond the last point settle at the table's inverse, with DOPRI5 and
/// with the Rosenbrock-W method (whose `W` uses the table's local slope).
#[test]
fn val_hanging_weight_stretch_is_the_table_inverse() {
    // Static tensions ≈ 29, 196, 686 and 1177 N: segments 1, 2, 3 and
    // beyond the table.
    for mass in [3.0, 20.0, 70.0, 120.0] {
        let methods: &[MethodKind] = if mass == 70.0 {
            &[MethodKind::Dopri5, MethodKind::Rosenbrock, MethodKind::Auto]
        } else {
            &[MethodKind::Auto]
        };
        for &method in methods {
            let c = hanging(mass, method);
            let want = expected_depth(&c);
            let t0 = std::time::Instant::now();
            let (got, speed) = settled_depth(&c);
            eprintln!(
                "{mass} kg {method:?}: {got} m vs {want} m, {speed} m/s, {:?}",
                t0.elapsed()
            );
            assert!(
                speed < 1e-6,
                "{mass} kg, {method:?}: still moving at {speed} m/s"
            );
            assert!(
                (got - want).abs() < 1e-9 * want,
                "{mass} kg, {method:?}: depth {got} m, table inverse {want} m"
            );
        }
    }
}

/// Energy dissipated per cycle of `d = l (1 + ε₀ + ε_a sin ωt)` by a
/// viscoelastic element (α = 3): `∮ T ḋ dt = π (1 + α ε₀) c ω a²`, a = l ε_a,
/// by the trapezoidal rule (spectrally accurate for a periodic integrand).
#[test]
fn val_viscoelastic_energy_per_cycle_is_the_closed_form() {
    let (ea, alpha, l, c) = (1.0e5, 3.0, 2.0, 40.0);
    let law = Law::new(&AxialLaw::Viscoelastic { stiffening: alpha }, ea);
    let k = ea / l;
    for (eps0, eps_a, omega) in [(0.02, 0.01, 3.0), (0.05, 0.02, 10.0), (0.1, 0.05, 0.5)] {
        let a = l * eps_a;
        let steps = 4000;
        let period = 2.0 * PI / omega;
        let dt = period / steps as f64;
        let mut work = 0.0;
        for i in 0..steps {
            let t = i as f64 * dt;
            let d = l * (1.0 + eps0) + a * (omega * t).sin();
            let rate = a * omega * (omega * t).cos();
            // Node b moves along x; node a is at rest at the origin.
            let f = element_law::<true>(
                &law,
                &[0.0; 3],
                &[0.0; 3],
                &[d, 0.0, 0.0],
                &[rate, 0.0, 0.0],
                k,
                c,
                l,
                0.0,
            );
            // Power into the element: tension times elongation rate.
            work += f.tb * rate * dt;
        }
        let want = PI * (1.0 + alpha * eps0) * c * omega * a * a;
        assert!(
            (work - want).abs() < 1e-9 * want,
            "ε₀ {eps0}, ε_a {eps_a}, ω {omega}: {work} J per cycle, closed form {want} J"
        );
    }
}

/// The tabulated and viscoelastic laws' Jacobian blocks against central
/// differences of their forces, on every table segment and beyond it.
#[test]
fn val_law_jacobians_match_central_differences() {
    let ea = 20_000.0;
    let laws = [
        Law::new(
            &AxialLaw::Table {
                strain: STRAIN.to_vec(),
                tension_n: TENSION_N.to_vec(),
            },
            ea,
        ),
        Law::new(&AxialLaw::Viscoelastic { stiffening: 2.5 }, ea),
    ];
    let (pa, va) = ([0.1, -0.2, 0.3], [1.0, 0.5, -0.25]);
    let (k, c, rest, rest_rate) = (ea / 1.0, 35.0, 1.0, 0.2);
    for law in &laws {
        // Strains ≈ 0.5 %, 2 %, 4.5 %, 8 %, off the table's kinks.
        for stretch in [0.005, 0.02, 0.045, 0.08] {
            let dir = [0.6, 0.0, 0.8];
            let pb: [f64; 3] =
                std::array::from_fn(|i| pa[i] + (rest + stretch) * dir[i] + [0.0, 0.01, 0.0][i]);
            let vb = [-0.3, 2.0, 0.7];
            let force_a = |pb: &[f64; 3], vb: &[f64; 3]| {
                let e = element_law::<true>(law, &pa, &va, pb, vb, k, c, rest, rest_rate);
                std::array::from_fn::<f64, 3, _>(|i| e.ta * e.ua[i])
            };
            let jac = element_jacobian_law(law, &pa, &va, &pb, &vb, k, c, rest, rest_rate);
            let h = 1e-7;
            for j in 0..3 {
                let (mut xp, mut xm, mut vp, mut vm) = (pb, pb, vb, vb);
                xp[j] += h;
                xm[j] -= h;
                vp[j] += h;
                vm[j] -= h;
                let (fxp, fxm) = (force_a(&xp, &vb), force_a(&xm, &vb));
                let (fvp, fvm) = (force_a(&pb, &vp), force_a(&pb, &vm));
                for i in 0..3 {
                    let kx = (fxp[i] - fxm[i]) / (2.0 * h);
                    let cv = (fvp[i] - fvm[i]) / (2.0 * h);
                    assert!(
                        (jac.stiffness_n_m[i][j] - kx).abs() < 1e-5 * (1.0 + kx.abs()),
                        "{law:?} stretch {stretch}: K[{i}][{j}] = {}, central difference {kx}",
                        jac.stiffness_n_m[i][j]
                    );
                    assert!(
                        (jac.damping_n_s_m[i][j] - cv).abs() < 1e-5 * (1.0 + cv.abs()),
                        "{law:?} stretch {stretch}: C[{i}][{j}] = {}, central difference {cv}",
                        jac.damping_n_s_m[i][j]
                    );
                }
            }
        }
    }
}

/// A table that is not monotone, or does not start at (0, 0), is refused
/// with the offending point named.
#[test]
fn bad_tables_are_refused_with_the_point_named() {
    let mut c = hanging(1.0, MethodKind::Auto);
    let cases: [(&[f64], &[f64], &str); 5] = [
        (
            &[0.0, 0.02, 0.01],
            &[0.0, 1.0, 2.0],
            "tether.tension_table.strain[2]",
        ),
        (
            &[0.0, 0.01, 0.02],
            &[0.0, 5.0, 4.0],
            "tether.tension_table.tension[2]",
        ),
        (
            &[0.0, 0.01, 0.02],
            &[1.0, 5.0, 6.0],
            "tether.tension_table.tension[0]",
        ),
        (
            &[0.0, 0.01, 0.02],
            &[0.0, 5.0, 5.0],
            "tether.tension_table.tension[2]",
        ),
        (&[0.0], &[0.0], "tether.tension_table.strain"),
    ];
    for (strain, tension, key) in cases {
        c.tether.axial_law = AxialLaw::Table {
            strain: strain.to_vec(),
            tension_n: tension.to_vec(),
        };
        let e = c.validate().unwrap_err();
        assert_eq!(e.key, key, "{e}");
    }
    c.tether.axial_law = AxialLaw::Viscoelastic { stiffening: -1.0 };
    assert_eq!(c.validate().unwrap_err().key, "tether.stiffening");
}
