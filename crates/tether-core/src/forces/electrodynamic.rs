//! The electrodynamic force on a current-carrying line: `F = I ℓ × B` on
//! every straight piece ℓ (from its lead-side end to its follower-side end)
//! of the line, half to each end of the piece. On an element over edge
//! contacts the halves at the contact points go to the structure.
//!
//! The current is given (a constant), or the line's own: the motional EMF
//!
//! ```text
//! EMF = Σ_e (v_rel,e × B_e) · ℓ_e
//! ```
//!
//! summed over the elements in the air (lead to follower), with v_rel,e the
//! velocity of element e's midpoint relative to the plasma and B_e the field
//! there ([`crate::forces::geomagnetic`]), drives the current through the
//! circuit resistance R and the plasma contactors (a voltage drop V_c and a
//! contact resistance R_c, [`Circuit::current`]):
//!
//! ```text
//! I = sign(EMF) max(|EMF| − V_c, 0) / (R + R_c)
//! ```
//!
//! The current is the same all along the line (an insulated tether with
//! contactors at its ends), flows from the lead to the follower when
//! positive, and is 0 once the line is cut (the circuit is open). The
//! power the force takes from the motion relative to the plasma is
//! `−Σ F·v_rel = I · EMF = I² R + (I² R_c + |I| V_c)`: the ohmic power in
//! the circuit plus the power into the contacts.

use nalgebra::Vector3;

use super::geomagnetic::{FieldNow, MagneticField};
use super::ForceModel;

/// The Lorentz kernel of one element: current and local field.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Electrodynamic {
    /// Current I, A, flowing from the lead towards the follower.
    pub current_a: f64,
    /// Magnetic field B, T.
    pub field_t: Vector3<f64>,
}

impl Electrodynamic {
    /// The half force, N, on each end of the piece from `a_m` to `b_m`:
    /// `½ I (b − a) × B`.
    #[inline]
    pub fn half_on_piece(&self, a_m: &Vector3<f64>, b_m: &Vector3<f64>) -> Vector3<f64> {
        (b_m - a_m).cross(&self.field_t) * (0.5 * self.current_a)
    }
}

/// The circuit of a tether carrying its own current.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circuit {
    /// Circuit resistance R (tether and load), Ω (> 0).
    pub resistance_ohm: f64,
    /// The contactors' voltage drop V_c (anode and cathode together), V.
    pub contactor_voltage_v: f64,
    /// The contactors' effective resistance R_c, Ω.
    pub contactor_resistance_ohm: f64,
}

impl Circuit {
    /// The current, A, that EMF `emf_v` (V) drives:
    /// `sign(EMF) max(|EMF| − V_c, 0) / (R + R_c)`.
    #[inline]
    pub fn current(&self, emf_v: f64) -> f64 {
        let drive = (emf_v.abs() - self.contactor_voltage_v).max(0.0);
        (drive / (self.resistance_ohm + self.contactor_resistance_ohm)).copysign(emf_v)
    }

    /// The ohmic power I² R and the power into the contacts
    /// I² R_c + |I| V_c, W, at current `i_a`.
    #[inline]
    pub fn powers(&self, i_a: f64) -> (f64, f64) {
        (
            i_a * i_a * self.resistance_ohm,
            i_a * i_a * self.contactor_resistance_ohm + i_a.abs() * self.contactor_voltage_v,
        )
    }
}

/// Where the current comes from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CurrentLaw {
    /// A given constant current, A.
    Given {
        /// I, A.
        current_a: f64,
    },
    /// The motional EMF through a circuit.
    Motional(Circuit),
}

/// The electrodynamic model: the current law and the field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElectrodynamicModel {
    /// Given current, or the motional EMF's.
    pub current: CurrentLaw,
    /// Uniform field, or the tilted dipole along the orbit.
    pub field: MagneticField,
}

/// The tether's circuit at one instant (outputs).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct CircuitState {
    /// The motional EMF Σ (v_rel × B)·ℓ along the line, V.
    pub emf_v: f64,
    /// The current, A (lead → follower).
    pub current_a: f64,
    /// Ohmic power I² R, W (0 with a given current).
    pub ohmic_power_w: f64,
    /// Power into the plasma contacts I² R_c + |I| V_c, W (0 with a given
    /// current).
    pub contact_power_w: f64,
    /// The drag power `I · EMF = −Σ F·v_rel`, W: the power the Lorentz force
    /// takes from the motion relative to the plasma (negative: it drives
    /// the motion, as a given current against the EMF does).
    pub drag_power_w: f64,
}

impl ElectrodynamicModel {
    /// The constant kernel when the current is given and the field uniform
    /// (the same force law on every element at every time).
    pub fn constant(&self) -> Option<Electrodynamic> {
        match (self.current, self.field) {
            (CurrentLaw::Given { current_a }, MagneticField::Uniform { field_t, .. }) => {
                Some(Electrodynamic { current_a, field_t })
            }
            _ => None,
        }
    }

    /// The field at time `t_s`.
    #[inline]
    pub fn field_at(&self, t_s: f64) -> FieldNow {
        self.field.at(t_s)
    }

    /// The EMF, V, of the straight piece from `pa` (moving at `va`) to `pb`
    /// (moving at `vb`), and the field at its midpoint, T: `(v_rel × B)·ℓ`
    /// at the midpoint.
    #[inline]
    pub fn piece_emf(
        now: &FieldNow,
        pa: &Vector3<f64>,
        va: &Vector3<f64>,
        pb: &Vector3<f64>,
        vb: &Vector3<f64>,
    ) -> (f64, Vector3<f64>) {
        let (b, v) = now.field_and_relative_velocity(&((pa + pb) * 0.5), &((va + vb) * 0.5));
        (v.cross(&b).dot(&(pb - pa)), b)
    }

    /// The current, A, for EMF `emf_v` (V) and whether the circuit is
    /// closed (`false` once the line is cut), and the circuit's state.
    pub fn circuit(&self, emf_v: f64, closed: bool) -> CircuitState {
        match self.current {
            CurrentLaw::Given { current_a } => CircuitState {
                emf_v,
                current_a,
                ohmic_power_w: 0.0,
                contact_power_w: 0.0,
                drag_power_w: current_a * emf_v,
            },
            CurrentLaw::Motional(c) => {
                let i = if closed { c.current(emf_v) } else { 0.0 };
                let (ohmic, contact) = c.powers(i);
                CircuitState {
                    emf_v,
                    current_a: i,
                    ohmic_power_w: ohmic,
                    contact_power_w: contact,
                    drag_power_w: i * emf_v,
                }
            }
        }
    }
}

impl ForceModel for ElectrodynamicModel {
    fn name(&self) -> &'static str {
        "electrodynamic"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The drag power I·EMF is the ohmic power plus the contacts' at any
    /// EMF, and no current flows below the contactors' voltage drop.
    #[test]
    fn circuit_power_balance() {
        let c = Circuit {
            resistance_ohm: 200.0,
            contactor_voltage_v: 15.0,
            contactor_resistance_ohm: 50.0,
        };
        assert_eq!(c.current(10.0), 0.0);
        assert_eq!(c.current(-10.0), 0.0);
        for emf in [-400.0, -15.1, 16.0, 250.0, 1e4] {
            let i = c.current(emf);
            assert!(i * emf > 0.0);
            let (r, k) = c.powers(i);
            assert!((i * emf - r - k).abs() <= 1e-12 * (i * emf).abs(), "{emf}");
        }
    }
}
