//! The output samples of rigid end bodies (attitude, rates, angles of
//! attack, aerodynamic moment) from the state vector: here in `model`,
//! which knows the state layout, so that `crate::rigid` (the body's own
//! mechanics) does not depend on the model.

use nalgebra::Vector3;

use crate::rigid::{unit, yaw_pitch_roll};

/// The rotation sample of end node `i` (0 or n) at state `y` and time
/// `t_s` (s; the wind may vary with time), or `None`
/// for a point mass.
pub fn rotation_sample(
    p: &super::Params,
    i: usize,
    y: &[f64],
    t_s: f64,
) -> Option<crate::output::RotationSample> {
    use crate::forces::body_aero::{alpha_beta, total_angle_of_attack};
    let rb = p.rigid_end(i)?;
    let a = rb.attitude(y);
    let q = unit(&a.q);
    let q = [q.w, q.i, q.j, q.k];
    let pi = super::pos(y, i);
    let pc = pi - rb.offset_world(&a);
    let v_air_w = rb.centre_velocity(&a, &super::vel(y, i)) - p.env.wind_at(&pc, t_s);
    let v_air_b = a.r.transpose() * v_air_w;
    let (alpha, beta) = if v_air_b.norm() > 0.0 {
        alpha_beta(&v_air_b)
    } else {
        (0.0, 0.0)
    };
    let moment = match (&rb.aero, p.has_air) {
        (Some(aero), true) => {
            let air = p.env.air(&pc);
            aero.loads(
                air.density_kg_m3,
                air.speed_of_sound_m_s,
                &v_air_b,
                &a.omega_b,
            )
            .moment_n_m
        }
        _ => Vector3::zeros(),
    };
    Some(crate::output::RotationSample {
        attitude: q,
        yaw_pitch_roll_rad: yaw_pitch_roll(&q),
        angular_velocity_rad_s: [a.omega_b.x, a.omega_b.y, a.omega_b.z],
        centre_of_mass_m: [pc.x, pc.y, pc.z],
        alpha_rad: alpha,
        beta_rad: beta,
        total_alpha_rad: total_angle_of_attack(&v_air_b),
        aero_moment_n_m: [moment.x, moment.y, moment.z],
    })
}

/// Sets the impact attitudes of the rigid ends that `landed` (lead,
/// follower) in `s` from the final state `y` (an end's attitude is frozen
/// once it is down).
pub(crate) fn impact_attitudes(
    s: &mut crate::summary::Summary,
    p: &super::Params,
    y: &[f64],
    t_s: f64,
    landed: [bool; 2],
) {
    let Some(rb) = s.rigid_bodies.as_mut() else {
        return;
    };
    for (k, slot) in [&mut rb.lead, &mut rb.follower].into_iter().enumerate() {
        let node = if k == 0 { 0 } else { p.chain.elements };
        if let (true, Some(slot), Some(r)) =
            (landed[k], slot.as_mut(), rotation_sample(p, node, y, t_s))
        {
            slot.impact_attitude = Some(r.attitude);
            slot.impact_yaw_pitch_roll_rad = Some(r.yaw_pitch_roll_rad);
        }
    }
}
