//! Aerodynamics of a rigid end body in body axes: axial and normal force,
//! pitching moment, pitch and roll damping from tables in Mach number and
//! total angle of attack ([`BodyAeroConfig`]).
//!
//! With `v = (u, v, w)` the body's velocity relative to the air in body
//! axes (x_b nose, y_b left, z_b up), `V = |v|`, `q̄ = ½ ρ V²`:
//! - total angle of attack `α_t = acos(u / V)` ∈ [0, π]; crossflow unit
//!   vector `c = (0, v, w) / √(v² + w²)`;
//! - axial force `−C_A q̄ S x_b`, normal force `−C_N q̄ S c` (lift-like: a
//!   body pitched up, whose crossflow points down, is pushed up);
//! - pitching moment `C_m q̄ S d e` about the reference point, with
//!   `e = x_b × (−c)` the axis that turns the nose away from the velocity
//!   (C_m > 0 raises α_t), moved to the centre of mass by adding
//!   `r_ref × F`;
//! - pitch damping `(C_mq + C_mα̇) q̄ S d (d / 2V) (0, ω_y, ω_z)` and roll
//!   damping `C_lp q̄ S d (d / 2V) (ω_x, 0, 0)`.
//!
//! Interpolation: bilinear in (Mach, α_t) between the table points, each
//! coordinate held at the first and last point beyond the table; the
//! damping derivatives linear in Mach, held beyond. At `V = 0` or `ρ = 0`
//! everything is zero; at `α_t = 0` the crossflow direction is undefined
//! and the normal force and pitching moment act along no axis (both are
//! zero for a table with C_N(0) = C_m(0) = 0, as an axisymmetric body's).

use nalgebra::Vector3;

use super::ForceModel;
use crate::config::BodyAeroConfig;

/// The body-axis aerodynamics of one rigid body.
#[derive(Debug, Clone)]
pub struct BodyAero {
    /// The coefficients.
    pub config: BodyAeroConfig,
}

/// Aerodynamic force and moment on a rigid body, body axes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AeroLoads {
    /// Force, N (acting through the centre of mass with `moment_n_m`).
    pub force_n: Vector3<f64>,
    /// Moment about the centre of mass, N·m.
    pub moment_n_m: Vector3<f64>,
}

/// Index and weight of `x` in increasing `grid` (held at the ends).
#[inline]
fn bracket(grid: &[f64], x: f64) -> (usize, f64) {
    let n = grid.len();
    if n == 1 || x <= grid[0] {
        return (0, 0.0);
    }
    if x >= grid[n - 1] {
        return (n - 2, 1.0);
    }
    let k = grid.partition_point(|g| *g <= x).clamp(1, n - 1) - 1;
    (k, (x - grid[k]) / (grid[k + 1] - grid[k]))
}

impl BodyAero {
    /// Bilinear value of table `t` (Mach major) at Mach `mach`, total angle
    /// of attack `alpha_rad` (rad).
    #[inline]
    fn lookup2(&self, t: &[f64], mach: f64, alpha_rad: f64) -> f64 {
        let c = &self.config;
        let na = c.alpha_rad.len();
        let (i, wm) = bracket(&c.mach, mach);
        let (j, wa) = bracket(&c.alpha_rad, alpha_rad);
        let at = |i: usize, j: usize| t[i * na + j];
        let i1 = (i + 1).min(c.mach.len() - 1);
        let j1 = (j + 1).min(na - 1);
        let lo = at(i, j) * (1.0 - wa) + at(i, j1) * wa;
        let hi = at(i1, j) * (1.0 - wa) + at(i1, j1) * wa;
        lo * (1.0 - wm) + hi * wm
    }

    /// Linear value of per-Mach table `t` at Mach `mach`.
    #[inline]
    fn lookup1(&self, t: &[f64], mach: f64) -> f64 {
        let (i, w) = bracket(&self.config.mach, mach);
        let i1 = (i + 1).min(t.len() - 1);
        t[i] * (1.0 - w) + t[i1] * w
    }

    /// C_A, C_N and C_m at Mach `mach` and total angle of attack
    /// `alpha_rad` (rad).
    pub fn coefficients(&self, mach: f64, alpha_rad: f64) -> [f64; 3] {
        let c = &self.config;
        [
            self.lookup2(&c.ca, mach, alpha_rad),
            self.lookup2(&c.cn, mach, alpha_rad),
            self.lookup2(&c.cm, mach, alpha_rad),
        ]
    }

    /// Loads, body axes, on a body moving at `v_air_b` (m/s, body axes)
    /// relative to air of density `density_kg_m3` and speed of sound
    /// `sound_m_s`, turning at `omega_b` (rad/s, body axes).
    pub fn loads(
        &self,
        density_kg_m3: f64,
        sound_m_s: f64,
        v_air_b: &Vector3<f64>,
        omega_b: &Vector3<f64>,
    ) -> AeroLoads {
        let speed = v_air_b.norm();
        if speed == 0.0 || density_kg_m3 == 0.0 {
            return AeroLoads::default();
        }
        let c = &self.config;
        let qs = 0.5 * density_kg_m3 * speed * speed * c.reference_area_m2;
        let d = c.reference_length_m;
        let mach = speed / sound_m_s;
        let alpha = total_angle_of_attack(v_air_b);
        let [ca, cn, cm] = self.coefficients(mach, alpha);
        let cross = (v_air_b.y * v_air_b.y + v_air_b.z * v_air_b.z).sqrt();
        let (cdir, axis) = if cross > 0.0 {
            let cdir = Vector3::new(0.0, v_air_b.y, v_air_b.z) / cross;
            // e = x_b × (−c) = (0, c_z, −c_y).
            (cdir, Vector3::new(0.0, cdir.z, -cdir.y))
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let force = Vector3::new(-ca * qs, 0.0, 0.0) - cdir * (cn * qs);
        let mut moment = axis * (cm * qs * d) + c.reference_point_m_vec().cross(&force);
        let rate = qs * d * d / (2.0 * speed);
        let cmq = self.lookup1(&c.cmq, mach);
        moment += Vector3::new(0.0, omega_b.y, omega_b.z) * (cmq * rate);
        if !c.clp.is_empty() {
            moment.x += self.lookup1(&c.clp, mach) * rate * omega_b.x;
        }
        AeroLoads {
            force_n: force,
            moment_n_m: moment,
        }
    }
}

impl BodyAeroConfig {
    /// The moment reference point as a vector, m, body axes.
    fn reference_point_m_vec(&self) -> Vector3<f64> {
        Vector3::from(self.reference_point_m)
    }
}

/// Total angle of attack, rad ∈ [0, π], of a body moving at `v_air_b`
/// (body axes) relative to the air: the angle between x_b and the velocity
/// (0 at rest).
///
/// ```
/// use nalgebra::Vector3;
/// use tether_core::forces::body_aero::total_angle_of_attack;
/// let a = total_angle_of_attack(&Vector3::new(1.0, 0.0, -1.0));
/// assert!((a - std::f64::consts::FRAC_PI_4).abs() < 1e-15);
/// ```
pub fn total_angle_of_attack(v_air_b: &Vector3<f64>) -> f64 {
    let cross = (v_air_b.y * v_air_b.y + v_air_b.z * v_air_b.z).sqrt();
    cross.atan2(v_air_b.x)
}

/// Angle of attack α = atan2(−w, u) and sideslip β = atan2(−v, √(u² + w²)),
/// rad, of a body moving at `v_air_b = (u, v, w)` (body axes: x_b nose,
/// y_b left, z_b up) relative to the air: α > 0 when the velocity is below
/// the nose (nose up), β > 0 when it is to the body's right.
pub fn alpha_beta(v_air_b: &Vector3<f64>) -> (f64, f64) {
    let (u, v, w) = (v_air_b.x, v_air_b.y, v_air_b.z);
    ((-w).atan2(u), (-v).atan2((u * u + w * w).sqrt()))
}

impl ForceModel for BodyAero {
    fn name(&self) -> &'static str {
        "body aerodynamics"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn aero() -> BodyAero {
        BodyAero {
            config: BodyAeroConfig {
                reference_area_m2: 0.1,
                reference_length_m: 0.3,
                reference_point_m: [0.0; 3],
                mach: vec![0.0, 1.0],
                alpha_rad: vec![0.0, 0.2],
                ca: vec![0.3, 0.3, 0.5, 0.5],
                cn: vec![0.0, 2.0, 0.0, 4.0],
                cm: vec![0.0, -1.0, 0.0, -2.0],
                cmq: vec![-10.0, -20.0],
                clp: vec![],
            },
        }
    }

    /// The documented contract: bilinear inside, held outside.
    #[test]
    fn val_bilinear_interpolation_held_at_the_ends() {
        let a = aero();
        let [ca, cn, cm] = a.coefficients(0.5, 0.1);
        assert!((ca - 0.4).abs() < 1e-15);
        assert!((cn - 1.5).abs() < 1e-15);
        assert!((cm + 0.75).abs() < 1e-15);
        assert_eq!(a.coefficients(3.0, 1.0), [0.5, 4.0, -2.0]);
        assert_eq!(a.coefficients(-1.0, 0.0), [0.3, 0.0, 0.0]);
    }

    /// Signs: a body pitched up (velocity below the nose) gets an upward
    /// normal force and, statically stable, a nose-down moment.
    #[test]
    fn val_pitched_up_body_is_lifted_and_pitched_down() {
        let a = aero();
        let v = Vector3::new(100.0, 0.0, -10.0);
        let l = a.loads(1.2, 340.0, &v, &Vector3::zeros());
        assert!(l.force_n.x < 0.0 && l.force_n.z > 0.0 && l.force_n.y == 0.0);
        // Nose down = rotation about +y_b (left axis) takes x_b to −z_b.
        assert!(l.moment_n_m.y > 0.0);
        let (alpha, beta) = alpha_beta(&v);
        assert!((alpha - (10.0f64 / 100.0).atan()).abs() < 1e-15 && beta == 0.0);
    }
}
