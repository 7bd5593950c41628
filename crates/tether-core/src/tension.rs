//! The tension law of a tether element: a tension-only Voigt element.
//!
//! ```text
//! T = max(0, k (d − l) + c (d' − l'))   when d > l,     T = 0 when d <= l
//! ```
//!
//! with `k = EA / l_eff` and `c` from the damping model (see
//! [`crate::config::Damping`]). A line cannot push, so a slack element carries
//! nothing, and the damping term is not allowed to make a stretched element
//! push either (the clamp at zero; the seeds leave this open and this is the
//! physically sound reading).

/// Tension, N, of a Voigt element with stiffness `k_n_m` (N/m) and damping
/// `c_n_s_m` (N·s/m), unstretched length `rest_m` and its rate `rest_rate_m_s`,
/// current length `length_m` and its rate `length_rate_m_s`.
///
/// ```
/// use tether_core::tension::voigt_tension;
/// assert_eq!(voigt_tension(100.0, 0.0, 1.0, 0.0, 1.5, 0.0), 50.0);
/// assert_eq!(voigt_tension(100.0, 0.0, 1.0, 0.0, 0.9, 0.0), 0.0); // slack
/// assert_eq!(voigt_tension(100.0, 1e3, 1.0, 0.0, 1.01, -1.0), 0.0); // no push
/// ```
#[inline]
pub fn voigt_tension(
    k_n_m: f64,
    c_n_s_m: f64,
    rest_m: f64,
    rest_rate_m_s: f64,
    length_m: f64,
    length_rate_m_s: f64,
) -> f64 {
    let stretch = length_m - rest_m;
    if stretch <= 0.0 {
        return 0.0;
    }
    let t = k_n_m * stretch + c_n_s_m * (length_rate_m_s - rest_rate_m_s);
    t.max(0.0)
}
