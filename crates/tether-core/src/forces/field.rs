//! The field: the acceleration every mass feels whatever its other forces —
//! uniform gravity on a flat Earth, or in the orbital Hill /
//! Clohessy–Wiltshire frame the gravity-gradient, centrifugal and Coriolis
//! terms linearised about the station (see
//! [`EnvironmentModel`](crate::environment::EnvironmentModel)).
//!
//! ```text
//! flat Earth: a = (0, 0, −g)          Hill: a = (−2n ż, −n² y, 3n² z + 2n ẋ)
//! ```
//!
//! A uniform field lets the sweep give a free bead its acceleration
//! `F/m + g` as soon as its two elements are done; a field that depends on
//! the node's state is added to each node's force as `m a(x, v)`.

use nalgebra::Vector3;

use super::ForceModel;

/// The field acceleration of the frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Field {
    /// The same acceleration everywhere (flat-Earth gravity), m/s².
    Uniform {
        /// Acceleration, m/s².
        acceleration_m_s2: [f64; 3],
    },
    /// The Hill frame of a circular orbit of mean motion n, rad/s.
    Hill {
        /// Mean motion n, rad/s.
        mean_motion_rad_s: f64,
    },
}

impl Field {
    /// Acceleration, m/s², of any mass at position `p_m` moving at `v_m_s`.
    #[inline]
    pub fn acceleration(&self, p_m: &Vector3<f64>, v_m_s: &Vector3<f64>) -> Vector3<f64> {
        match *self {
            Field::Uniform { acceleration_m_s2 } => Vector3::from(acceleration_m_s2),
            Field::Hill {
                mean_motion_rad_s: n,
            } => Vector3::new(
                -2.0 * n * v_m_s.z,
                -n * n * p_m.y,
                3.0 * n * n * p_m.z + 2.0 * n * v_m_s.x,
            ),
        }
    }

    /// The acceleration, m/s², where it is the same everywhere.
    #[inline]
    pub fn uniform(&self) -> Option<[f64; 3]> {
        match *self {
            Field::Uniform { acceleration_m_s2 } => Some(acceleration_m_s2),
            Field::Hill { .. } => None,
        }
    }
}

impl ForceModel for Field {
    fn name(&self) -> &'static str {
        match self {
            Field::Uniform { .. } => "gravity",
            Field::Hill { .. } => "Hill-frame field",
        }
    }
}
