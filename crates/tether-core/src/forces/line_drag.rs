//! Aerodynamic drag of the tether line (Frost 1999, eqs. 17–20).
//!
//! For each element and each of its two end nodes, the node's air velocity is
//! split into the part along the element and the part normal to it. Skin
//! friction acts along the line on the wetted area π d l, flat-plate drag
//! normal to it on the projected area d l; each end node takes half of the
//! element's area (the **choice** of the notes: half of each adjacent
//! element). The drag acts whether the element is taut or slack.
//!
//! ```text
//! D_sf = −½ ρ (π d l/2) C_sf |v∥| v∥,     D_fp = −½ ρ (d l/2) C_fp |v⊥| v⊥
//! ```

use nalgebra::Vector3;

use super::tension::ElementForce;
use super::ForceModel;

/// Line-drag coefficients of the tether.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineDrag {
    /// Line diameter d, m.
    pub diameter_m: f64,
    /// Skin-friction coefficient C_sf.
    pub skin_friction_cd: f64,
    /// Flat-plate coefficient C_fp.
    pub flat_plate_cd: f64,
}

impl LineDrag {
    /// Drag, N, on one end node of an element of unstretched length
    /// `element_length_m` along `unit`, the node moving at `v_air_m_s`
    /// relative to air of density `density_kg_m3`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use tether_core::forces::line_drag::LineDrag;
    /// let ld = LineDrag { diameter_m: 0.01, skin_friction_cd: 0.0, flat_plate_cd: 1.0 };
    /// // Broadside at 10 m/s: ½ ρ (d l/2) C_fp v² = ½·1·(0.01·2/2)·1·100 = 0.5 N
    /// let f = ld.on_node(1.0, 2.0, &Vector3::x(), &Vector3::new(0.0, 0.0, 10.0));
    /// assert!((f.z + 0.5).abs() < 1e-12);
    /// ```
    #[inline]
    pub fn on_node(
        &self,
        density_kg_m3: f64,
        element_length_m: f64,
        unit: &Vector3<f64>,
        v_air_m_s: &Vector3<f64>,
    ) -> Vector3<f64> {
        let along = unit.dot(v_air_m_s);
        let v_par = unit * along;
        let v_norm = v_air_m_s - v_par;
        let norm_speed = v_norm.norm();
        let q = -0.5 * density_kg_m3 * self.diameter_m * 0.5 * element_length_m;
        v_par * (q * std::f64::consts::PI * self.skin_friction_cd * along.abs())
            + v_norm * (q * self.flat_plate_cd * norm_speed)
    }
}

impl ForceModel for LineDrag {
    fn name(&self) -> &'static str {
        "line drag"
    }
}

/// The line-drag law of [`LineDrag::on_node`] with its constant factors
/// folded: the form the sweep uses. On a node moving at `w` relative to air
/// of density ρ, an element of rest length `l` pulling it along `u` acts
/// with `a = u·w` (the speed along it) and `|w⊥| = √(|w|² − a²)` (across
/// it):
///
/// ```text
/// D = A_fp w + a (A_sf − A_fp) u,   A_sf = ρ l sf |a|,   A_fp = ρ l fp |w⊥|
/// ```
///
/// with `sf = −¼ π d C_sf` and `fp = −¼ d C_fp` (half the element's area on
/// each node): `D_sf + D_fp` of `on_node` regrouped, `a u` being the
/// parallel part of `w` and `w − a u` the normal part. The result does not
/// depend on the sign of `u`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineDragCoefficients {
    /// `sf = −¼ π d C_sf`, m.
    pub sf: f64,
    /// `fp = −¼ d C_fp`, m.
    pub fp: f64,
}

impl LineDragCoefficients {
    /// The folded constants of `d`.
    pub fn new(d: &LineDrag) -> Self {
        LineDragCoefficients {
            sf: -0.25 * d.diameter_m * std::f64::consts::PI * d.skin_friction_cd,
            fp: -0.25 * d.diameter_m * d.flat_plate_cd,
        }
    }

    /// `(A_fp, a (A_sf − A_fp))`, kg/s, of an element of rest length `rest_m`
    /// pulling a node along `u`, the node moving at `w` (`w2 = |w|²`)
    /// relative to air of density `rho`.
    #[inline(always)]
    pub fn factors(
        &self,
        rho: f64,
        w: &[f64; 3],
        w2: f64,
        u: &[f64; 3],
        rest_m: f64,
    ) -> (f64, f64) {
        let along = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
        let normal_speed = (w2 - along * along).max(0.0).sqrt();
        let rl = rho * rest_m;
        let a_sf = rl * self.sf * along.abs();
        let a_fp = rl * self.fp * normal_speed;
        (a_fp, along * (a_sf - a_fp))
    }

    /// Tension and line drag on a node moving at `w` relative to air of
    /// density `rho` between element `prev` (which ends at it) and `next`
    /// (which starts at it), N:
    ///
    /// ```text
    /// F = T_b,prev u_b,prev + T_a,next u_a,next + D(prev) + D(next)
    ///   = (A_fp,prev + A_fp,next) w + (g_prev + T_b,prev) u_b,prev + (g_next + T_a,next) u_a,next
    /// ```
    #[inline(always)]
    pub fn with_tension(
        &self,
        rho: f64,
        w: &[f64; 3],
        prev: &ElementForce,
        next: &ElementForce,
    ) -> [f64; 3] {
        let w2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
        let (up, un) = (&prev.ub, &next.ua);
        let (fp_prev, g_prev) = self.factors(rho, w, w2, up, prev.rest_m);
        let (fp_next, g_next) = self.factors(rho, w, w2, un, next.rest_m);
        let a = fp_prev + fp_next;
        let (cp, cn) = (g_prev + prev.tb, g_next + next.ta);
        std::array::from_fn(|j| a * w[j] + cp * up[j] + cn * un[j])
    }
}
