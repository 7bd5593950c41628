//! Rigid end bodies: six degrees of freedom for the lead and/or the
//! follower ([`RigidBodyConfig`]).
//!
//! # State
//! After the reel's two entries the state holds, for each rigid end (the
//! lead first), its attitude quaternion `q = (w, x, y, z)` (body → world)
//! and its angular velocity `ω` in body axes, rad/s: 7 entries each
//! ([`RigidEnd::offset`]). The end's node (position and velocity in the
//! chain's layout) is the line's attachment point.
//!
//! # Equations
//! With `R` the rotation of `q / |q|`, `ρ = R r` the attachment offset in
//! world axes, `F_a` the forces at the attachment point (the line's, and
//! applied and external forces on the node), `F_c` those through the centre
//! of mass (field, drag or aerodynamic force), `M` the moment about the
//! centre of mass in body axes (`r × Rᵀ F_a` plus the aerodynamic moment):
//! - `ω' = I⁻¹ (M − ω × I ω)` (Euler's equations, body axes);
//! - `q' = ½ q ⊗ (0, ω)`;
//! - the attachment point: `x' = v`,
//!   `v' = (F_a + F_c) / m + R (ω' × r + ω × (ω × r))`.
//!
//! A fixed or prescribed end holds or moves the attachment point at
//! constant velocity and the body turns about it: Euler's equations about
//! the pivot, with `I_p = I + m (|r|² E − r rᵀ)` and the moment of the
//! forces through the centre of mass about the pivot.
//!
//! # Attitude integration
//! The quaternion is integrated as four plain components by the run's
//! integrator (no Lie-group step: the integrators are the generic explicit
//! and Rosenbrock-W methods). Every use normalises it first (`R` is the
//! rotation of `q / |q|`, and outputs report `q / |q|`), so the slow drift of
//! `|q|` at the integrator's tolerance never reaches the motion; `q'` is
//! tangent to the sphere, so `|q|` changes only by the truncation error.
//!
//! # The stiff methods
//! For the Rosenbrock-W methods (`model/stiff.rs`) the rotational states
//! have identity rows of `W` (treated explicitly: a W-method keeps its order
//! with any `W`), while the end element's coupling to the attachment point
//! goes in with the body's effective inverse mass at that point,
//! `(1/m) E − [ρ]× I_w⁻¹ [ρ]×` (`I_w = R I Rᵀ`), so the stiff line–body
//! mode stays in the implicit part.

use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

use crate::config::RigidBodyConfig;
use crate::forces::body_aero::BodyAero;

/// A rigid end's derived parameters.
#[derive(Debug, Clone)]
pub struct RigidEnd {
    /// Index of its first state entry (`q.w`); ω follows `q`.
    pub offset: usize,
    /// Inertia about the centre of mass, body axes, kg·m².
    pub inertia_kg_m2: Matrix3<f64>,
    /// Its inverse, 1/(kg·m²).
    pub inverse_inertia: Matrix3<f64>,
    /// Smallest principal moment, kg·m².
    pub min_inertia_kg_m2: f64,
    /// Attachment point, body axes from the centre of mass, m.
    pub attachment_m: Vector3<f64>,
    /// Body-axis aerodynamics (`None`: the drag table at the centre of
    /// mass, no moment).
    pub aero: Option<BodyAero>,
}

/// Number of state entries per rigid end (quaternion and angular velocity).
pub const RIGID_STATES: usize = 7;

/// The rotation matrix (body → world) of quaternion `q = (w, x, y, z)`,
/// normalised first.
pub fn rotation(q: &[f64; 4]) -> Matrix3<f64> {
    unit(q).to_rotation_matrix().into_inner()
}

/// The unit quaternion of `q = (w, x, y, z)`.
pub fn unit(q: &[f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// Yaw ψ, pitch θ and roll φ, rad, of attitude `q` in the convention of
/// [`crate::config::rigid`] (`R = R_z(ψ) R_y(−θ) R_x(φ)`; θ ∈ [−π/2, π/2]).
///
/// ```
/// use tether_core::config::RigidBodyConfig;
/// let q = RigidBodyConfig::from_yaw_pitch_roll(0.3, -0.2, 0.1);
/// let [y, p, r] = tether_core::rigid::yaw_pitch_roll(&q);
/// assert!((y - 0.3).abs() < 1e-12 && (p + 0.2).abs() < 1e-12 && (r - 0.1).abs() < 1e-12);
/// ```
pub fn yaw_pitch_roll(q: &[f64; 4]) -> [f64; 3] {
    let r = rotation(q);
    [
        r[(1, 0)].atan2(r[(0, 0)]),
        r[(2, 0)].clamp(-1.0, 1.0).asin(),
        r[(2, 1)].atan2(r[(2, 2)]),
    ]
}

/// The skew matrix `[a]×` (`[a]× b = a × b`).
#[inline]
fn skew(a: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0)
}

/// The rotational state of a rigid end read from `y`.
#[derive(Debug, Clone, Copy)]
pub struct Attitude {
    /// Attitude quaternion as stored (not normalised), `(w, x, y, z)`.
    pub q: [f64; 4],
    /// Angular velocity, body axes, rad/s.
    pub omega_b: Vector3<f64>,
    /// Rotation body → world of `q / |q|`.
    pub r: Matrix3<f64>,
}

impl RigidEnd {
    /// Derives a rigid end from its configuration (validated), its state
    /// entries starting at `offset`.
    pub fn new(c: &RigidBodyConfig, offset: usize) -> Self {
        let i = Matrix3::from_fn(|r, k| c.inertia_kg_m2[r][k]);
        let inverse_inertia = i.try_inverse().unwrap_or_else(Matrix3::zeros);
        RigidEnd {
            offset,
            inertia_kg_m2: i,
            inverse_inertia,
            min_inertia_kg_m2: i.symmetric_eigen().eigenvalues.min(),
            attachment_m: Vector3::from(c.attachment_m),
            aero: c.aero.clone().map(|config| BodyAero { config }),
        }
    }

    /// The end's rotational state in `y`.
    #[inline]
    pub fn attitude(&self, y: &[f64]) -> Attitude {
        let o = self.offset;
        let q = [y[o], y[o + 1], y[o + 2], y[o + 3]];
        Attitude {
            q,
            omega_b: Vector3::new(y[o + 4], y[o + 5], y[o + 6]),
            r: rotation(&q),
        }
    }

    /// Writes the initial rotational state of `c` into `y`.
    pub fn initial(&self, c: &RigidBodyConfig, y: &mut [f64]) {
        let q = unit(&c.attitude);
        let o = self.offset;
        y[o..o + 4].copy_from_slice(&[q.w, q.i, q.j, q.k]);
        y[o + 4..o + 7].copy_from_slice(&c.angular_velocity_rad_s);
    }

    /// The attachment offset `ρ = R r` in world axes, m.
    #[inline]
    pub fn offset_world(&self, a: &Attitude) -> Vector3<f64> {
        a.r * self.attachment_m
    }

    /// Velocity of the centre of mass, m/s, from the attachment point's
    /// `v_att`.
    #[inline]
    pub fn centre_velocity(&self, a: &Attitude, v_att: &Vector3<f64>) -> Vector3<f64> {
        v_att - (a.r * a.omega_b).cross(&self.offset_world(a))
    }

    /// Derivatives of a free end: writes `q'` and `ω'` into `dq` (7
    /// entries) and returns the attachment point's acceleration, m/s², for
    /// mass `mass_kg`, the forces `f_total_n` (everything, world axes, N),
    /// `f_attach_n` (those at the attachment point, world, N) and the
    /// aerodynamic moment about the centre of mass `m_aero_b` (body, N·m).
    #[inline]
    pub fn free(
        &self,
        a: &Attitude,
        mass_kg: f64,
        f_total_n: &Vector3<f64>,
        f_attach_n: &Vector3<f64>,
        m_aero_b: &Vector3<f64>,
        dq: &mut [f64],
    ) -> Vector3<f64> {
        let r = &self.attachment_m;
        let w = &a.omega_b;
        let m_b = r.cross(&(a.r.transpose() * f_attach_n)) + m_aero_b;
        let wdot = self.inverse_inertia * (m_b - w.cross(&(self.inertia_kg_m2 * w)));
        self.write(a, &wdot, dq);
        f_total_n / mass_kg + a.r * (wdot.cross(r) + w.cross(&w.cross(r)))
    }

    /// Derivatives of an end whose attachment point is held (fixed, or
    /// moving at constant velocity): the body turns about it under the
    /// forces through its centre of mass `f_centre_n` (world, N) and the
    /// aerodynamic moment `m_aero_b` (body, N·m, about the centre of mass).
    #[inline]
    pub fn pivoted(
        &self,
        a: &Attitude,
        mass_kg: f64,
        f_centre_n: &Vector3<f64>,
        m_aero_b: &Vector3<f64>,
        dq: &mut [f64],
    ) {
        let r = &self.attachment_m;
        let w = &a.omega_b;
        let ip = self.inertia_kg_m2
            + (Matrix3::identity() * r.norm_squared() - r * r.transpose()) * mass_kg;
        let inv = ip.try_inverse().unwrap_or_else(Matrix3::zeros);
        // The centre of mass is at −r from the pivot.
        let m_b = (-r).cross(&(a.r.transpose() * f_centre_n)) + m_aero_b;
        let wdot = inv * (m_b - w.cross(&(ip * w)));
        self.write(a, &wdot, dq);
    }

    #[inline]
    fn write(&self, a: &Attitude, wdot: &Vector3<f64>, dq: &mut [f64]) {
        let q = Quaternion::new(a.q[0], a.q[1], a.q[2], a.q[3]);
        let qd = q * Quaternion::new(0.0, a.omega_b.x, a.omega_b.y, a.omega_b.z) * 0.5;
        dq[0] = qd.w;
        dq[1] = qd.i;
        dq[2] = qd.j;
        dq[3] = qd.k;
        dq[4..7].copy_from_slice(wdot.as_slice());
    }

    /// The effective inverse mass at the attachment point, 1/kg, world
    /// axes: `(1/m) E − [ρ]× I_w⁻¹ [ρ]×`.
    pub fn inverse_mass_at_attachment(&self, a: &Attitude, mass_kg: f64) -> Matrix3<f64> {
        let rho = skew(&self.offset_world(a));
        let iw = a.r * self.inverse_inertia * a.r.transpose();
        Matrix3::identity() / mass_kg - rho * iw * rho
    }

    /// A bound of the largest eigenvalue of
    /// [`inverse_mass_at_attachment`](Self::inverse_mass_at_attachment),
    /// 1/kg: `1/m + |r|² / I_min`.
    pub fn inverse_mass_bound(&self, mass_kg: f64) -> f64 {
        1.0 / mass_kg + self.attachment_m.norm_squared() / self.min_inertia_kg_m2
    }

    /// Angular momentum about the centre of mass, world axes, kg·m²/s.
    pub fn angular_momentum(&self, a: &Attitude) -> Vector3<f64> {
        a.r * (self.inertia_kg_m2 * a.omega_b)
    }

    /// Rotational kinetic energy, J.
    pub fn rotational_energy(&self, a: &Attitude) -> f64 {
        0.5 * a.omega_b.dot(&(self.inertia_kg_m2 * a.omega_b))
    }
}

#[cfg(test)]
mod tests {
    use crate::config::RigidBodyConfig;
    use crate::integrator::OdeSystem;
    use crate::model::{Params, TetherOde};
    use crate::output::NoOutput;
    use crate::{RunOptions, Simulation, SystemConfig};

    /// Zero offset, no aerodynamic tables, a spherical inertia: at every
    /// state of a point-mass run (with the attitude appended: identity, at
    /// rest) the rigid system's right-hand side is the point-mass one bit
    /// for bit, and its rotational part is zero.
    #[test]
    fn val_spherical_body_without_offset_has_the_point_mass_rhs_bit_for_bit() {
        let mut c = SystemConfig::frost1999_nominal();
        c.tether.beads = 10;
        let sim = Simulation::new(&c).unwrap();
        let mut rc = c.clone();
        rc.follower.rigid = Some(RigidBodyConfig::principal([0.3; 3]));
        let rp = Params::new(&rc).unwrap();
        let opts = RunOptions::with_output_rate(10.0).unwrap();
        let mut run = sim.start(&opts, NoOutput).unwrap();
        let mut checked = 0;
        for t_run in [0.5, 3.0, 6.0, 6.5, 7.0, 12.0] {
            run.step_to(t_run).unwrap();
            let (ode, t, y) = run.ode_and_state();
            let mut f = vec![0.0; y.len()];
            ode.rhs(t, &y, &mut f);
            let mut rode = TetherOde::new(&rp);
            rode.mode = ode.mode.clone();
            rode.rebuild_events();
            let mut ry = y.clone();
            ry.extend_from_slice(&[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
            let mut rf = vec![1.0; ry.len()];
            rode.rhs(t, &ry, &mut rf);
            for k in 0..f.len() {
                assert_eq!(f[k].to_bits(), rf[k].to_bits(), "t {t}: component {k}");
            }
            assert!(rf[f.len()..].iter().all(|v| *v == 0.0));
            checked += 1;
        }
        assert_eq!(checked, 6);
    }
}
