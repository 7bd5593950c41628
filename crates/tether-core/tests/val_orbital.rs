//! Validation of the orbital (Hill / Clohessy–Wiltshire) frame against the
//! closed-form Clohessy–Wiltshire solution for a free body.
//!
//! Frame: x along-track, y cross-track, z radial (see `config::Frame`). In the
//! classical notation (x_s radial, y_s along-track, z_s cross-track) the
//! solution is (Clohessy & Wiltshire 1960; Vallado, *Fundamentals of
//! Astrodynamics*, §6.8):
//!
//! ```text
//! x_s = (4 − 3 cos nt) x0 + sin(nt)/n ẋ0 + 2/n (1 − cos nt) ẏ0
//! y_s = 6 (sin nt − nt) x0 + y0 − 2/n (1 − cos nt) ẋ0 + (4 sin nt − 3nt)/n ẏ0
//! z_s = z0 cos nt + ż0/n sin nt
//! ```

use nalgebra::Vector3;
use tether_core::atmosphere::Atmosphere;
use tether_core::config::Frame;
use tether_core::drag_table::DragTable;
use tether_core::environment::EnvironmentModel;
use tether_core::integrator::Dopri5;
use tether_core::reference::{fly_to_ground, FreeBody};
use tether_core::{Simulation, SystemConfig};

const N: f64 = 1.1e-3; // rad/s, about a 400 km orbit

/// CW position in this project's axes (x along, y cross, z radial) at `t`
/// from position `p` and velocity `v` in the same axes.
fn cw(p: [f64; 3], v: [f64; 3], t: f64) -> [f64; 3] {
    let (x0, y0, z0) = (p[2], p[0], p[1]); // radial, along, cross
    let (vx, vy, vz) = (v[2], v[0], v[1]);
    let (s, c) = ((N * t).sin(), (N * t).cos());
    let xs = (4.0 - 3.0 * c) * x0 + s / N * vx + 2.0 / N * (1.0 - c) * vy;
    let ys =
        6.0 * (s - N * t) * x0 + y0 - 2.0 / N * (1.0 - c) * vx + (4.0 * s - 3.0 * N * t) / N * vy;
    let zs = z0 * c + vz / N * s;
    [ys, zs, xs]
}

fn config() -> tether_core::config::Environment {
    let mut c = SystemConfig::frost1999_nominal().environment;
    c.frame = Frame::Orbital {
        mean_motion_rad_s: N,
    };
    c.atmosphere = Atmosphere::Vacuum;
    c.ground = false;
    c
}

#[test]
fn val_free_body_follows_clohessy_wiltshire() {
    let env = EnvironmentModel::from_config(&config());
    let drag = DragTable::new(vec![0.0], vec![0.0]).unwrap();
    let mut body = FreeBody {
        env: &env,
        drag: &drag,
        area_m2: 0.0,
        mass_kg: 10.0,
        ground: false,
    };
    let p0 = [10.0, -5.0, 20.0];
    let v0 = [0.1, 0.02, -0.05];
    let method = Dopri5::new(1e-12, 1e-12).unwrap();
    // A quarter orbit and a full orbit.
    for t_end in [
        0.25 * 2.0 * std::f64::consts::PI / N,
        2.0 * std::f64::consts::PI / N,
    ] {
        let y0 = [p0[0], p0[1], p0[2], v0[0], v0[1], v0[2]];
        let (t, p, landed) = fly_to_ground(&mut body, &method, &y0, t_end).unwrap();
        assert!(!landed);
        assert_eq!(t, t_end);
        let want = Vector3::from(cw(p0, v0, t_end));
        let err = (p - want).norm();
        // Position scale ~ 10³ m after an orbit (the along-track drift); a
        // wrong sign of any term moves it by hundreds of metres.
        assert!(
            err < 1e-6,
            "t = {t_end} s: |error| = {err} m (got {p:?}, want {want:?})"
        );
    }
}

#[test]
fn val_joined_system_follows_clohessy_wiltshire() {
    // Before separation everything moves as one body: with separation after
    // the end, the lead is a free body in the Hill frame.
    let mut c = SystemConfig::frost1999_nominal();
    c.environment = config();
    c.tether.beads = 3;
    c.initial.lead_position_m = [0.0, 3.0, -15.0];
    c.initial.lead_velocity_m_s = [0.05, 0.0, 0.01];
    c.initial.separation_time_s = 1e6;
    c.solver.end_time_s = 3000.0;
    c.solver.rtol = 1e-11;
    c.solver.atol = 1e-11;
    let sim = Simulation::new(&c).unwrap();
    let (_, rec) = sim.run_recorded(0.01).unwrap();
    let last = rec.lead.last().unwrap().position_m;
    let t = *rec.time_s.last().unwrap();
    assert_eq!(t, 3000.0);
    let want = cw(c.initial.lead_position_m, c.initial.lead_velocity_m_s, t);
    let err = (Vector3::from(last) - Vector3::from(want)).norm();
    assert!(
        err < 1e-6,
        "|error| = {err} m (got {last:?}, want {want:?})"
    );
}

#[test]
fn orbital_frame_refuses_ground_and_us1976() {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.frame = Frame::Orbital {
        mean_motion_rad_s: N,
    };
    let e = Simulation::new(&c).unwrap_err();
    assert_eq!(e.key, "environment.atmosphere");
    c.environment.atmosphere = Atmosphere::Vacuum;
    let e = Simulation::new(&c).unwrap_err();
    assert_eq!(e.key, "environment.ground");
    c.environment.ground = false;
    c.environment.frame = Frame::Orbital {
        mean_motion_rad_s: -1.0,
    };
    assert_eq!(
        Simulation::new(&c).unwrap_err().key,
        "environment.mean_motion"
    );
}
