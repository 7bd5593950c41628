//! Validation of the rigid end bodies (issue 16) against independent
//! references: the conservation laws of a torque-free body, the stability
//! of spin about the principal axes, the polhode period of Euler's
//! equations (Jacobi elliptic functions), the compound pendulum, the
//! weathercock oscillation and its damping, and the point-mass limit.
//!
//! The closed-form numbers marked "scripts/rigid_body_reference.py" were
//! printed by that script (scipy.special.ellipk, numpy), run as
//! `python3 scripts/rigid_body_reference.py`.

use std::f64::consts::PI;

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{BodyAeroConfig, Damping, Deployment, EndMotion, RigidBodyConfig};
use tether_core::integrator::MethodKind;
use tether_core::output::RotationSample;
use tether_core::{Simulation, SystemConfig};

/// A short fully deployed line in vacuum without ground, the lead at
/// `(0, 0, 1000)` m at rest; the follower rigid with `rigid`.
fn system(rigid: RigidBodyConfig, gravity: f64, end_time_s: f64) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.gravity_m_s2 = gravity;
    c.environment.ground = false;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([0.0, 0.0, -1.0]),
    };
    c.tether.beads = 2;
    c.tether.length_m = 1.0;
    c.initial.lead_position_m = [0.0, 0.0, 1000.0];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = None;
    c.follower.rigid = Some(rigid);
    c.solver.end_time_s = end_time_s;
    c.solver.rtol = 1e-9;
    c.solver.atol = 1e-9;
    c
}

fn rotations(c: &SystemConfig, rate_hz: f64) -> (Vec<f64>, Vec<RotationSample>) {
    let (_, rec) = Simulation::new(c).unwrap().run_recorded(rate_hz).unwrap();
    assert_eq!(rec.follower_rotation.len(), rec.time_s.len());
    (rec.time_s, rec.follower_rotation)
}

fn body_to_world(q: &[f64; 4], v: [f64; 3]) -> [f64; 3] {
    let r = tether_core::rigid::rotation(q);
    let w = r * nalgebra::Vector3::from(v);
    [w.x, w.y, w.z]
}

/// Times at which `x` crosses zero upwards (linear interpolation).
fn up_crossings(t: &[f64], x: &[f64]) -> Vec<f64> {
    (1..x.len())
        .filter(|&k| x[k - 1] < 0.0 && x[k] >= 0.0)
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * (-x[k - 1]) / (x[k] - x[k - 1]))
        .collect()
}

const I123: [f64; 3] = [1.0, 2.0, 3.0];

fn spinning(omega: [f64; 3]) -> RigidBodyConfig {
    RigidBodyConfig {
        angular_velocity_rad_s: omega,
        ..RigidBodyConfig::principal(I123)
    }
}

/// Torque-free (zero offset, so the line pulls through the centre of mass;
/// vacuum; gravity has no moment): the angular momentum in world axes and
/// the rotational energy stay constant.
#[test]
fn val_torque_free_body_conserves_angular_momentum_and_energy() {
    let c = system(spinning([0.4, 2.0, 1.0]), 9.80665, 10.0);
    let (_, rot) = rotations(&c, 50.0);
    let moment = |s: &RotationSample| {
        let w = s.angular_velocity_rad_s;
        body_to_world(
            &s.attitude,
            [I123[0] * w[0], I123[1] * w[1], I123[2] * w[2]],
        )
    };
    let energy = |s: &RotationSample| {
        let w = s.angular_velocity_rad_s;
        0.5 * (0..3).map(|k| I123[k] * w[k] * w[k]).sum::<f64>()
    };
    let (l0, e0) = (moment(&rot[0]), energy(&rot[0]));
    let l0n = l0.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut worst = (0.0f64, 0.0f64);
    for s in &rot {
        let l = moment(s);
        let dl = (0..3).map(|k| (l[k] - l0[k]).powi(2)).sum::<f64>().sqrt() / l0n;
        worst = (worst.0.max(dl), worst.1.max((energy(s) - e0).abs() / e0));
    }
    assert!(
        worst.0 < 1e-6 && worst.1 < 1e-6,
        "drift |ΔL|/L, |ΔE|/E = {worst:?}"
    );
}

/// Spin about the largest and the smallest principal axis is stable, about
/// the intermediate one unstable (the tennis-racket theorem): with 1 % of
/// the spin about the other axes, the spin axis stays within a few % of its
/// start about axes 1 and 3, and turns over about axis 2.
#[test]
fn val_spin_stable_about_extreme_axes_unstable_about_intermediate() {
    for (axis, stable) in [(0, true), (1, false), (2, true)] {
        let mut w = [0.03; 3];
        w[axis] = 3.0;
        let (_, rot) = rotations(&system(spinning(w), 0.0, 12.0), 50.0);
        let low = rot
            .iter()
            .map(|s| s.angular_velocity_rad_s[axis])
            .fold(f64::INFINITY, f64::min);
        if stable {
            assert!(low > 0.95 * 3.0, "axis {axis}: spin fell to {low} rad/s");
        } else {
            assert!(
                low < -0.9 * 3.0,
                "axis {axis}: spin did not turn over ({low} rad/s)"
            );
        }
    }
}

/// The polhode period: ω repeats after `4 K(k) / ω_p` (Landau & Lifshitz
/// §37). Reference numbers: scripts/rigid_body_reference.py,
/// I = (1, 2, 3) kg·m², ω₀ = (0.5, 0, 3) rad/s: T = 2.09926865343968 s;
/// ω₀ = (3, 0, 0.5) rad/s: T = 3.70693531870096 s.
#[test]
fn val_polhode_period_matches_elliptic_closed_form() {
    for (w0, reference_s) in [
        ([0.5, 0.0, 3.0], 2.09926865343968),
        ([3.0, 0.0, 0.5], 3.70693531870096),
    ] {
        let (t, rot) = rotations(&system(spinning(w0), 0.0, 4.2 * reference_s), 400.0);
        let wy: Vec<f64> = rot.iter().map(|s| s.angular_velocity_rad_s[1]).collect();
        // ω₂ ∝ −sn starts at 0 going down for ω₁ > 0, ω₃ > 0 … either
        // way, successive upward crossings are one period apart.
        let ups = up_crossings(&t, &wy);
        assert!(ups.len() >= 3, "{w0:?}: crossings {ups:?}");
        let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
        let err = (period - reference_s).abs() / reference_s;
        assert!(err < 1e-5, "{w0:?}: period {period} s vs {reference_s} s");
    }
}

/// A body of 10 kg, I = 0.4 kg·m², hung by its attachment point 0.5 m
/// above its centre of mass from a fixed anchor through a stiff line of
/// 1 cm: small swings against the compound pendulum
/// `2π √(I_pivot / (m g d))` = 1.5280357929855 s, and (closer) against the
/// slow mode of the same body on a massless 1 cm rod, 1.53937617806282 s
/// (scripts/rigid_body_reference.py). The line's force at the attachment
/// point is what turns the body.
#[test]
fn val_compound_pendulum_period() {
    let (m, icm, d) = (10.0, 0.4, 0.5);
    let mut rigid = RigidBodyConfig::principal([icm; 3]);
    rigid.attachment_m = [0.0, 0.0, d];
    rigid.attitude = RigidBodyConfig::from_yaw_pitch_roll(0.0, 0.0, 0.05);
    let mut c = system(rigid, 9.80665, 6.0);
    c.lead.motion = EndMotion::Fixed;
    c.follower.mass_kg = m;
    c.tether.length_m = 0.01;
    c.tether.beads = 1;
    c.tether.linear_density_kg_m = 1.0;
    c.tether.axial_stiffness_n = 1e3;
    c.tether.damping = Damping::Ratio { ratio: 0.3 };
    c.solver.rtol = 1e-8;
    c.solver.atol = 1e-8;
    for method in [MethodKind::Auto, MethodKind::Dopri5, MethodKind::Rosenbrock] {
        c.solver.method = method;
        let (t, rot) = rotations(&c, 200.0);
        let roll: Vec<f64> = rot.iter().map(|s| s.yaw_pitch_roll_rad[2]).collect();
        let ups = up_crossings(&t, &roll);
        assert!(ups.len() >= 3, "{method:?}: crossings {ups:?}");
        let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
        let rod = 1.53937617806282;
        let compound = 2.0 * PI * ((icm + m * d * d) / (m * 9.80665 * d)).sqrt();
        assert!((compound - 1.5280357929855).abs() < 1e-12);
        assert!(
            (period - rod).abs() / rod < 2e-3,
            "{method:?}: period {period} s vs two-mode {rod} s"
        );
        assert!(
            (period - compound).abs() / compound < 1e-2,
            "{method:?}: period {period} s vs compound pendulum {compound} s"
        );
    }
}

/// A statically stable body pinned at its centre of mass in a uniform
/// stream oscillates in pitch at `ω = √(−C_mα q̄ S d / I)` with damping
/// ratio `ζ = −C_mq q̄ S d² / (4 V I ω)` (the linearised pitch equation
/// `I θ̈ = C_mq q̄ S d (d/2V) θ̇ + C_mα q̄ S d θ`).
#[test]
fn val_weathercock_frequency_and_damping() {
    let (rho, v, s_ref, d, iyy) = (1.2, 50.0, 0.01, 0.1, 0.05);
    let (cm_alpha, cmq) = (-8.0, -200.0);
    let aero = BodyAeroConfig {
        reference_area_m2: s_ref,
        reference_length_m: d,
        reference_point_m: [0.0; 3],
        mach: vec![0.0],
        alpha_rad: vec![0.0, 0.3],
        ca: vec![0.3, 0.3],
        cn: vec![0.0, 3.0],
        cm: vec![0.0, cm_alpha * 0.3],
        cmq: vec![cmq],
        clp: vec![],
    };
    let rigid = RigidBodyConfig {
        aero: Some(aero),
        attitude: RigidBodyConfig::from_yaw_pitch_roll(0.0, 0.05, 0.0),
        ..RigidBodyConfig::principal([0.01, iyy, iyy])
    };
    let mut c = system(rigid, 0.0, 4.0);
    c.environment.atmosphere = Atmosphere::Constant {
        density_kg_m3: rho,
        speed_of_sound_m_s: 340.0,
    };
    c.environment.wind_m_s = [-v, 0.0, 0.0];
    c.lead.motion = EndMotion::Fixed;
    c.follower.motion = EndMotion::Fixed;
    let q = 0.5 * rho * v * v;
    let omega = (-cm_alpha * q * s_ref * d / iyy).sqrt();
    let zeta = -cmq * q * s_ref * d * d / (4.0 * v * iyy * omega);
    let (t, rot) = rotations(&c, 500.0);
    let pitch: Vec<f64> = rot.iter().map(|s| s.yaw_pitch_roll_rad[1]).collect();
    let alpha: Vec<f64> = rot.iter().map(|s| s.alpha_rad).collect();
    for (p, a) in pitch.iter().zip(&alpha) {
        assert!((p - a).abs() < 1e-12, "pitch {p} vs alpha {a}");
    }
    // Peaks: local maxima of θ.
    let peaks: Vec<(f64, f64)> = (1..pitch.len() - 1)
        .filter(|&k| pitch[k] > pitch[k - 1] && pitch[k] >= pitch[k + 1] && pitch[k] > 0.0)
        .map(|k| (t[k], pitch[k]))
        .collect();
    assert!(peaks.len() >= 3, "peaks {peaks:?}");
    let n = peaks.len() - 1;
    let td = (peaks[n].0 - peaks[0].0) / n as f64;
    let omega_d = 2.0 * PI / td;
    let expected_d = omega * (1.0 - zeta * zeta).sqrt();
    assert!(
        (omega_d - expected_d).abs() / expected_d < 2e-3,
        "ω_d {omega_d} vs {expected_d} rad/s (ω {omega}, ζ {zeta})"
    );
    let decrement = (peaks[0].1 / peaks[n].1).ln() / n as f64;
    let zeta_sim = decrement / (4.0 * PI * PI + decrement * decrement).sqrt();
    assert!(
        (zeta_sim - zeta).abs() / zeta < 2e-2,
        "ζ {zeta_sim} vs {zeta}"
    );
}

/// Zero offset, no aerodynamic tables and a spherical inertia: the rigid
/// follower is the point mass, bit for bit, over a whole run, with each
/// integrator. Its rotational states never change (no moment, `ω = 0`), so
/// their error is exactly 0, and the error norm (the squared errors of
/// every component over the number of translational ones, see
/// docs/model.md) and the initial step are those of the point-mass run:
/// the same steps, Jacobian updates, switches and samples. The reference
/// is the point-mass run itself (an independent code path: no rigid end).
#[test]
fn val_rigid_zero_offset_is_point_mass_bit_for_bit() {
    for method in [
        MethodKind::Dopri5,
        MethodKind::Rosenbrock,
        MethodKind::Rodas4p,
        MethodKind::Auto,
    ] {
        // The shipped nominal scenario (scenarios/frost1999/nominal.toml),
        // shortened to just past the snatch.
        let mut c = SystemConfig::frost1999_nominal();
        c.solver.end_time_s = 8.0;
        c.tether.beads = 20;
        c.solver.method = method;
        let (mut point, point_rec) = Simulation::new(&c).unwrap().run_recorded(20.0).unwrap();
        c.follower.rigid = Some(RigidBodyConfig::principal([0.2; 3]));
        let (mut rigid, mut rigid_rec) = Simulation::new(&c).unwrap().run_recorded(20.0).unwrap();
        assert!(point.steps_accepted > 50, "{method:?}: a real run");
        assert_eq!(point.steps_accepted, rigid.steps_accepted, "{method:?}");
        assert_eq!(point.steps_rejected, rigid.steps_rejected, "{method:?}");
        assert_eq!(point.rhs_evals, rigid.rhs_evals, "{method:?}");
        assert_eq!(point.integrator, rigid.integrator, "{method:?}");
        // The attitude stays the identity and the body at rest.
        let rot = std::mem::take(&mut rigid_rec.follower_rotation);
        assert_eq!(rot.len(), point_rec.time_s.len());
        for r in &rot {
            assert_eq!(r.attitude, [1.0, 0.0, 0.0, 0.0], "{method:?}");
            assert_eq!(r.angular_velocity_rad_s, [0.0; 3], "{method:?}");
        }
        // Every sample and step time, bit for bit (`{:?}` of an f64 is its
        // shortest round-trip form: equal strings are equal bits).
        assert_eq!(
            format!("{point_rec:?}"),
            format!("{rigid_rec:?}"),
            "{method:?}"
        );
        assert!(rigid.rigid_bodies.take().is_some());
        (point.wall_time_s, rigid.wall_time_s) = (0.0, 0.0);
        assert_eq!(format!("{point:?}"), format!("{rigid:?}"), "{method:?}");
    }
}
