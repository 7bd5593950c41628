//! Element geometry: the one place where an element's direction, length and
//! length rate are computed from its two end nodes.
//!
//! Everything that acts along an element (tension, line drag) reads an
//! [`ElementGeometry`]; a contact model can redirect an element's tension by
//! replacing its geometry with the two legs through the contact point.

use nalgebra::Vector3;

/// Direction, stretched length and length rate of one tether element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementGeometry {
    /// Unit vector from the element's first node to its second (zero when the
    /// nodes coincide).
    pub unit: Vector3<f64>,
    /// Current (stretched) length d, m.
    pub length_m: f64,
    /// Rate of change of the length, d', m/s.
    pub length_rate_m_s: f64,
}

impl ElementGeometry {
    /// Geometry of the element from node `a` (position `pa`, m, velocity
    /// `va`, m/s) to node `b`.
    ///
    /// ```
    /// use nalgebra::Vector3;
    /// use tether_core::geometry::ElementGeometry;
    /// let g = ElementGeometry::between(
    ///     &Vector3::zeros(), &Vector3::zeros(),
    ///     &Vector3::new(3.0, 4.0, 0.0), &Vector3::new(1.0, 0.0, 0.0));
    /// assert_eq!(g.length_m, 5.0);
    /// assert!((g.length_rate_m_s - 0.6).abs() < 1e-15);
    /// ```
    #[inline]
    pub fn between(
        pa: &Vector3<f64>,
        va: &Vector3<f64>,
        pb: &Vector3<f64>,
        vb: &Vector3<f64>,
    ) -> Self {
        let dp = pb - pa;
        let d = dp.norm();
        if d > 0.0 {
            let unit = dp / d;
            ElementGeometry {
                unit,
                length_m: d,
                length_rate_m_s: unit.dot(&(vb - va)),
            }
        } else {
            ElementGeometry {
                unit: Vector3::zeros(),
                length_m: 0.0,
                length_rate_m_s: 0.0,
            }
        }
    }
}
