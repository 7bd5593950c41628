//! The electrodynamic force on a current-carrying line: `F = I ℓ × B` on
//! every straight piece ℓ (from its lead-side end to its follower-side end)
//! of the line, half to each end of the piece. On an element over edge
//! contacts the halves at the contact points go to the structure.

use nalgebra::Vector3;

use super::ForceModel;

/// The electrodynamic model: current and field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Electrodynamic {
    /// Current I, A, flowing from the lead towards the follower.
    pub current_a: f64,
    /// Magnetic field B, T.
    pub field_t: Vector3<f64>,
}

impl Electrodynamic {
    /// The half force, N, on each end of the piece from `a_m` to `b_m`:
    /// `½ I (b − a) × B`.
    #[inline]
    pub fn half_on_piece(&self, a_m: &Vector3<f64>, b_m: &Vector3<f64>) -> Vector3<f64> {
        (b_m - a_m).cross(&self.field_t) * (0.5 * self.current_a)
    }
}

impl ForceModel for Electrodynamic {
    fn name(&self) -> &'static str {
        "electrodynamic"
    }
}
