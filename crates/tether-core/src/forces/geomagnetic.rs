//! The magnetic field the electrodynamic tether moves through, and the
//! velocity of each piece of line relative to the ambient plasma: a uniform
//! field given in the simulation frame, or a tilted dipole (the Earth's
//! field to first order) evaluated at each point's inertial position along
//! the station's circular orbit.
//!
//! # Frames (the dipole)
//! - **ECI**: inertial, z along the Earth's rotation axis, x towards the
//!   Greenwich meridian at t = 0 (so longitudes at t = 0 are right
//!   ascensions).
//! - **ECEF**: Earth-fixed, equal to ECI at t = 0, turning at
//!   `earth_rotation_rad_s` about z.
//! - **Hill** (the simulation frame in orbit): origin the station on a
//!   circular orbit of radius r₀ and mean motion n, x along-track (Ŝ), y
//!   along the orbit normal (Ŵ), z radial up (R̂); it turns at n about y.
//!   With inclination i, ascending node Ω (ECI longitude of the ascending
//!   node at t = 0) and argument of latitude u = u₀ + n t:
//!
//! ```text
//! R̂ = ( cosΩ cos u − sinΩ sin u cos i,  sinΩ cos u + cosΩ sin u cos i,  sin u sin i)
//! Ŝ = (−cosΩ sin u − sinΩ cos u cos i, −sinΩ sin u + cosΩ cos u cos i,  cos u sin i)
//! Ŵ = ( sinΩ sin i,                    −cosΩ sin i,                      cos i)
//! ```
//!
//! A point at Hill position p moving at v (Hill-frame velocity) is at
//! `r = Q (p + r₀ ẑ)` and moves at `v_I = Q (v + n ŷ × (p + r₀ ẑ))`, Q the
//! matrix of columns (Ŝ, Ŵ, R̂). The plasma co-rotates with the Earth
//! (default: `v_plasma = ω_E ẑ × r`) or is at rest in ECI. The field and
//! the relative velocity `v_I − v_plasma` are turned back into Hill axes
//! (`Qᵀ`), where the Lorentz force acts.
//!
//! # The dipole
//! `B(r) = μ₀/(4π r³) [3 (m·r̂) r̂ − m]`, m the dipole moment, fixed in
//! ECEF: `m = −|m| (sin θ cos λ, sin θ sin λ, cos θ)` with θ the tilt of
//! the axis from the rotation axis and λ the longitude of the boreal
//! geomagnetic pole (the moment points to the southern hemisphere). The
//! defaults are IGRF-13's dipole terms for epoch 2020.0 (Alken et al.
//! 2021, *Earth, Planets and Space* 73:49; g₁⁰ = −29404.8 nT,
//! g₁¹ = −1450.9 nT, h₁¹ = 4652.5 nT at a = 6371.2 km): |m| = 4π a³ B₀/μ₀
//! = 7.708e22 A·m² with B₀ = √(g₁⁰² + g₁¹² + h₁¹²) = 29805.9 nT, θ =
//! acos(−g₁⁰/B₀) = 9.41°, λ = atan2(−h₁¹, −g₁¹) = −72.68° (the pole at
//! 80.59° N, 72.68° W).
//!
//! # Uniform field
//! B is given in the simulation frame, and the plasma moves at a given
//! constant velocity in it (default at rest): in orbit set the plasma's
//! velocity to minus the orbital speed relative to the co-rotating
//! plasma, e.g. `[−7.2e3, 0, 0]` m/s; the frame's own rotation (n ŷ × p,
//! about 1 m/s per km from the station) is then left out.

use nalgebra::{Matrix3, Vector3};

/// μ₀ / 4π, T·m/A (exact in the pre-2019 SI; 1 + 5.5e-10 in today's).
pub const MU0_OVER_4PI: f64 = 1e-7;
/// The Earth's gravitational parameter GM, m³/s² (WGS 84).
pub const EARTH_MU_M3_S2: f64 = 3.986004418e14;
/// IGRF-13 (epoch 2020.0) dipole coefficient g₁⁰, nT.
pub const IGRF13_G10_NT: f64 = -29404.8;
/// IGRF-13 (epoch 2020.0) dipole coefficient g₁¹, nT.
pub const IGRF13_G11_NT: f64 = -1450.9;
/// IGRF-13 (epoch 2020.0) dipole coefficient h₁¹, nT.
pub const IGRF13_H11_NT: f64 = 4652.5;
/// IGRF's reference radius a, m.
pub const IGRF_REFERENCE_RADIUS_M: f64 = 6_371_200.0;
pub use crate::config::space::{
    DEFAULT_DIPOLE_LONGITUDE_DEG, DEFAULT_DIPOLE_MOMENT_A_M2, DEFAULT_DIPOLE_TILT_DEG,
    EARTH_ROTATION_RAD_S,
};

/// The dipole's moment, tilt and orientation, and the station's orbit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DipoleOrbit {
    /// Dipole moment |m|, A·m².
    pub moment_a_m2: f64,
    /// Tilt θ of the dipole axis from the Earth's rotation axis, rad.
    pub tilt_rad: f64,
    /// Longitude λ of the boreal geomagnetic pole, rad east of Greenwich.
    pub pole_longitude_rad: f64,
    /// Earth's rotation rate ω_E, rad/s.
    pub earth_rotation_rad_s: f64,
    /// Orbit radius r₀, m.
    pub radius_m: f64,
    /// Mean motion n, rad/s.
    pub mean_motion_rad_s: f64,
    /// Inclination i, rad.
    pub inclination_rad: f64,
    /// Longitude (ECI right ascension) of the ascending node at t = 0, rad.
    pub ascending_node_rad: f64,
    /// Argument of latitude u₀ at t = 0, rad.
    pub argument_of_latitude_rad: f64,
    /// The plasma co-rotates with the Earth (else it is at rest in ECI).
    pub corotating_plasma: bool,
}

/// The magnetic field and the plasma's motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MagneticField {
    /// A uniform field and a plasma moving uniformly, in the simulation
    /// frame.
    Uniform {
        /// B, T.
        field_t: Vector3<f64>,
        /// The plasma's velocity, m/s.
        plasma_velocity_m_s: Vector3<f64>,
    },
    /// The tilted dipole along the orbit.
    Dipole(DipoleOrbit),
}

/// The field at one time: turns a Hill-frame point into its field and its
/// velocity relative to the plasma (both in simulation axes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FieldNow {
    /// The uniform field.
    Uniform {
        /// B, T.
        field_t: Vector3<f64>,
        /// The plasma's velocity, m/s.
        plasma_velocity_m_s: Vector3<f64>,
    },
    /// The dipole at this time.
    Dipole {
        /// Hill axes in ECI (columns Ŝ, Ŵ, R̂).
        q: Matrix3<f64>,
        /// The dipole moment in ECI, A·m².
        moment_a_m2: Vector3<f64>,
        /// Orbit radius, m.
        radius_m: f64,
        /// Mean motion, rad/s.
        mean_motion_rad_s: f64,
        /// The plasma's angular velocity in ECI (0 or ω_E ẑ), rad/s.
        plasma_omega_rad_s: Vector3<f64>,
    },
}

/// The dipole field `μ₀/(4π r³) [3 (m·r̂) r̂ − m]`, T, of moment `m`
/// (A·m²) at `r` (m), both in the same axes.
pub fn dipole_field_t(m: &Vector3<f64>, r: &Vector3<f64>) -> Vector3<f64> {
    let d = r.norm();
    let u = r / d;
    (u * (3.0 * m.dot(&u)) - m) * (MU0_OVER_4PI / (d * d * d))
}

impl DipoleOrbit {
    /// The Hill axes in ECI at time `t_s`: the matrix of columns (Ŝ, Ŵ, R̂).
    pub fn hill_axes(&self, t_s: f64) -> Matrix3<f64> {
        let u = self.argument_of_latitude_rad + self.mean_motion_rad_s * t_s;
        let (so, co) = self.ascending_node_rad.sin_cos();
        let (si, ci) = self.inclination_rad.sin_cos();
        let (su, cu) = u.sin_cos();
        let r = Vector3::new(co * cu - so * su * ci, so * cu + co * su * ci, su * si);
        let s = Vector3::new(-co * su - so * cu * ci, -so * su + co * cu * ci, cu * si);
        let w = Vector3::new(so * si, -co * si, ci);
        Matrix3::from_columns(&[s, w, r])
    }

    /// The dipole moment in ECI at time `t_s`, A·m².
    pub fn moment_eci(&self, t_s: f64) -> Vector3<f64> {
        let (st, ct) = self.tilt_rad.sin_cos();
        let lon = self.pole_longitude_rad + self.earth_rotation_rad_s * t_s;
        let (sl, cl) = lon.sin_cos();
        -self.moment_a_m2 * Vector3::new(st * cl, st * sl, ct)
    }
}

impl MagneticField {
    /// The field at time `t_s`.
    pub fn at(&self, t_s: f64) -> FieldNow {
        match *self {
            MagneticField::Uniform {
                field_t,
                plasma_velocity_m_s,
            } => FieldNow::Uniform {
                field_t,
                plasma_velocity_m_s,
            },
            MagneticField::Dipole(d) => FieldNow::Dipole {
                q: d.hill_axes(t_s),
                moment_a_m2: d.moment_eci(t_s),
                radius_m: d.radius_m,
                mean_motion_rad_s: d.mean_motion_rad_s,
                plasma_omega_rad_s: if d.corotating_plasma {
                    Vector3::new(0.0, 0.0, d.earth_rotation_rad_s)
                } else {
                    Vector3::zeros()
                },
            },
        }
    }
}

impl FieldNow {
    /// The field B, T, and the velocity relative to the plasma, m/s, both
    /// in simulation axes, of a point at `p_m` moving at `v_m_s` (simulation
    /// frame).
    #[inline]
    pub fn field_and_relative_velocity(
        &self,
        p_m: &Vector3<f64>,
        v_m_s: &Vector3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            FieldNow::Uniform {
                field_t,
                plasma_velocity_m_s,
            } => (*field_t, v_m_s - plasma_velocity_m_s),
            FieldNow::Dipole {
                q,
                moment_a_m2,
                radius_m,
                mean_motion_rad_s: n,
                plasma_omega_rad_s,
            } => {
                let ph = p_m + Vector3::new(0.0, 0.0, *radius_m);
                let r = q * ph;
                // ω × (p + r₀ ẑ) with ω = n ŷ: n (p_z + r₀, 0, −p_x).
                let turn = Vector3::new(ph.z, 0.0, -ph.x) * *n;
                let v_i = q * (v_m_s + turn);
                let v_rel = v_i - plasma_omega_rad_s.cross(&r);
                let b = dipole_field_t(moment_a_m2, &r);
                (q.transpose() * b, q.transpose() * v_rel)
            }
        }
    }

    /// The field, T, in simulation axes, where it is the same everywhere.
    pub fn uniform(&self) -> Option<Vector3<f64>> {
        match self {
            FieldNow::Uniform { field_t, .. } => Some(*field_t),
            FieldNow::Dipole { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default dipole follows from IGRF-13's coefficients.
    #[test]
    fn defaults_are_igrf13_2020() {
        let b0 = (IGRF13_G10_NT.powi(2) + IGRF13_G11_NT.powi(2) + IGRF13_H11_NT.powi(2)).sqrt();
        let m = IGRF_REFERENCE_RADIUS_M.powi(3) * b0 * 1e-9 / MU0_OVER_4PI;
        assert!((m / DEFAULT_DIPOLE_MOMENT_A_M2 - 1.0).abs() < 1e-4, "{m}");
        let tilt = (-IGRF13_G10_NT / b0).acos().to_degrees();
        assert!((tilt - DEFAULT_DIPOLE_TILT_DEG).abs() < 1e-2, "{tilt}");
        let lon = (-IGRF13_H11_NT).atan2(-IGRF13_G11_NT).to_degrees();
        assert!((lon - DEFAULT_DIPOLE_LONGITUDE_DEG).abs() < 1e-2, "{lon}");
    }

    /// The Hill axes are orthonormal and right-handed, and the station
    /// moves along Ŝ at n r₀.
    #[test]
    fn hill_axes_and_orbital_velocity() {
        let d = DipoleOrbit {
            moment_a_m2: DEFAULT_DIPOLE_MOMENT_A_M2,
            tilt_rad: 0.2,
            pole_longitude_rad: -1.2,
            earth_rotation_rad_s: 0.0,
            radius_m: 6.78e6,
            mean_motion_rad_s: 1.13e-3,
            inclination_rad: 0.9,
            ascending_node_rad: 0.4,
            argument_of_latitude_rad: 1.1,
            corotating_plasma: false,
        };
        let q = d.hill_axes(37.0);
        assert!((q.transpose() * q - Matrix3::identity()).norm() < 1e-14);
        assert!((q.determinant() - 1.0).abs() < 1e-14);
        let f = MagneticField::Dipole(d).at(37.0);
        let (_, v) = f.field_and_relative_velocity(&Vector3::zeros(), &Vector3::zeros());
        assert!((v - Vector3::new(1.13e-3 * 6.78e6, 0.0, 0.0)).norm() < 1e-9);
        // The orbit's position derivative is the velocity.
        let h = 1e-3;
        let r = |t: f64| d.hill_axes(t) * Vector3::new(0.0, 0.0, d.radius_m);
        let dr = (r(37.0 + h) - r(37.0 - h)) / (2.0 * h);
        assert!((dr - d.hill_axes(37.0) * v).norm() < 1e-5);
    }
}
