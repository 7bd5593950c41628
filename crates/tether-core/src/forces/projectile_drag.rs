//! Body drag: the drag of an end body, `D = −½ ρ S C_d(M) |v| v`, with `v`
//! the air-relative velocity and `M = |v| / a` the Mach number.

use nalgebra::Vector3;

use super::ForceModel;
use crate::drag_table::DragTable;

/// Drag force, N, on a body of reference area `area_m2` and drag table
/// `table` scaled by `ratio`, moving at `v_air_m_s` relative to air of density
/// `density_kg_m3` and speed of sound `sound_m_s`.
///
/// ```
/// use nalgebra::Vector3;
/// use tether_core::{drag_table::DragTable, forces::projectile_drag::projectile_drag};
/// let t = DragTable::new(vec![0.0], vec![0.5]).unwrap();
/// let d = projectile_drag(&t, 2.0, 1.0, 1.2, 340.0, &Vector3::new(10.0, 0.0, 0.0));
/// assert!((d.x + 0.5 * 1.2 * 1.0 * 1.0 * 100.0).abs() < 1e-12); // 0.5*2 = Cd 1
/// ```
#[inline]
pub fn projectile_drag(
    table: &DragTable,
    ratio: f64,
    area_m2: f64,
    density_kg_m3: f64,
    sound_m_s: f64,
    v_air_m_s: &Vector3<f64>,
) -> Vector3<f64> {
    let speed = v_air_m_s.norm();
    if speed == 0.0 || density_kg_m3 == 0.0 {
        return Vector3::zeros();
    }
    let cd = ratio * table.cd(speed / sound_m_s);
    v_air_m_s * (-0.5 * density_kg_m3 * area_m2 * cd * speed)
}

/// The body-drag model: the drag of the lead (node 0) and of the follower
/// (node n), each with its drag table (already scaled by its drag ratio) and
/// reference area.
#[derive(Debug, Clone)]
pub struct BodyDrag {
    /// Lead: drag table and reference area, m².
    pub lead: (DragTable, f64),
    /// Follower: drag table and reference area, m².
    pub follower: (DragTable, f64),
}

impl BodyDrag {
    /// Drag, N, on the lead (`follower` false) or the follower moving at
    /// `v_air_m_s` relative to air of density `density_kg_m3` and speed of
    /// sound `sound_m_s`.
    #[inline]
    pub fn on_end(
        &self,
        follower: bool,
        density_kg_m3: f64,
        sound_m_s: f64,
        v_air_m_s: &Vector3<f64>,
    ) -> Vector3<f64> {
        let (table, area) = if follower {
            (&self.follower.0, self.follower.1)
        } else {
            (&self.lead.0, self.lead.1)
        };
        projectile_drag(table, 1.0, area, density_kg_m3, sound_m_s, v_air_m_s)
    }
}

impl ForceModel for BodyDrag {
    fn name(&self) -> &'static str {
        "body drag"
    }
}
