//! The electrodynamic tether's circuit in the right-hand side: before the
//! sweep, one pass over the elements in the air sums the motional EMF
//! `Σ (v_rel × B)·ℓ` (each element's midpoint velocity relative to the
//! plasma and the field there, [`crate::forces::geomagnetic`]), sets the
//! current (given, or the circuit's for that EMF,
//! [`crate::forces::electrodynamic`]) and gives every element its Lorentz
//! kernel (that current and its field); the sweep then adds `½ I ℓ × B` to
//! each end. The circuit's state (EMF, current, powers) of the last
//! evaluation is kept in the scratch for the outputs.
//!
//! An element over edge contacts has its EMF taken along its chord (node
//! to node) and its force along its pieces, with the field at the chord's
//! midpoint; a cut element carries no current, and in the motional mode a
//! cut opens the circuit (I = 0).

use nalgebra::Vector3;

use super::{pos, vel, Mode, Params};
use crate::config::{ElectrodynamicConfig, Frame};
use crate::forces::electrodynamic::{
    Circuit, CircuitState, CurrentLaw, Electrodynamic, ElectrodynamicModel,
};
use crate::forces::geomagnetic::{DipoleOrbit, MagneticField, EARTH_MU_M3_S2};

/// The model of a validated configuration in frame `frame`.
pub(crate) fn model_of(e: &ElectrodynamicConfig, frame: &Frame) -> ElectrodynamicModel {
    let current = match e.circuit {
        None => CurrentLaw::Given {
            current_a: e.current_a,
        },
        Some(c) => CurrentLaw::Motional(Circuit {
            resistance_ohm: c.resistance_ohm,
            contactor_voltage_v: c.contactor_voltage_v,
            contactor_resistance_ohm: c.contactor_resistance_ohm,
        }),
    };
    let field = match (e.dipole, frame) {
        (Some(d), Frame::Orbital { mean_motion_rad_s }) => MagneticField::Dipole(DipoleOrbit {
            moment_a_m2: d.moment_a_m2,
            tilt_rad: d.tilt_rad,
            pole_longitude_rad: d.pole_longitude_rad,
            earth_rotation_rad_s: d.earth_rotation_rad_s,
            radius_m: d.orbit_radius_m.unwrap_or_else(|| {
                (EARTH_MU_M3_S2 / (mean_motion_rad_s * mean_motion_rad_s)).cbrt()
            }),
            mean_motion_rad_s: *mean_motion_rad_s,
            inclination_rad: d.inclination_rad,
            ascending_node_rad: d.ascending_node_rad,
            argument_of_latitude_rad: d.argument_of_latitude_rad,
            corotating_plasma: d.corotating_plasma,
        }),
        _ => MagneticField::Uniform {
            field_t: Vector3::from(e.magnetic_field_t),
            plasma_velocity_m_s: Vector3::from(e.plasma_velocity_m_s),
        },
    };
    ElectrodynamicModel { current, field }
}

/// Where the sweep takes each element's Lorentz kernel from.
#[derive(Debug, Clone, Copy)]
pub(super) enum EdSource<'a> {
    /// The same on every element (a given current in a uniform field).
    Constant(Electrodynamic),
    /// Element by element (global index), from [`circuit_pass`].
    PerElement(&'a [Electrodynamic]),
}

impl EdSource<'_> {
    /// The kernel of global element `e`.
    #[inline(always)]
    pub(super) fn at(&self, e: usize) -> &Electrodynamic {
        match self {
            EdSource::Constant(k) => k,
            EdSource::PerElement(v) => &v[e],
        }
    }
}

/// The elements in the air (global index, lead-side node, follower-side
/// node) with `first` the first airborne node after the lead.
fn elements_in_air(n: usize, first: usize) -> impl Iterator<Item = (usize, usize, usize)> {
    std::iter::once((0, 0, first)).chain((first..n).map(|e| (e, e, e + 1)))
}

/// The circuit pass at time `t_s`, state `y`, in discrete state `mode`
/// (`first`: the first airborne node after the lead): the EMF, the current
/// and each element's kernel into `kernels` (global index; resized to the
/// element count), and the circuit's state.
pub(super) fn circuit_pass(
    model: &ElectrodynamicModel,
    p: &Params,
    mode: &Mode,
    first: usize,
    t_s: f64,
    y: &[f64],
    kernels: &mut Vec<Electrodynamic>,
) -> CircuitState {
    let n = p.chain.elements;
    kernels.resize(n, Electrodynamic::default());
    let now = model.field_at(t_s);
    let mut emf = 0.0;
    for (e, a, b) in elements_in_air(n, first) {
        if mode.space.cut.get(e).copied().unwrap_or(false) {
            kernels[e].field_t = Vector3::zeros();
            continue;
        }
        let (de, field) =
            ElectrodynamicModel::piece_emf(&now, &pos(y, a), &vel(y, a), &pos(y, b), &vel(y, b));
        emf += de;
        kernels[e].field_t = field;
    }
    let state = model.circuit(emf, !mode.space.severed);
    for (e, _, _) in elements_in_air(n, first) {
        kernels[e].current_a = if mode.space.cut.get(e).copied().unwrap_or(false) {
            0.0
        } else {
            state.current_a
        };
    }
    state
}
