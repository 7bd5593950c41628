//! A rigid end body with six degrees of freedom (the `[lead.rigid]` and
//! `[follower.rigid]` tables of a scenario).
//!
//! # Axes and attitude
//! Body axes: x_b along the body's nose, y_b to its left, z_b up (at the
//! identity attitude they coincide with the world's x forward, y to the
//! side, z up). The attitude is the unit quaternion `q = (w, x, y, z)` that
//! turns body vectors into world vectors, `v_w = q v_b q*`; it can be given
//! instead as yaw ψ, pitch θ, roll φ (rad):
//! `R = R_z(ψ) R_y(−θ) R_x(φ)`, so that ψ turns the nose from x towards y
//! about the world's z, θ > 0 raises the nose, and φ rolls about x_b
//! ([`RigidBodyConfig::from_yaw_pitch_roll`]).
//!
//! # The node is the attachment point
//! The end node of the chain is the line's attachment point `r` (body
//! axes, from the centre of mass); the centre of mass is at `x − R r`. The
//! initial position and velocity of the end (`[release]`, the end's
//! `velocity`) are the attachment point's.

use serde::{Deserialize, Serialize};

use super::{finite_vec, positive, Vec3};
use crate::error::ConfigError;

/// Rigid-body properties of an end body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RigidBodyConfig {
    /// Inertia tensor about the centre of mass in body axes, kg·m²
    /// (symmetric, positive definite; principal moments give a diagonal).
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// The line's attachment point in body axes from the centre of mass, m
    /// (default 0).
    pub attachment_m: Vec3,
    /// Initial attitude, the unit quaternion `(w, x, y, z)` body → world
    /// (default identity; normalised when the run starts).
    pub attitude: [f64; 4],
    /// Initial angular velocity in body axes, rad/s (default 0).
    pub angular_velocity_rad_s: Vec3,
    /// Aerodynamics in body axes; `None`: the body's drag table acts at the
    /// centre of mass against its air-relative velocity, with no moment.
    pub aero: Option<BodyAeroConfig>,
}

impl RigidBodyConfig {
    /// A body with principal moments `inertia_kg_m2` (kg·m²) about its body
    /// axes, zero offset, identity attitude, at rest, without aerodynamics.
    pub fn principal(inertia_kg_m2: Vec3) -> Self {
        let [a, b, c] = inertia_kg_m2;
        RigidBodyConfig {
            inertia_kg_m2: [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]],
            attachment_m: [0.0; 3],
            attitude: [1.0, 0.0, 0.0, 0.0],
            angular_velocity_rad_s: [0.0; 3],
            aero: None,
        }
    }

    /// The attitude quaternion `(w, x, y, z)` of yaw ψ, pitch θ and roll φ,
    /// rad, in the convention of the module docs.
    ///
    /// ```
    /// use tether_core::config::RigidBodyConfig;
    /// // Pitch up 90°: the nose (x_b) points up the world's z.
    /// let q = RigidBodyConfig::from_yaw_pitch_roll(0.0, std::f64::consts::FRAC_PI_2, 0.0);
    /// let r = tether_core::rigid::rotation(&q);
    /// assert!((r[(2, 0)] - 1.0).abs() < 1e-12);
    /// ```
    pub fn from_yaw_pitch_roll(yaw_rad: f64, pitch_rad: f64, roll_rad: f64) -> [f64; 4] {
        use nalgebra::{UnitQuaternion, Vector3};
        let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), -pitch_rad)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), roll_rad);
        [q.w, q.i, q.j, q.k]
    }

    pub(crate) fn validate(&self, key: &str) -> Result<(), ConfigError> {
        let i = &self.inertia_kg_m2;
        for (r, row) in i.iter().enumerate() {
            finite_vec(&format!("{key}.inertia[{r}]"), row, "kg m^2")?;
        }
        for r in 0..3 {
            for c in 0..r {
                let scale = i[r][c].abs().max(i[c][r].abs());
                if (i[r][c] - i[c][r]).abs() > 1e-12 * scale {
                    return Err(ConfigError::new(
                        format!("{key}.inertia"),
                        format!("{i:?} kg m^2"),
                        "a symmetric inertia tensor",
                    ));
                }
            }
        }
        let m = nalgebra::Matrix3::from_fn(|r, c| i[r][c]);
        let eig = m.symmetric_eigen().eigenvalues;
        let (lo, hi) = (eig.min(), eig.max());
        if !(lo > 0.0 && hi.is_finite()) {
            return Err(ConfigError::new(
                format!("{key}.inertia"),
                format!("{i:?} kg m^2 (principal moments {:?})", eig.as_slice()),
                "a positive definite inertia tensor (principal moments > 0)",
            ));
        }
        // The principal moments of a real body satisfy the triangle
        // inequality I_a <= I_b + I_c.
        let sum: f64 = eig.iter().sum();
        if eig.iter().any(|&e| e > (sum - e) * (1.0 + 1e-9)) {
            return Err(ConfigError::new(
                format!("{key}.inertia"),
                format!("principal moments {:?} kg m^2", eig.as_slice()),
                "principal moments that satisfy I_a <= I_b + I_c (a physical body)",
            ));
        }
        finite_vec(&format!("{key}.attachment"), &self.attachment_m, "m")?;
        finite_vec(
            &format!("{key}.angular_velocity"),
            &self.angular_velocity_rad_s,
            "rad/s",
        )?;
        let q = &self.attitude;
        let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
        if !(norm.is_finite() && norm > 1e-6) {
            return Err(ConfigError::new(
                format!("{key}.attitude"),
                format!("{q:?}"),
                "a non-zero quaternion (w, x, y, z)",
            ));
        }
        if let Some(a) = &self.aero {
            a.validate(&format!("{key}.aero"))?;
        }
        Ok(())
    }
}

/// Aerodynamic coefficients of a rigid body in body axes (Missile-DATCOM
/// style), tabulated against Mach number and total angle of attack.
///
/// With `q̄ = ½ ρ V²`, `S` the reference area and `d` the reference
/// length: axial force `−C_A q̄ S` along x_b, normal force `C_N q̄ S`
/// across x_b against the crossflow, pitching moment `C_m q̄ S d` about the
/// reference point in the plane of the total angle of attack (> 0 raises
/// it), pitch damping `(C_mq + C_mα̇) q̄ S d (d / 2V) ω_⊥` and roll damping
/// `C_lp q̄ S d (d / 2V) ω_x` (see `docs/model.md`).
///
/// Tables: `ca`, `cn`, `cm` hold `mach.len() × alpha.len()` values, Mach
/// major (row `i` is Mach `mach[i]`), bilinear between the points and held
/// at the ends; `cmq` and `clp` hold one value per Mach, linear between.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BodyAeroConfig {
    /// Reference area S, m² (> 0).
    pub reference_area_m2: f64,
    /// Reference length d (diameter), m (> 0).
    pub reference_length_m: f64,
    /// The moment reference point in body axes from the centre of mass, m
    /// (default 0: moments about the centre of mass).
    pub reference_point_m: Vec3,
    /// Mach numbers of the table rows (increasing, at least one).
    pub mach: Vec<f64>,
    /// Total angles of attack of the table columns, rad (increasing, in
    /// [0, π], at least one).
    pub alpha_rad: Vec<f64>,
    /// Axial-force coefficient C_A (Mach major).
    pub ca: Vec<f64>,
    /// Normal-force coefficient C_N (Mach major).
    pub cn: Vec<f64>,
    /// Pitching-moment coefficient C_m about the reference point (Mach
    /// major; < 0 at α > 0 for a statically stable body).
    pub cm: Vec<f64>,
    /// Pitch-damping sum C_mq + C_mα̇ per Mach, per rad (< 0 damps).
    pub cmq: Vec<f64>,
    /// Roll-damping derivative C_lp per Mach, per rad (empty: none).
    pub clp: Vec<f64>,
}

fn increasing(key: &str, v: &[f64], unit: &str) -> Result<(), ConfigError> {
    if v.is_empty() {
        return Err(ConfigError::new(key, "[]", "at least one value"));
    }
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(ConfigError::new(
                format!("{key}[{i}]"),
                format!("{x} {unit}"),
                "a finite number",
            ));
        }
        if i > 0 && *x <= v[i - 1] {
            return Err(ConfigError::new(
                format!("{key}[{i}]"),
                format!("{x} {unit}"),
                format!("a value > the one before ({} {unit})", v[i - 1]),
            ));
        }
    }
    Ok(())
}

fn finite_len(key: &str, v: &[f64], len: usize, what: &str) -> Result<(), ConfigError> {
    if v.len() != len {
        return Err(ConfigError::new(
            key,
            format!("{} values", v.len()),
            format!("{len} values ({what})"),
        ));
    }
    for (i, x) in v.iter().enumerate() {
        if !x.is_finite() {
            return Err(ConfigError::new(
                format!("{key}[{i}]"),
                x,
                "a finite number",
            ));
        }
    }
    Ok(())
}

impl BodyAeroConfig {
    fn validate(&self, key: &str) -> Result<(), ConfigError> {
        positive(&format!("{key}.area"), self.reference_area_m2, "m^2")?;
        positive(&format!("{key}.length"), self.reference_length_m, "m")?;
        finite_vec(
            &format!("{key}.reference_point"),
            &self.reference_point_m,
            "m",
        )?;
        increasing(&format!("{key}.mach"), &self.mach, "")?;
        if self.mach[0] < 0.0 {
            return Err(ConfigError::new(
                format!("{key}.mach[0]"),
                self.mach[0],
                "a Mach number >= 0",
            ));
        }
        increasing(&format!("{key}.alpha"), &self.alpha_rad, "rad")?;
        let (a0, a1) = (self.alpha_rad[0], *self.alpha_rad.last().unwrap_or(&0.0));
        if a0 < 0.0 || a1 > std::f64::consts::PI + 1e-9 {
            return Err(ConfigError::new(
                format!("{key}.alpha"),
                format!("[{a0}, {a1}] rad"),
                "total angles of attack in [0, 180] deg",
            ));
        }
        let grid = self.mach.len() * self.alpha_rad.len();
        let what = format!(
            "{} Mach rows x {} angles, Mach major",
            self.mach.len(),
            self.alpha_rad.len()
        );
        finite_len(&format!("{key}.ca"), &self.ca, grid, &what)?;
        finite_len(&format!("{key}.cn"), &self.cn, grid, &what)?;
        finite_len(&format!("{key}.cm"), &self.cm, grid, &what)?;
        finite_len(
            &format!("{key}.cmq"),
            &self.cmq,
            self.mach.len(),
            "one per Mach",
        )?;
        if !self.clp.is_empty() {
            finite_len(
                &format!("{key}.clp"),
                &self.clp,
                self.mach.len(),
                "one per Mach",
            )?;
        }
        Ok(())
    }
}
