//! Two documented contracts of a run's start (docs/model.md "Initial
//! velocities", `deployment` module docs; docs/scenario.md `atmosphere` and
//! `release.altitude`):
//! - all-out and fully deployed nodes start with the velocity interpolated
//!   linearly in arc length between the lead's and the follower's;
//! - with the U.S. Standard Atmosphere 1976 a run must be released within
//!   [-5 km, 86 km], the range `tether atmosphere` accepts.

use tether_core::atmosphere::Atmosphere;
use tether_core::config::Deployment;
use tether_core::{Simulation, SystemConfig};

/// Velocity of node i in the state vector (six numbers per node:
/// position, velocity).
fn velocity(y: &[f64], i: usize) -> [f64; 3] {
    [y[6 * i + 3], y[6 * i + 4], y[6 * i + 5]]
}

#[test]
fn initial_node_velocities_are_interpolated_in_arc_length() {
    for deployment in [
        Deployment::AllOut {
            initial_line_out_m: 50.0,
            direction: None,
        },
        Deployment::FullyDeployed { direction: None },
    ] {
        let mut c = SystemConfig::frost1999_nominal();
        c.tether.beads = 4;
        c.deployment = deployment.clone();
        let v0 = c.initial.lead_velocity_m_s;
        let vf = [v0[0] - 30.0, 2.0, -5.0];
        c.initial.follower_velocity_m_s = Some(vf);
        let sim = Simulation::new(&c).unwrap();
        let y = sim.initial_state();
        let chain = &sim.params().chain;
        let l = c.tether.length_m;
        for i in 0..=chain.elements {
            let f = chain.arc_length_to_node_m(i) / l;
            let v = velocity(&y, i);
            for k in 0..3 {
                let expect = v0[k] + (vf[k] - v0[k]) * f;
                assert!(
                    (v[k] - expect).abs() < 1e-12,
                    "{deployment:?} node {i} axis {k}: {} vs {expect}",
                    v[k]
                );
            }
        }
    }
}

#[test]
fn us1976_release_altitude_must_be_in_the_standard_range() {
    let at = |z: f64, atmosphere: Atmosphere| {
        let mut c = SystemConfig::frost1999_nominal();
        c.tether.beads = 4;
        c.environment.ground = false;
        c.environment.atmosphere = atmosphere;
        c.initial.lead_position_m[2] = z;
        Simulation::new(&c).map(|_| ())
    };
    for z in [-5000.0, 0.0, 86_000.0] {
        at(z, Atmosphere::Us1976).unwrap_or_else(|e| panic!("{z}: {e}"));
    }
    for z in [-5000.5, -6000.0, 86_000.5, 120_000.0] {
        let e = at(z, Atmosphere::Us1976).expect_err("outside the standard");
        let text = e.to_string();
        assert!(text.contains("release.altitude"), "{text}");
        assert!(text.contains("-5000 m, 86000 m"), "{text}");
    }
    // Other atmospheres have no such range.
    at(-6000.0, Atmosphere::Vacuum).unwrap();
}
