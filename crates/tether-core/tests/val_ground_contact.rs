//! Ground contact (`environment.ground_contact = "contact"`,
//! `forces::ground_contact`) against Coulomb friction's closed forms:
//! - a body sliding on the ground at v₀ comes to rest after `v₀²/(2 μ g)`
//!   (its line goes slack as it slides towards the fixed lead), with each
//!   integrator;
//! - a line lying on the ground, dragged at a steady speed by its lead,
//!   needs the tension `μ g (ρ L + M)` at the lead (the friction of the
//!   whole line and the follower it trails).

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Deployment, EndMotion, GroundContactConfig};
use tether_core::integrator::MethodKind;
use tether_core::output::NoOutput;
use tether_core::sim::RunOptions;
use tether_core::{Simulation, SystemConfig};

const MU: f64 = 0.4;

fn on_ground(direction: [f64; 3]) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.ground_contact = Some(GroundContactConfig {
        frequency_hz: 200.0,
        damping_ratio: 1.0,
        friction: MU,
        slip_speed_m_s: 1e-3,
    });
    c.deployment = Deployment::FullyDeployed {
        direction: Some(direction),
    };
    c.initial.lead_position_m = [0.0; 3];
    c.tether.length_m = 10.0;
    c.tether.beads = 4;
    c.tether.axial_stiffness_n = 1.0e4;
    c.solver.rtol = 1e-8;
    c.solver.atol = 1e-9;
    c
}

#[test]
fn val_body_slides_to_rest_after_v2_over_2_mu_g() {
    let v0 = 4.0;
    for method in [MethodKind::Auto, MethodKind::Dopri5, MethodKind::Rosenbrock] {
        let mut c = on_ground([1.0, 0.0, 0.0]);
        c.lead.motion = EndMotion::Fixed;
        c.initial.lead_velocity_m_s = [0.0; 3];
        c.initial.follower_velocity_m_s = Some([-v0, 0.0, 0.0]);
        c.follower.mass_kg = 2.0;
        c.tether.linear_density_kg_m = 0.01;
        c.solver.end_time_s = 1.5;
        c.solver.method = method;
        let g = c.environment.gravity_m_s2;
        let sim = Simulation::new(&c).unwrap();
        let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
        let x0 = run.positions_m()[c.tether.beads + 1][0];
        run.step_to(c.solver.end_time_s).unwrap();
        let n = c.tether.beads + 1;
        let travel = x0 - run.positions_m()[n][0];
        let speed = run.velocities_m_s()[n][0].abs();
        let want = v0 * v0 / (2.0 * MU * g);
        eprintln!("{method:?}: slid {travel} m, v²/(2μg) = {want} m, final speed {speed} m/s");
        assert!(speed < 1e-4, "{method:?}: still sliding at {speed} m/s");
        assert!(
            (travel - want).abs() < 1e-4 * want,
            "{method:?}: slid {travel} m, v²/(2μg) = {want} m"
        );
    }
}

#[test]
fn val_dragging_a_line_on_the_ground_needs_mu_w_l() {
    let v = 0.5;
    let mut c = on_ground([-1.0, 0.0, 0.0]);
    c.lead.motion = EndMotion::PrescribedVelocity {
        velocity_m_s: [v, 0.0, 0.0],
    };
    c.initial.lead_velocity_m_s = [v, 0.0, 0.0];
    c.initial.follower_velocity_m_s = None;
    c.follower.mass_kg = 0.05;
    c.tether.linear_density_kg_m = 0.1;
    c.solver.end_time_s = 4.0;
    let g = c.environment.gravity_m_s2;
    let sim = Simulation::new(&c).unwrap();
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    run.step_to(c.solver.end_time_s).unwrap();
    let t = run.tensions_n()[0];
    let want = MU * g * (c.tether.linear_density_kg_m * c.tether.length_m + c.follower.mass_kg);
    eprintln!("lead tension {t} N, μ g (ρ L + M) = {want} N");
    assert!(
        (t - want).abs() < 1e-4 * want,
        "lead tension {t} N, μ g (ρ L + M) = {want} N"
    );
    // Every node behind the (prescribed) lead still on the ground, sunk
    // about g/ω², and sliding with it.
    let (x, u) = (run.positions_m(), run.velocities_m_s());
    for (i, (p, u)) in x.iter().zip(&u).enumerate().skip(1) {
        assert!(p[2] < 0.0 && p[2] > -1e-4, "node {i} at z = {} m", p[2]);
        assert!((u[0] - v).abs() < 1e-3, "node {i} at {} m/s", u[0]);
    }
    // Lifted, the line leaves the ground.
    let mut up = c.clone();
    up.lead.motion = EndMotion::PrescribedVelocity {
        velocity_m_s: [0.0, 0.0, 2.0],
    };
    up.initial.lead_velocity_m_s = [0.0, 0.0, 2.0];
    up.solver.end_time_s = 10.0;
    let sim = Simulation::new(&up).unwrap();
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    run.step_to(up.solver.end_time_s).unwrap();
    let z: Vec<f64> = run.positions_m().iter().map(|p| p[2]).collect();
    assert!(z.iter().all(|&z| z > 1.0), "heights after lifting: {z:?}");
}
