//! Tension: the axial Voigt spring-damper of every element (the law is
//! [`voigt_tension`]), as the kernel the sweep uses for one element and its
//! Jacobian blocks.
//!
//! An element from node a to node b with unit vector u (a → b), length d and
//! length rate ḋ = u·(v_b − v_a) carries `T = max(0, k (d − l) + c (ḋ − l̇))`
//! when `d > l`, else 0; it pulls node a by `T u` and node b by `−T u`.
//!
//! That is the default linear law; `tether.law` may replace the elastic part
//! by a tabulated strain–tension curve or a viscoelastic element whose
//! stiffness and damping vary with strain ([`Law`], from
//! [`AxialLaw`]). The strain of an element is
//! `ε = k (d − l) / EA` (`= (d − l)/l` for an element of its full length),
//! and every law hands its local slopes `∂T/∂d`, `∂T/∂ḋ` to the Jacobian
//! ([`Law::evaluate`], [`element_jacobian_law`]), so the stiff integrator's
//! `W` follows the curve.
//!
//! **Strain limit.** The bead chain assumes small strain; a strain above
//! 100 % (for the linear law, a tension above the axial stiffness EA) means
//! the run has left the model. [`Tension::strain_limit`] reports the first
//! element whose tension exceeds the law's tension at 100 % strain
//! ([`Law::limit_n`]); the run loop stops every run there with
//! `SimError::StrainLimit`.

use super::{ElementJacobian, ForceModel};
use crate::config::AxialLaw;
use crate::tension::voigt_tension;

/// The axial law as the kernels evaluate it (derived once from
/// [`AxialLaw`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Law {
    /// `T = k (d − l) + c (ḋ − l̇)`: [`voigt_tension`].
    Linear,
    /// `T = T_tab(ε) + c (ḋ − l̇)`, piecewise linear, extended beyond the last
    /// point with the last segment's slope.
    Table {
        /// 1 / EA, 1/N (strain from `k (d − l)`).
        inv_ea: f64,
        /// Strains of the points, dimensionless.
        strain: Vec<f64>,
        /// Tensions of the points, N.
        tension_n: Vec<f64>,
        /// Slope dT/dε of segment i (points i, i + 1), N.
        slope_n: Vec<f64>,
    },
    /// `T = EA (ε + α ε²/2) + (1 + α ε) c (ḋ − l̇)`.
    Viscoelastic {
        /// 1 / EA, 1/N.
        inv_ea: f64,
        /// α, dimensionless.
        stiffening: f64,
    },
}

impl Law {
    /// The kernel form of `law` for axial stiffness `ea_n` (N).
    pub fn new(law: &AxialLaw, ea_n: f64) -> Law {
        match law {
            AxialLaw::Linear => Law::Linear,
            AxialLaw::Table { strain, tension_n } => Law::Table {
                inv_ea: 1.0 / ea_n,
                strain: strain.clone(),
                tension_n: tension_n.clone(),
                slope_n: strain
                    .windows(2)
                    .zip(tension_n.windows(2))
                    .map(|(e, t)| (t[1] - t[0]) / (e[1] - e[0]))
                    .collect(),
            },
            AxialLaw::Viscoelastic { stiffening } => Law::Viscoelastic {
                inv_ea: 1.0 / ea_n,
                stiffening: *stiffening,
            },
        }
    }

    /// Whether this is the linear law.
    #[inline(always)]
    pub fn is_linear(&self) -> bool {
        matches!(self, Law::Linear)
    }

    /// The static tension `T(ε)`, N, and its slope dT/dε, N, of the
    /// tabulated curve (`ε > 0`).
    #[inline]
    fn table(strain: &[f64], tension_n: &[f64], slope_n: &[f64], eps: f64) -> (f64, f64) {
        // Segment i holds strains in [strain[i], strain[i + 1]); past the
        // last point, the last segment goes on.
        let i = strain
            .partition_point(|&e| e <= eps)
            .saturating_sub(1)
            .min(slope_n.len() - 1);
        (tension_n[i] + slope_n[i] * (eps - strain[i]), slope_n[i])
    }

    /// Tension `T`, N, and its slopes `∂T/∂d`, N/m, and `∂T/∂ḋ`, N·s/m, of
    /// an element of stiffness `k_n_m` (N/m) and damping `c_n_s_m` (N·s/m)
    /// stretched by `stretch_m = d − l` (m) at `stretch_rate_m_s = ḋ − l̇`
    /// (m/s). Zero (all three) while slack or clamped at zero.
    #[inline]
    pub fn evaluate(
        &self,
        k_n_m: f64,
        c_n_s_m: f64,
        stretch_m: f64,
        stretch_rate_m_s: f64,
    ) -> (f64, f64, f64) {
        if stretch_m <= 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let (t, kt, ct) = match self {
            Law::Linear => (
                k_n_m * stretch_m + c_n_s_m * stretch_rate_m_s,
                k_n_m,
                c_n_s_m,
            ),
            Law::Table {
                inv_ea,
                strain,
                tension_n,
                slope_n,
            } => {
                let eps = k_n_m * stretch_m * inv_ea;
                let (ts, slope) = Self::table(strain, tension_n, slope_n, eps);
                (
                    ts + c_n_s_m * stretch_rate_m_s,
                    slope * k_n_m * inv_ea,
                    c_n_s_m,
                )
            }
            Law::Viscoelastic { inv_ea, stiffening } => {
                let eps = k_n_m * stretch_m * inv_ea;
                let g = 1.0 + stiffening * eps;
                (
                    k_n_m * stretch_m * (1.0 + 0.5 * stiffening * eps)
                        + g * c_n_s_m * stretch_rate_m_s,
                    k_n_m * g + stiffening * k_n_m * inv_ea * c_n_s_m * stretch_rate_m_s,
                    g * c_n_s_m,
                )
            }
        };
        if t > 0.0 {
            (t, kt, ct)
        } else {
            (0.0, 0.0, 0.0)
        }
    }

    /// Tension, N, as [`voigt_tension`] (same arguments) under this law.
    #[inline]
    pub fn tension(
        &self,
        k_n_m: f64,
        c_n_s_m: f64,
        rest_m: f64,
        rest_rate_m_s: f64,
        length_m: f64,
        length_rate_m_s: f64,
    ) -> f64 {
        match self {
            Law::Linear => voigt_tension(
                k_n_m,
                c_n_s_m,
                rest_m,
                rest_rate_m_s,
                length_m,
                length_rate_m_s,
            ),
            _ => {
                self.evaluate(
                    k_n_m,
                    c_n_s_m,
                    length_m - rest_m,
                    length_rate_m_s - rest_rate_m_s,
                )
                .0
            }
        }
    }

    /// The static tension at 100 % strain, N (`ea_n` for the linear law):
    /// the strain limit.
    pub fn limit_n(&self, ea_n: f64) -> f64 {
        match self {
            Law::Linear => ea_n,
            Law::Table {
                strain,
                tension_n,
                slope_n,
                ..
            } => Self::table(strain, tension_n, slope_n, 1.0).0,
            Law::Viscoelastic { stiffening, .. } => ea_n * (1.0 + 0.5 * stiffening),
        }
    }

    /// Upper bounds, relative to the linear law's `k` and `c`, of the
    /// tangent stiffness and damping up to 100 % strain (for the spectral
    /// radius bound of a taut chain): 1 and 1 for the linear law.
    pub fn taut_ratios(&self) -> (f64, f64) {
        match self {
            Law::Linear => (1.0, 1.0),
            Law::Table {
                inv_ea, slope_n, ..
            } => (slope_n.iter().fold(0.0f64, |m, s| m.max(*s)) * inv_ea, 1.0),
            Law::Viscoelastic { stiffening, .. } => {
                let g = (1.0 + stiffening).max(1.0);
                (g, g)
            }
        }
    }
}

/// The tension model: the tether's axial stiffness and law (stiffness and
/// damping of each element are derived per element by the model).
#[derive(Debug, Clone, PartialEq)]
pub struct Tension {
    /// Axial stiffness EA, N: the reference of the strain and of the
    /// damping ratio (and, for the linear law, the strain limit).
    pub axial_stiffness_n: f64,
    /// The axial law.
    pub law: Law,
}

impl Tension {
    /// The first element (index into `tensions_n`, N) whose tension exceeds
    /// the law's tension at 100 % strain ([`Law::limit_n`]), with that
    /// tension.
    pub fn strain_limit(&self, tensions_n: &[f64]) -> Option<(usize, f64)> {
        let limit = self.law.limit_n(self.axial_stiffness_n);
        tensions_n
            .iter()
            .enumerate()
            .find(|(_, &t)| t > limit)
            .map(|(e, &t)| (e, t))
    }

    /// The Jacobian blocks of a straight element under this law (as
    /// [`element_jacobian`], which it is for the linear law).
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn jacobian(
        &self,
        pa: &[f64; 3],
        va: &[f64; 3],
        pb: &[f64; 3],
        vb: &[f64; 3],
        k_n_m: f64,
        c_n_s_m: f64,
        rest_m: f64,
        rest_rate_m_s: f64,
    ) -> ElementJacobian {
        if self.law.is_linear() {
            element_jacobian(pa, va, pb, vb, k_n_m, c_n_s_m, rest_m, rest_rate_m_s)
        } else {
            element_jacobian_law(
                &self.law,
                pa,
                va,
                pb,
                vb,
                k_n_m,
                c_n_s_m,
                rest_m,
                rest_rate_m_s,
            )
        }
    }
}

impl ForceModel for Tension {
    fn name(&self) -> &'static str {
        "tension"
    }

    fn element_jacobian(
        &self,
        pa: &[f64; 3],
        va: &[f64; 3],
        pb: &[f64; 3],
        vb: &[f64; 3],
        k_n_m: f64,
        c_n_s_m: f64,
        rest_m: f64,
        rest_rate_m_s: f64,
    ) -> Option<ElementJacobian> {
        Some(self.jacobian(pa, va, pb, vb, k_n_m, c_n_s_m, rest_m, rest_rate_m_s))
    }
}

/// What one element hands to the forces on its two end nodes: the direction
/// and tension, N, with which it pulls each of them, and its rest length, m
/// (the line-drag area). A straight element pulls node a along `ua` = its
/// unit vector a → b and node b along `ub = −ua` with the same tension; an
/// element over edge contacts pulls each node towards its nearest contact
/// point with the tension of that piece. The zero value stands for "no
/// element" (the ends of the chain, a cut element).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementForce {
    /// Direction of the pull on node a (unit, or zero).
    pub ua: [f64; 3],
    /// Tension on node a, N.
    pub ta: f64,
    /// Direction of the pull on node b (unit, or zero).
    pub ub: [f64; 3],
    /// Tension on node b, N.
    pub tb: f64,
    /// Rest length, m.
    pub rest_m: f64,
    /// Further force on node a (the electrodynamic force's half), N.
    pub extra_a: [f64; 3],
    /// Further force on node b, N.
    pub extra_b: [f64; 3],
}

impl ElementForce {
    /// No element.
    pub const NONE: ElementForce = ElementForce {
        ua: [0.0; 3],
        ta: 0.0,
        ub: [0.0; 3],
        tb: 0.0,
        rest_m: 0.0,
        extra_a: [0.0; 3],
        extra_b: [0.0; 3],
    };

    /// The largest tension along the element, N.
    #[inline(always)]
    pub fn max_tension_n(&self) -> f64 {
        self.ta.max(self.tb)
    }
}

/// The unit vector `u` from node a to node b, their distance `d` (m) and
/// its rate `u·(v_b − v_a)` (m/s); `u = 0`, rate 0 for coincident nodes.
/// `DIVIDE` as in [`element`].
#[inline(always)]
fn axis<const DIVIDE: bool>(
    pa: &[f64; 3],
    va: &[f64; 3],
    pb: &[f64; 3],
    vb: &[f64; 3],
) -> ([f64; 3], f64, f64) {
    let dp = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
    let d = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]).sqrt();
    if d > 0.0 {
        let u = if DIVIDE {
            [dp[0] / d, dp[1] / d, dp[2] / d]
        } else {
            let inv = 1.0 / d;
            [dp[0] * inv, dp[1] * inv, dp[2] * inv]
        };
        let dv = [vb[0] - va[0], vb[1] - va[1], vb[2] - va[2]];
        (u, d, u[0] * dv[0] + u[1] * dv[1] + u[2] * dv[2])
    } else {
        ([0.0; 3], d, 0.0)
    }
}

/// The force of a straight element with tension `t` (N) along `u`.
#[inline(always)]
fn straight(u: [f64; 3], t: f64, rest_m: f64) -> ElementForce {
    ElementForce {
        ua: u,
        ta: t,
        ub: [-u[0], -u[1], -u[2]],
        tb: t,
        rest_m,
        extra_a: [0.0; 3],
        extra_b: [0.0; 3],
    }
}

/// One straight element from node a (position `pa`, m, velocity `va`, m/s)
/// to node b: its geometry (as
/// [`ElementGeometry::between`](crate::geometry::ElementGeometry::between))
/// and tension by [`voigt_tension`] with stiffness `k` (N/m), damping `c`
/// (N·s/m), rest length `rest_m` (m) and its rate `rest_rate_m_s` (m/s).
///
/// `DIVIDE` picks how the unit vector is formed: `dp / d` (as
/// `ElementGeometry::between`) or `dp · (1/d)` (one division per element:
/// the flat-Earth runs); the two differ in the last bit only.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn element<const DIVIDE: bool>(
    pa: &[f64; 3],
    va: &[f64; 3],
    pb: &[f64; 3],
    vb: &[f64; 3],
    k: f64,
    c: f64,
    rest_m: f64,
    rest_rate_m_s: f64,
) -> ElementForce {
    let (u, d, length_rate) = axis::<DIVIDE>(pa, va, pb, vb);
    let t = voigt_tension(k, c, rest_m, rest_rate_m_s, d, length_rate);
    straight(u, t, rest_m)
}

/// One straight element as [`element`] under a non-linear `law` (the
/// tension from [`Law::evaluate`]).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn element_law<const DIVIDE: bool>(
    law: &Law,
    pa: &[f64; 3],
    va: &[f64; 3],
    pb: &[f64; 3],
    vb: &[f64; 3],
    k: f64,
    c: f64,
    rest_m: f64,
    rest_rate_m_s: f64,
) -> ElementForce {
    let (u, d, length_rate) = axis::<DIVIDE>(pa, va, pb, vb);
    let t = law
        .evaluate(k, c, d - rest_m, length_rate - rest_rate_m_s)
        .0;
    straight(u, t, rest_m)
}

/// The Jacobian blocks of a straight element under `law` (arguments as
/// [`element`]): as [`element_jacobian`] with the law's local slopes
/// `k_t = ∂T/∂d` and `c_t = ∂T/∂ḋ` in place of `k` and `c`:
///
/// ```text
/// ∂F_a/∂x_b = u (k_t u + c_t P Δv / d)ᵀ + T P / d,     ∂F_a/∂v_b = c_t u uᵀ
/// ```
#[allow(clippy::too_many_arguments)]
pub fn element_jacobian_law(
    law: &Law,
    pa: &[f64; 3],
    va: &[f64; 3],
    pb: &[f64; 3],
    vb: &[f64; 3],
    k: f64,
    c: f64,
    rest_m: f64,
    rest_rate_m_s: f64,
) -> ElementJacobian {
    let dp: [f64; 3] = std::array::from_fn(|i| pb[i] - pa[i]);
    let d = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]).sqrt();
    if d <= 0.0 {
        return ElementJacobian::default();
    }
    let u: [f64; 3] = std::array::from_fn(|i| dp[i] / d);
    let dv: [f64; 3] = std::array::from_fn(|i| vb[i] - va[i]);
    let rate = u[0] * dv[0] + u[1] * dv[1] + u[2] * dv[2];
    let (t, kt, ct) = law.evaluate(k, c, d - rest_m, rate - rest_rate_m_s);
    if t <= 0.0 {
        return ElementJacobian::default();
    }
    blocks(&u, &dv, rate, d, t, kt, ct)
}

/// The blocks `∂F_a/∂x_b = u (k_t u + c_t P Δv / d)ᵀ + T P / d`,
/// `∂F_a/∂v_b = c_t u uᵀ` of a taut element (`P = I − u uᵀ`) with tension
/// `t` (N) and slopes `kt = ∂T/∂d` (N/m), `ct = ∂T/∂ḋ` (N·s/m).
fn blocks(
    u: &[f64; 3],
    dv: &[f64; 3],
    rate: f64,
    d: f64,
    t: f64,
    kt: f64,
    ct: f64,
) -> ElementJacobian {
    // ∂T/∂x_b = k_t u + c_t (Δv − (u·Δv) u) / d
    let dt_dx: [f64; 3] = std::array::from_fn(|j| kt * u[j] + ct * (dv[j] - rate * u[j]) / d);
    let mut jac = ElementJacobian::default();
    for i in 0..3 {
        for j in 0..3 {
            let p = if i == j { 1.0 } else { 0.0 } - u[i] * u[j];
            jac.stiffness_n_m[i][j] = u[i] * dt_dx[j] + t * p / d;
            jac.damping_n_s_m[i][j] = ct * u[i] * u[j];
        }
    }
    jac
}

/// The blocks of a slack straight element as it goes taut: those of
/// [`element_jacobian`] at zero tension with slopes `k` (N/m) and `c`
/// (N·s/m), `∂F_a/∂x_b = u (k u + c P Δv / d)ᵀ`, `∂F_a/∂v_b = c u uᵀ`
/// (zero for a zero-length element).
pub fn slack_element_jacobian(
    pa: &[f64; 3],
    va: &[f64; 3],
    pb: &[f64; 3],
    vb: &[f64; 3],
    k: f64,
    c: f64,
) -> ElementJacobian {
    let dp: [f64; 3] = std::array::from_fn(|i| pb[i] - pa[i]);
    let d = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]).sqrt();
    if d.is_nan() || d <= 0.0 {
        return ElementJacobian::default();
    }
    let u: [f64; 3] = std::array::from_fn(|i| dp[i] / d);
    let dv: [f64; 3] = std::array::from_fn(|i| vb[i] - va[i]);
    let rate = u[0] * dv[0] + u[1] * dv[1] + u[2] * dv[2];
    blocks(&u, &dv, rate, d, 0.0, k, c)
}

/// The Jacobian blocks of a straight element's spring-damper force (see
/// [`ElementJacobian`]; arguments as [`element`]). With `P = I − u uᵀ`:
///
/// ```text
/// ∂F_a/∂x_b = u (k u + c P Δv / d)ᵀ + T P / d,     ∂F_a/∂v_b = c u uᵀ
/// ```
///
/// and zero while the element is slack or its tension is clamped at zero.
#[allow(clippy::too_many_arguments)]
pub fn element_jacobian(
    pa: &[f64; 3],
    va: &[f64; 3],
    pb: &[f64; 3],
    vb: &[f64; 3],
    k: f64,
    c: f64,
    rest_m: f64,
    rest_rate_m_s: f64,
) -> ElementJacobian {
    let e = element::<true>(pa, va, pb, vb, k, c, rest_m, rest_rate_m_s);
    let dp: [f64; 3] = std::array::from_fn(|i| pb[i] - pa[i]);
    let d = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]).sqrt();
    if e.ta <= 0.0 || d <= 0.0 {
        return ElementJacobian::default();
    }
    let u = e.ua;
    let dv: [f64; 3] = std::array::from_fn(|i| vb[i] - va[i]);
    let rate = u[0] * dv[0] + u[1] * dv[1] + u[2] * dv[2];
    blocks(&u, &dv, rate, d, e.ta, k, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The force on node a as a function of node b's state.
    fn force_a(pb: &[f64; 3], vb: &[f64; 3]) -> [f64; 3] {
        let e = element::<true>(
            &[0.1, -0.2, 0.3],
            &[1.0, 0.5, -0.25],
            pb,
            vb,
            2.0e4,
            35.0,
            1.0,
            0.2,
        );
        std::array::from_fn(|i| e.ta * e.ua[i])
    }

    /// The analytic blocks against central finite differences of the
    /// kernel's force, for a stretched element moving obliquely.
    #[test]
    fn val_jacobian_matches_central_differences() {
        let pb = [1.2, 0.4, -0.1];
        let vb = [-0.3, 2.0, 0.7];
        let jac = Tension {
            axial_stiffness_n: 2.0e4,
            law: Law::Linear,
        }
        .element_jacobian(
            &[0.1, -0.2, 0.3],
            &[1.0, 0.5, -0.25],
            &pb,
            &vb,
            2.0e4,
            35.0,
            1.0,
            0.2,
        )
        .unwrap();
        let h = 1e-6;
        for j in 0..3 {
            let (mut xp, mut xm, mut vp, mut vm) = (pb, pb, vb, vb);
            xp[j] += h;
            xm[j] -= h;
            vp[j] += h;
            vm[j] -= h;
            let (fxp, fxm) = (force_a(&xp, &vb), force_a(&xm, &vb));
            let (fvp, fvm) = (force_a(&pb, &vp), force_a(&pb, &vm));
            for i in 0..3 {
                let kx = (fxp[i] - fxm[i]) / (2.0 * h);
                let cv = (fvp[i] - fvm[i]) / (2.0 * h);
                let tol = 1e-6 * (1.0 + kx.abs());
                assert!(
                    (jac.stiffness_n_m[i][j] - kx).abs() < tol,
                    "K[{i}][{j}] = {}, central difference {kx}",
                    jac.stiffness_n_m[i][j]
                );
                assert!(
                    (jac.damping_n_s_m[i][j] - cv).abs() < 1e-6 * (1.0 + cv.abs()),
                    "C[{i}][{j}] = {}, central difference {cv}",
                    jac.damping_n_s_m[i][j]
                );
            }
        }
    }

    /// A slack element has no stiffness at all.
    #[test]
    fn val_slack_element_has_a_zero_jacobian() {
        let jac = element_jacobian(
            &[0.0; 3],
            &[0.0; 3],
            &[0.5, 0.0, 0.0],
            &[1.0, 0.0, 0.0],
            1e4,
            10.0,
            1.0,
            0.0,
        );
        assert_eq!(jac, ElementJacobian::default());
    }

    /// The strain limit is the first element above EA.
    #[test]
    fn val_strain_limit_finds_the_first_element_above_ea() {
        let t = Tension {
            axial_stiffness_n: 100.0,
            law: Law::Linear,
        };
        assert_eq!(t.strain_limit(&[10.0, 100.0, 99.0]), None);
        assert_eq!(t.strain_limit(&[10.0, 150.0, 200.0]), Some((1, 150.0)));
    }
}
