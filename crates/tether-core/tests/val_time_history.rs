//! Inputs from time histories (`tether_core::history`) against closed
//! forms and the constant inputs they generalise.
//!
//! - **Rotating tow**: the lead on a circle of radius R at rate ω (a
//!   position table), no gravity, vacuum, an end mass m on an elastic line
//!   (EA, ρ per unit length, unstretched length L). In steady rotation the
//!   line lies straight along the radius through the lead; with y(s) the
//!   radius of the line's material point at unstretched arc length s from
//!   the lead, the centripetal balance `dT/ds = −ρ ω² y` and the stretch
//!   `dy/ds = 1 + T/EA` give `y'' = −k² y`, k² = ρω²/EA, so
//!   `y = R cos ks + B sin ks`, `T = EA (y' − 1)`, and the end condition
//!   `T(L) = m ω² y(L)` gives
//!   `B = (EA + EA R k sin kL + m ω² R cos kL) / (EA k cos kL − m ω² sin kL)`;
//!   the lead's tension is `T(0) = EA (B k − 1)`, the end mass's radius
//!   `y(L)`. The run starts in rigid rotation with the line straight and
//!   unstretched; its stretching (damped) excites through the Coriolis
//!   force a swing of the line that nothing damps in vacuum, whose mean
//!   tension is second order in its amplitude: a stiff line (strain 0.2 %)
//!   keeps it small. Means over the fourth revolution are compared.
//! - A velocity table of one constant velocity is today's
//!   `PrescribedVelocity`, bit for bit; a straight-line position table
//!   matches it to the integrator's tolerance.
//! - A one-point force history equals the constant applied force, bit for
//!   bit; a ramp force `F = k t` on a free body moves it by `k t³/(6 m)`.
//! - A one-point reel resistance table against time equals the same
//!   constant resistance against line out, bit for bit.

use tether_core::config::{
    AppliedForceConfig, Damping, Deployment, EndMotion, ForceAxes, ForceHistoryConfig, ForceTarget,
};
use tether_core::history::{MotionPath, PathKind, VectorHistory};
use tether_core::reel::ResistanceLaw;
use tether_core::table::Table1D;
use tether_core::{Recorder, Simulation, Summary, SystemConfig};

fn run(c: &SystemConfig, rate: f64) -> (Summary, Recorder) {
    Simulation::new(c).unwrap().run_recorded(rate).unwrap()
}

fn bits(r: &Recorder) -> Vec<u64> {
    r.follower
        .iter()
        .chain(&r.lead)
        .flat_map(|b| {
            b.position_m
                .iter()
                .chain(&b.velocity_m_s)
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        })
        .chain(r.tension_n.iter().map(|x| x.to_bits()))
        .collect()
}

/// The closed form: (lead tension N, end radius m).
fn rotating_tow(r: f64, w: f64, l: f64, rho: f64, ea: f64, m: f64) -> (f64, f64) {
    let k = (rho * w * w / ea).sqrt();
    let (s, c) = (k * l).sin_cos();
    let b = (ea + ea * r * k * s + m * w * w * r * c) / (ea * k * c - m * w * w * s);
    (ea * (b * k - 1.0), r * c + b * s)
}

fn vacuum_line(beads: usize) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.gravity_m_s2 = 0.0;
    c.environment.atmosphere = tether_core::atmosphere::Atmosphere::Vacuum;
    c.environment.ground = false;
    c.tether.beads = beads;
    c.tether.length_m = 100.0;
    c.tether.linear_density_kg_m = 0.1;
    c.tether.axial_stiffness_n = 2.0e4;
    c.tether.damping = Damping::Ratio { ratio: 0.5 };
    c.follower.mass_kg = 5.0;
    c.lead.mass_kg = 100.0;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([1.0, 0.0, 0.0]),
    };
    c.initial.lead_position_m = [50.0, 0.0, 1000.0];
    c
}

/// Lead tension (mean over the last revolution) and end radius of the
/// rotating tow with `beads` beads.
/// The line's EA in the rotating tow, N (strain 0.2 %).
const EA: f64 = 2.0e5;

fn rotating_run(beads: usize) -> (f64, f64) {
    let (r0, w) = (50.0, 0.5);
    let mut c = vacuum_line(beads);
    c.tether.axial_stiffness_n = EA;
    // The circle, sampled every 0.05 s from −1 s to 61 s.
    let time: Vec<f64> = (0..=1240).map(|i| -1.0 + 0.05 * i as f64).collect();
    let pos: Vec<[f64; 3]> = time
        .iter()
        .map(|&t| [r0 * (w * t).cos(), r0 * (w * t).sin(), 0.0])
        .collect();
    let path = MotionPath::new(PathKind::Position, time, pos, "lead.path").unwrap();
    let (v0, _) = path.velocity_acceleration(0.0);
    c.initial.lead_velocity_m_s = v0;
    c.lead.motion = EndMotion::Path { path };
    // Start in rigid rotation: the follower at ω (R + L).
    c.initial.follower_velocity_m_s = Some([0.0, w * (r0 + 100.0), 0.0]);
    let revolution = std::f64::consts::TAU / w;
    c.solver.end_time_s = 4.0 * revolution;
    let (_, rec) = run(&c, 20.0);
    let n = rec.time_s.len();
    let last: Vec<usize> = (0..n)
        .filter(|&i| rec.time_s[i] >= c.solver.end_time_s - revolution)
        .collect();
    let elements = beads + 1;
    let tension = last
        .iter()
        .map(|&i| rec.tension_n[i * elements])
        .sum::<f64>()
        / last.len() as f64;
    let tmin = last
        .iter()
        .map(|&i| rec.tension_n[i * elements])
        .fold(f64::INFINITY, f64::min);
    let tmax = last
        .iter()
        .map(|&i| rec.tension_n[i * elements])
        .fold(0.0, f64::max);
    let p = rec.follower[n - 1].position_m;
    let l = rec.lead[n - 1].position_m;
    let lag = (p[1] * l[0] - p[0] * l[1]).atan2(p[0] * l[0] + p[1] * l[1]);
    println!("{beads} beads: lead tension {tmin:.2}..{tmax:.2} N over the last revolution, lag {lag:.2e} rad");
    let radius = last
        .iter()
        .map(|&i| {
            let p = rec.follower[i].position_m;
            p[0].hypot(p[1])
        })
        .sum::<f64>()
        / last.len() as f64;
    (tension, radius)
}

#[test]
fn val_rotating_tow_against_the_closed_form() {
    let (t_ref, r_ref) = rotating_tow(50.0, 0.5, 100.0, 0.1, EA, 5.0);
    let rigid = 5.0 * 0.25 * 150.0 + 0.1 * 0.25 * (50.0 * 100.0 + 5000.0);
    let (t, r) = rotating_run(20);
    println!(
        "closed form: lead tension {t_ref:.3} N (inextensible {rigid:.3} N), end radius {r_ref:.4} m; \
         20 beads: {t:.3} N ({:+.3e}), {r:.4} m ({:+.3e})",
        t / t_ref - 1.0,
        r / r_ref - 1.0
    );
    assert!(
        (t / t_ref - 1.0).abs() < 1e-3,
        "tension {t} against {t_ref}"
    );
    assert!((r / r_ref - 1.0).abs() < 1e-5, "radius {r} against {r_ref}");
}

/// Bead-count convergence of the rotating tow (5, 10, 20, 40 beads).
#[test]
#[ignore = "convergence study, a few seconds: cargo test --release -p tether-core --test val_time_history -- --ignored"]
fn val_rotating_tow_converges_with_beads() {
    let (t_ref, r_ref) = rotating_tow(50.0, 0.5, 100.0, 0.1, EA, 5.0);
    for beads in [5, 10, 20, 40] {
        let (t, r) = rotating_run(beads);
        println!(
            "{beads} beads: tension error {:+.3e}, radius error {:+.3e}",
            t / t_ref - 1.0,
            r / r_ref - 1.0
        );
    }
}

fn tow() -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 10;
    c.tether.length_m = 100.0;
    c.initial.lead_velocity_m_s = [50.0, 0.0, 0.0];
    c.initial.lead_position_m = [0.0, 0.0, 1000.0];
    c.deployment = Deployment::FullyDeployed { direction: None };
    c.environment.ground = false;
    c.solver.end_time_s = 3.0;
    c
}

#[test]
fn val_constant_velocity_path_is_the_prescribed_velocity() {
    let mut c = tow();
    c.lead.motion = EndMotion::PrescribedVelocity {
        velocity_m_s: [50.0, 0.0, 0.0],
    };
    let (s0, r0) = run(&c, 20.0);
    c.lead.motion = EndMotion::Path {
        path: MotionPath::new(PathKind::Velocity, vec![0.0], vec![[50.0, 0.0, 0.0]], "p").unwrap(),
    };
    let (s1, r1) = run(&c, 20.0);
    assert_eq!(bits(&r0), bits(&r1));
    assert_eq!(s0.max_tension_n.to_bits(), s1.max_tension_n.to_bits());
    // The same straight line as positions: a spline through a line is the line.
    let time: Vec<f64> = (0..=10).map(|i| i as f64).collect();
    let pos = time.iter().map(|&t| [50.0 * t, 0.0, 0.0]).collect();
    c.lead.motion = EndMotion::Path {
        path: MotionPath::new(PathKind::Position, time, pos, "p").unwrap(),
    };
    let (s2, r2) = run(&c, 20.0);
    let dx = r2
        .follower
        .iter()
        .zip(&r0.follower)
        .map(|(a, b)| {
            (0..3)
                .map(|j| (a.position_m[j] - b.position_m[j]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max);
    println!("position table against prescribed velocity: follower within {dx:.2e} m, max tension {} / {} N", s2.max_tension_n, s0.max_tension_n);
    assert!(dx < 1e-4 && (s2.max_tension_n / s0.max_tension_n - 1.0).abs() < 1e-5);
}

/// The lead fixed, the line slack: the follower is a free body.
fn free_follower() -> SystemConfig {
    let mut c = vacuum_line(10);
    c.lead.motion = EndMotion::Fixed;
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.solver.end_time_s = 2.0;
    c
}

#[test]
fn val_force_histories_against_closed_forms() {
    // A one-point history is the constant force.
    let mut c = free_follower();
    c.space.applied_forces.push(AppliedForceConfig {
        target: ForceTarget::Follower,
        force_n: [-3.0, 1.0, 0.5],
        start_s: 0.0,
        end_s: 100.0,
    });
    let (_, r0) = run(&c, 20.0);
    c.space.applied_forces.clear();
    c.force_histories.push(ForceHistoryConfig {
        target: ForceTarget::Follower,
        axes: ForceAxes::World,
        force: VectorHistory {
            time_s: vec![0.0],
            value: vec![[-3.0, 1.0, 0.5]],
        },
    });
    let (_, r1) = run(&c, 20.0);
    assert_eq!(bits(&r0), bits(&r1));
    // A ramp F = k t towards the lead (the line stays slack): x = k t³/(6m).
    let (k, m) = (10.0, 5.0);
    c.force_histories[0].force = VectorHistory {
        time_s: vec![0.0, 10.0],
        value: vec![[0.0; 3], [-10.0 * k, 0.0, 0.0]],
    };
    let (_, r) = run(&c, 20.0);
    let x0 = r.follower[0].position_m[0];
    let mut worst: f64 = 0.0;
    for (i, t) in r.time_s.iter().enumerate() {
        let x = x0 - r.follower[i].position_m[0];
        worst = worst.max((x - k * t.powi(3) / (6.0 * m)).abs());
    }
    println!("ramp force: displacement within {worst:.2e} m of k t³/(6m) (2.67 m at 2 s)");
    assert!(worst < 1e-6, "{worst}");
    assert!(r.tension_n.iter().all(|&t| t == 0.0) || r.tension_n.iter().skip(1).all(|&t| t >= 0.0));
}

#[test]
fn val_reel_time_table_is_the_constant_resistance() {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 10;
    c.solver.end_time_s = 3.0;
    c.deployment = Deployment::AllOut {
        initial_line_out_m: 0.0,
        direction: None,
    };
    let table = |x: f64| Table1D::new(vec![x], vec![40.0], "x", "resistance").unwrap();
    c.reel.resistance = ResistanceLaw::TableLineOut { table: table(0.0) };
    let (s0, r0) = run(&c, 20.0);
    c.reel.resistance = ResistanceLaw::TableTime { table: table(0.0) };
    let (s1, r1) = run(&c, 20.0);
    assert_eq!(bits(&r0), bits(&r1));
    assert_eq!(r0.line_out_m, r1.line_out_m);
    assert_eq!(s0.max_tension_n.to_bits(), s1.max_tension_n.to_bits());
    // A brake that comes on at 1 s pays out less line than none.
    c.reel.resistance = ResistanceLaw::TableTime {
        table: Table1D::new(vec![1.0, 1.5], vec![0.0, 200.0], "x", "resistance").unwrap(),
    };
    let (_, r2) = run(&c, 20.0);
    c.reel.resistance = ResistanceLaw::None;
    let (_, r3) = run(&c, 20.0);
    let (a, b) = (
        *r2.line_out_m.last().unwrap(),
        *r3.line_out_m.last().unwrap(),
    );
    println!("line out at 3 s: brake from 1 s {a:.3} m, none {b:.3} m");
    assert!(a < b);
}
