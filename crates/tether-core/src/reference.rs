//! The reference trajectory: the lead body alone, without tether or reel,
//! released the same way. Its impact point is what the tethered lead's
//! deviation is measured from.

use nalgebra::Vector3;

use crate::drag_table::DragTable;
use crate::environment::EnvironmentModel;
use crate::error::SimError;
use crate::forces::projectile_drag::projectile_drag;
use crate::integrator::{Direction, Method, OdeSystem, StepOutcome, Stepper};

/// A single point-mass body under the field and its own drag.
#[derive(Debug, Clone)]
pub struct FreeBody<'a> {
    /// Environment.
    pub env: &'a EnvironmentModel,
    /// Drag table (scaled).
    pub drag: &'a DragTable,
    /// Reference area, m².
    pub area_m2: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Whether the ground stops it (an event at z = 0).
    pub ground: bool,
}

impl OdeSystem for FreeBody<'_> {
    fn dim(&self) -> usize {
        6
    }

    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) {
        let p = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let air = self.env.air(&p);
        let d = projectile_drag(
            self.drag,
            1.0,
            self.area_m2,
            air.density_kg_m3,
            air.speed_of_sound_m_s,
            &(v - self.env.wind_at(&p, t)),
        );
        let a = self.env.field_acceleration(&p, &v) + d / self.mass_kg;
        dydt[..3].copy_from_slice(v.as_slice());
        dydt[3..].copy_from_slice(a.as_slice());
    }

    fn max_events(&self) -> usize {
        1
    }

    fn n_events(&self) -> usize {
        usize::from(self.ground)
    }

    fn events(&mut self, _t: f64, y: &[f64], g: &mut [f64]) {
        if self.ground {
            g[0] = y[2];
        }
    }

    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Falling
    }
}

/// Integrates `body` from state `y0` at t = 0 until it reaches the ground or
/// `t_end_s`; returns the final time, s, and position, m, and whether it hit
/// the ground.
pub fn fly_to_ground<M>(
    body: &mut FreeBody<'_>,
    method: &M,
    y0: &[f64; 6],
    t_end_s: f64,
) -> Result<(f64, Vector3<f64>, bool), SimError>
where
    M: Method,
    M::Stepper: Into<Stepper>,
{
    let mut st = Stepper::new(method, body, 0.0, y0, t_end_s)?;
    loop {
        match st.step(body)? {
            StepOutcome::Accepted => {}
            StepOutcome::Finished => {
                let y = st.y();
                return Ok((st.t(), Vector3::new(y[0], y[1], y[2]), false));
            }
            StepOutcome::Event { t, .. } => {
                let y = st.y();
                return Ok((t, Vector3::new(y[0], y[1], 0.0), true));
            }
        }
    }
}
