//! Tension: the axial Voigt spring-damper of every element (the law is
//! [`voigt_tension`]), as the kernel the sweep uses for one element and its
//! Jacobian blocks.
//!
//! An element from node a to node b with unit vector u (a → b), length d and
//! length rate ḋ = u·(v_b − v_a) carries `T = max(0, k (d − l) + c (ḋ − l̇))`
//! when `d > l`, else 0; it pulls node a by `T u` and node b by `−T u`.
//!
//! **Strain limit.** The bead chain assumes small strain; a tension above the
//! axial stiffness EA (a strain above 100 %) means the run has left the
//! model. [`Tension::strain_limit`] reports the first such element; the run
//! loop stops every run there with `SimError::StrainLimit`.

use super::{ElementJacobian, ForceModel};
use crate::tension::voigt_tension;

/// The tension model: the tether's axial stiffness (stiffness and damping of
/// each element are derived per element by the model).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tension {
    /// Axial stiffness EA, N: also the strain limit (a tension above it
    /// stops the run).
    pub axial_stiffness_n: f64,
}

impl Tension {
    /// The first element (index into `tensions_n`, N) whose tension exceeds
    /// EA, with that tension.
    pub fn strain_limit(&self, tensions_n: &[f64]) -> Option<(usize, f64)> {
        let ea = self.axial_stiffness_n;
        tensions_n
            .iter()
            .enumerate()
            .find(|(_, &t)| t > ea)
            .map(|(e, &t)| (e, t))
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
        Some(element_jacobian(
            pa,
            va,
            pb,
            vb,
            k_n_m,
            c_n_s_m,
            rest_m,
            rest_rate_m_s,
        ))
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
    let dp = [pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]];
    let d = (dp[0] * dp[0] + dp[1] * dp[1] + dp[2] * dp[2]).sqrt();
    let (u, length_rate) = if d > 0.0 {
        let u = if DIVIDE {
            [dp[0] / d, dp[1] / d, dp[2] / d]
        } else {
            let inv = 1.0 / d;
            [dp[0] * inv, dp[1] * inv, dp[2] * inv]
        };
        let dv = [vb[0] - va[0], vb[1] - va[1], vb[2] - va[2]];
        (u, u[0] * dv[0] + u[1] * dv[1] + u[2] * dv[2])
    } else {
        ([0.0; 3], 0.0)
    };
    let t = voigt_tension(k, c, rest_m, rest_rate_m_s, d, length_rate);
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
    // ∂T/∂x_b = k u + c (Δv − (u·Δv) u) / d
    let dt_dx: [f64; 3] = std::array::from_fn(|j| k * u[j] + c * (dv[j] - rate * u[j]) / d);
    let mut jac = ElementJacobian::default();
    for i in 0..3 {
        for j in 0..3 {
            let p = if i == j { 1.0 } else { 0.0 } - u[i] * u[j];
            jac.stiffness_n_m[i][j] = u[i] * dt_dx[j] + e.ta * p / d;
            jac.damping_n_s_m[i][j] = c * u[i] * u[j];
        }
    }
    jac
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
        };
        assert_eq!(t.strain_limit(&[10.0, 100.0, 99.0]), None);
        assert_eq!(t.strain_limit(&[10.0, 150.0, 200.0]), Some((1, 150.0)));
    }
}
