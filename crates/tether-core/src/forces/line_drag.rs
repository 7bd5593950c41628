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
