//! A node hitting a quad's face (Note eqs. 20–22).

use nalgebra::Vector3;

/// The rebound velocity of eq. 22, `V_R = V_I − M̂ (V_I · M̂)(1 + RC)`, m/s:
/// the normal component of the impact velocity (relative to the quad, which
/// is fixed) reversed and scaled by the coefficient of restitution RC, the
/// tangential component kept.
///
/// ```
/// use nalgebra::Vector3;
/// use tether_core::contact::rebound_velocity;
/// let v = rebound_velocity(&Vector3::new(1.0, 0.0, -2.0), &Vector3::z(), 0.5);
/// assert_eq!(v, Vector3::new(1.0, 0.0, 1.0));
/// ```
#[inline]
pub fn rebound_velocity(
    v_impact_m_s: &Vector3<f64>,
    normal: &Vector3<f64>,
    restitution: f64,
) -> Vector3<f64> {
    v_impact_m_s - normal * (v_impact_m_s.dot(normal) * (1.0 + restitution))
}
