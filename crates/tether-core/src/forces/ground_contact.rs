//! Ground contact (`environment.ground_contact = "contact"`): a stiff,
//! damped normal contact with the ground plane z = 0 and regularised
//! Coulomb friction, on every free node (beads and end bodies), in place
//! of the default stop-on-impact event (`model::features::ground`).
//!
//! A node of mass m at height z < 0 moving at v carries
//!
//! ```text
//! N   = max(0, −m ω² z − 2 ζ m ω ż)                       (normal, up; no adhesion)
//! F_t = −μ N v_t / √(|v_t|² + v_ε²)                       (friction, against the slip v_t)
//! ```
//!
//! with ω = 2π f the contact's natural frequency (`ground_frequency`, so a
//! node resting on the ground sinks `g/ω²`), ζ its damping ratio, μ the
//! friction coefficient and v_ε the slip speed of the regularisation: the
//! friction reaches 1/√2 of μN at slip speed v_ε and tends to μN above it;
//! below it, a node held by a tangential force F < μN creeps at about
//! `v_ε F/√((μN)² − F²)` instead of sticking. The node leaves the ground
//! freely (N = 0 for z >= 0 or when pulled up). The contact is explicit in
//! the Rosenbrock-W method (not in its `W`).

use super::ForceModel;

/// The ground contact model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundContact {
    /// ω = 2π f, rad/s.
    pub omega_rad_s: f64,
    /// Damping ratio ζ, dimensionless.
    pub damping_ratio: f64,
    /// Friction coefficient μ, dimensionless.
    pub friction: f64,
    /// Regularisation slip speed v_ε, m/s.
    pub slip_speed_m_s: f64,
}

impl ForceModel for GroundContact {
    fn name(&self) -> &'static str {
        "ground contact"
    }
}

impl GroundContact {
    /// The contact force, N, on a node of mass `mass_kg` at `p` (m) moving
    /// at `v` (m/s); zero above the ground.
    #[inline]
    pub fn on_node(&self, mass_kg: f64, p: &[f64; 3], v: &[f64; 3]) -> [f64; 3] {
        if p[2] >= 0.0 {
            return [0.0; 3];
        }
        let w = self.omega_rad_s;
        let n = (-mass_kg * w * w * p[2] - 2.0 * self.damping_ratio * mass_kg * w * v[2]).max(0.0);
        if n == 0.0 {
            return [0.0; 3];
        }
        let slip = (v[0] * v[0] + v[1] * v[1] + self.slip_speed_m_s * self.slip_speed_m_s).sqrt();
        let f = -self.friction * n / slip;
        [f * v[0], f * v[1], n]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: GroundContact = GroundContact {
        omega_rad_s: 100.0,
        damping_ratio: 1.0,
        friction: 0.4,
        slip_speed_m_s: 0.01,
    };

    /// Nothing above the ground or when pulled up fast enough; the normal
    /// force is the spring-damper below; friction opposes the slip with
    /// at most μ N.
    #[test]
    fn val_contact_law() {
        assert_eq!(
            G.on_node(2.0, &[0.0, 0.0, 0.1], &[1.0, 0.0, -1.0]),
            [0.0; 3]
        );
        assert_eq!(
            G.on_node(2.0, &[0.0, 0.0, -1e-3], &[1.0, 0.0, 1.0]),
            [0.0; 3]
        );
        let f = G.on_node(2.0, &[0.0, 0.0, -1e-3], &[3.0, -4.0, 0.0]);
        assert!((f[2] - 2.0 * 1e4 * 1e-3).abs() < 1e-12);
        let ft = (f[0] * f[0] + f[1] * f[1]).sqrt();
        let want = 0.4 * f[2] * 5.0 / (25.0f64 + 1e-4).sqrt();
        assert!((ft - want).abs() < 1e-12 && ft < 0.4 * f[2]);
        assert!(f[0] < 0.0 && f[1] > 0.0 && (f[0] / f[1] + 0.75).abs() < 1e-12);
    }
}
