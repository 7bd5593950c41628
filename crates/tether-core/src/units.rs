//! Unit conversion factors to SI (exact by definition unless noted).
//!
//! Multiply a value in the named unit by the factor to get SI.

/// Standard gravity, m/s² (exact, CGPM 1901).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;
/// One international foot, m.
pub const FOOT_M: f64 = 0.3048;
/// One pound-force, N (= 0.45359237 kg × 9.80665 m/s²).
pub const POUND_FORCE_N: f64 = 4.448_221_615_260_5;
/// One slug, kg (= 1 lbf·s²/ft).
pub const SLUG_KG: f64 = POUND_FORCE_N / FOOT_M;
/// One pound-mass, kg.
pub const POUND_MASS_KG: f64 = 0.453_592_37;
/// Standard gravity in ft/s².
pub const STANDARD_GRAVITY_FT_S2: f64 = STANDARD_GRAVITY_M_S2 / FOOT_M;

/// Mass in kg of a body whose weight is `weight_lbf` at standard gravity.
///
/// ```
/// let m = tether_core::units::mass_from_weight_lbf(1.0);
/// assert!((m - 0.45359237).abs() < 1e-12);
/// ```
pub fn mass_from_weight_lbf(weight_lbf: f64) -> f64 {
    weight_lbf * POUND_FORCE_N / STANDARD_GRAVITY_M_S2
}
