//! Validation of the electrodynamic tether's own current
//! (`forces/electrodynamic.rs`, `forces/geomagnetic.rs`, `model/edt.rs`)
//! against closed forms and a conservation law:
//!
//! - a straight line of length L moving at v perpendicular to a uniform
//!   field B has the motional EMF v B L, drives I = (v B L − V_c)/(R + R_c)
//!   and feels I L × B;
//! - the drag power −Σ F·v_rel of the Lorentz forces on the nodes (taken
//!   from the right-hand side, with and without the force) equals
//!   I² R + (I² R_c + |I| V_c) at any state, and over a run of an undamped
//!   line the mechanical energy lost (kinetic plus elastic, from the
//!   recorded states) equals the energy dissipated in the circuit;
//! - the tilted dipole along a circular orbit, evaluated by the model at
//!   the elements' midpoints, agrees with `B = μ₀/(4π r³) [3(m·r̂)r̂ − m]`
//!   computed here from the orbit elements by rotation matrices (and with
//!   IGRF-13's degree-1 Gauss coefficients for the default dipole), and its
//!   EMF with the velocities relative to the co-rotating plasma found by
//!   differentiating the frame numerically.

use nalgebra::{Matrix3, Vector3};
use tether_core::atmosphere::Atmosphere;
use tether_core::config::{
    CircuitConfig, Damping, Deployment, DipoleConfig, ElectrodynamicConfig, EndMotion, Frame,
};
use tether_core::integrator::OdeSystem;
use tether_core::model::{Params, TetherOde};
use tether_core::{Simulation, SystemConfig};

/// A straight, unstretched line along +x in empty space (no gravity, no
/// air), undamped.
fn free_line(beads: usize) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.ground = false;
    c.environment.gravity_m_s2 = 0.0;
    c.lead.motion = EndMotion::Free;
    c.lead.mass_kg = 2.0;
    c.follower.mass_kg = 1.0;
    c.initial.lead_position_m = [0.0; 3];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = None;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([1.0, 0.0, 0.0]),
    };
    c.tether.length_m = 10.0;
    c.tether.linear_density_kg_m = 0.01;
    c.tether.axial_stiffness_n = 1e3;
    c.tether.beads = beads;
    c.tether.damping = Damping::Ratio { ratio: 0.0 };
    c.solver.rtol = 1e-10;
    c.solver.atol = 1e-12;
    c
}

const R_OHM: f64 = 8.0;
const RC_OHM: f64 = 2.0;
const VC_V: f64 = 2.0;
const B_T: f64 = 0.5;

/// The motional circuit in a uniform field B ẑ (plasma velocity `vp`).
fn motional(vp: [f64; 3]) -> ElectrodynamicConfig {
    ElectrodynamicConfig {
        magnetic_field_t: [0.0, 0.0, B_T],
        plasma_velocity_m_s: vp,
        circuit: Some(CircuitConfig {
            resistance_ohm: R_OHM,
            contactor_voltage_v: VC_V,
            contactor_resistance_ohm: RC_OHM,
        }),
        ..Default::default()
    }
}

/// Every node moving at `v` (m/s).
fn moving(p: &Params, y: &mut [f64], v: [f64; 3]) {
    for i in 0..p.nodes() {
        y[6 * i + 3..6 * i + 6].copy_from_slice(&v);
    }
}

/// The forces of the electrodynamic model on every node at state `y`
/// (time `t`): m (a − a₀), a₀ the accelerations without it; and the
/// circuit's state.
fn lorentz_forces(
    c: &SystemConfig,
    t: f64,
    y: &[f64],
) -> (
    Vec<Vector3<f64>>,
    tether_core::forces::electrodynamic::CircuitState,
) {
    let mut off = c.clone();
    off.space.electrodynamic = None;
    let (p, p0) = (Params::new(c).unwrap(), Params::new(&off).unwrap());
    let (mut ode, mut ode0) = (TetherOde::new(&p), TetherOde::new(&p0));
    let (mut d, mut d0) = (vec![0.0; y.len()], vec![0.0; y.len()]);
    ode.rhs(t, y, &mut d);
    ode0.rhs(t, y, &mut d0);
    let l = c.tether.length_m;
    let f = (0..p.nodes())
        .map(|i| {
            let m = ode.node_mass(i, l);
            Vector3::from_fn(|k, _| m * (d[6 * i + 3 + k] - d0[6 * i + 3 + k]))
        })
        .collect();
    (f, ode.circuit_state().unwrap())
}

fn node(y: &[f64], i: usize) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(y[6 * i], y[6 * i + 1], y[6 * i + 2]),
        Vector3::new(y[6 * i + 3], y[6 * i + 4], y[6 * i + 5]),
    )
}

#[test]
fn val_edt_emf_of_a_straight_line_across_a_uniform_field_is_v_b_l() {
    let mut c = free_line(8);
    c.space.electrodynamic = Some(motional([0.0; 3]));
    let p = Params::new(&c).unwrap();
    let mut y = Simulation::new(&c).unwrap().initial_state();
    let v = 3.0;
    moving(&p, &mut y, [0.0, v, 0.0]);
    let (f, st) = lorentz_forces(&c, 0.0, &y);
    let l = c.tether.length_m;
    let emf = v * B_T * l;
    let i = (emf - VC_V) / (R_OHM + RC_OHM);
    eprintln!(
        "EMF {} V (v B L = {emf} V), I {} A (expected {i} A)",
        st.emf_v, st.current_a
    );
    assert!((st.emf_v - emf).abs() <= 1e-12 * emf, "{}", st.emf_v);
    assert!((st.current_a - i).abs() <= 1e-12 * i, "{}", st.current_a);
    // F = I L × B = −I L B ŷ in all.
    let total: Vector3<f64> = f.iter().sum();
    let expect = Vector3::new(0.0, -i * l * B_T, 0.0);
    assert!(
        (total - expect).norm() <= 1e-9 * expect.norm(),
        "{total:?} against {expect:?}"
    );
    // Below the contactors' drop no current flows.
    moving(&p, &mut y, [0.0, 0.3, 0.0]);
    let (_, st) = lorentz_forces(&c, 0.0, &y);
    assert!((st.emf_v - 0.3 * B_T * l).abs() < 1e-12 && st.current_a == 0.0);
}

/// A state far from the initial one: the line bent and every node moving
/// differently.
fn shaken(p: &Params, y: &mut [f64]) {
    for i in 0..p.nodes() {
        let s = i as f64;
        y[6 * i] += 0.3 * (1.3 * s).sin();
        y[6 * i + 1] += 0.7 * (0.7 * s).cos();
        y[6 * i + 2] += -0.4 * (2.1 * s).sin();
        y[6 * i + 3] = 1.5 + 0.8 * (0.9 * s).cos();
        y[6 * i + 4] = 4.0 - 0.5 * s;
        y[6 * i + 5] = 0.6 * (1.7 * s).sin();
    }
}

#[test]
fn val_edt_drag_power_is_ohmic_plus_contact_power_at_any_state() {
    let vp = Vector3::new(0.4, -1.5, 0.2);
    for plasma in [Vector3::zeros(), vp] {
        let mut c = free_line(9);
        c.space.electrodynamic = Some(motional(plasma.into()));
        let p = Params::new(&c).unwrap();
        let mut y = Simulation::new(&c).unwrap().initial_state();
        shaken(&p, &mut y);
        let (f, st) = lorentz_forces(&c, 0.0, &y);
        let drag: f64 = -(0..p.nodes())
            .map(|i| f[i].dot(&(node(&y, i).1 - plasma)))
            .sum::<f64>();
        let circuit = st.ohmic_power_w + st.contact_power_w;
        let i = st.current_a;
        let ohmic = i * i * R_OHM;
        let contact = i * i * RC_OHM + i.abs() * VC_V;
        eprintln!(
            "plasma {plasma:?}: -sum F.v_rel = {drag} W, I^2 R + contact = {circuit} W \
             (I = {i} A, EMF = {} V)",
            st.emf_v
        );
        assert!(i.abs() > 0.1);
        assert!((st.ohmic_power_w - ohmic).abs() <= 1e-12 * ohmic);
        assert!((st.contact_power_w - contact).abs() <= 1e-12 * contact);
        assert!(
            (drag - circuit).abs() <= 1e-10 * circuit,
            "{drag} {circuit}"
        );
        assert!((st.drag_power_w - circuit).abs() <= 1e-12 * circuit);
    }
}

#[test]
fn val_edt_energy_lost_over_a_run_is_the_energy_dissipated_in_the_circuit() {
    let mut c = free_line(8);
    c.space.electrodynamic = Some(motional([0.0; 3]));
    c.initial.lead_velocity_m_s = [0.0, 3.0, 0.0];
    c.solver.end_time_s = 2.0;
    let sim = Simulation::new(&c).unwrap();
    let (s, rec) = sim.run_recorded(5000.0).unwrap();
    let p = sim.params();
    let beads = c.tether.beads;
    let nodes = p.nodes();
    let l = c.tether.length_m;
    let ode = TetherOde::new(p);
    let masses: Vec<f64> = (0..nodes).map(|i| ode.node_mass(i, l)).collect();
    // Kinetic plus elastic energy at output sample k, J.
    let energy = |k: usize| -> f64 {
        let state = |i: usize| -> ([f64; 3], [f64; 3]) {
            if i == 0 {
                (rec.lead[k].position_m, rec.lead[k].velocity_m_s)
            } else if i == nodes - 1 {
                (rec.follower[k].position_m, rec.follower[k].velocity_m_s)
            } else {
                (
                    rec.bead_position_m[k * beads + i - 1],
                    rec.bead_velocity_m_s[k * beads + i - 1],
                )
            }
        };
        let mut e = 0.0;
        for (i, m) in masses.iter().enumerate() {
            let v = Vector3::from(state(i).1);
            e += 0.5 * m * v.norm_squared();
        }
        for el in 0..nodes - 1 {
            let d = (Vector3::from(state(el + 1).0) - Vector3::from(state(el).0)).norm();
            let stretch = (d - p.chain.rest_length_m[el]).max(0.0);
            e += 0.5 * p.element_k[el] * stretch * stretch;
        }
        e
    };
    let last = rec.time_s.len() - 1;
    assert!((rec.time_s[last] - 2.0).abs() < 1e-12);
    let lost = energy(0) - energy(last);
    let ed = s.electrodynamic.expect("the circuit's summary");
    let dissipated = ed.ohmic_energy_j + ed.contact_energy_j;
    // The recorded samples' powers, by the trapezoidal rule.
    let sampled: f64 = rec
        .circuit
        .windows(2)
        .zip(rec.time_s.windows(2))
        .map(|(c, t)| {
            0.5 * (t[1] - t[0])
                * (c[0].ohmic_power_w
                    + c[0].contact_power_w
                    + c[1].ohmic_power_w
                    + c[1].contact_power_w)
        })
        .sum();
    eprintln!(
        "energy lost {lost} J of {} J; dissipated (summary) {dissipated} J = ohmic {} J + \
         contact {} J; drag work {} J; from the samples {sampled} J; relative error {:.2e}",
        energy(0),
        ed.ohmic_energy_j,
        ed.contact_energy_j,
        ed.drag_energy_j,
        (lost - dissipated).abs() / dissipated
    );
    assert!(
        lost > 0.3 * energy(0),
        "the drag should take a good part of it"
    );
    // (the summary's trapezoidal rule over the accepted steps)
    assert!((lost - dissipated).abs() <= 5e-6 * dissipated);
    assert!((ed.drag_energy_j - dissipated).abs() <= 1e-9 * dissipated);
    // (the 5 kHz samples' trapezoidal rule)
    assert!((sampled - dissipated).abs() <= 5e-5 * dissipated);
    assert_eq!(rec.circuit.len(), rec.time_s.len());
    // Instantaneously, at every sample: the mechanical power lost is the
    // circuit's (d E / dt by central differences of the samples).
    let dt = rec.time_s[1] - rec.time_s[0];
    let mut worst: f64 = 0.0;
    for k in (1..last).step_by(100) {
        let rate = (energy(k - 1) - energy(k + 1)) / (2.0 * dt);
        let c = &rec.circuit[k];
        let circuit = c.ohmic_power_w + c.contact_power_w;
        worst = worst.max((rate - circuit).abs() / circuit);
    }
    eprintln!("instantaneous: worst |dE/dt + P| / P = {worst:.2e}");
    assert!(worst < 1e-4, "{worst}");
}

/// Rotation about z by `a`, rad.
fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rotation about x by `a`, rad.
fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

const N: f64 = 1.13e-3;
const R0: f64 = 6.8e6;

/// Hill axes (along-track, normal, radial) in ECI at time `t`, built by
/// rotations: the orbit plane turned by the node Ω, the inclination i and
/// the argument of latitude u (radial = x, along-track = y, normal = z of
/// the turned frame).
fn hill_axes(d: &DipoleConfig, t: f64) -> Matrix3<f64> {
    let u = d.argument_of_latitude_rad + N * t;
    let r = rz(d.ascending_node_rad) * rx(d.inclination_rad) * rz(u);
    let col = |j: usize| -> Vector3<f64> { r.column(j).into_owned() };
    Matrix3::from_columns(&[col(1), col(2), col(0)])
}

/// The dipole field, T, of moment `m` at `r` (m): μ₀/(4π r³) [3(m·r̂)r̂ − m].
fn dipole(m: &Vector3<f64>, r: &Vector3<f64>) -> Vector3<f64> {
    let u = r.normalize();
    1e-7 / r.norm().powi(3) * (3.0 * m.dot(&u) * u - m)
}

/// The dipole moment in ECI at time `t`, A·m².
fn moment(d: &DipoleConfig, t: f64) -> Vector3<f64> {
    let lon = d.pole_longitude_rad + d.earth_rotation_rad_s * t;
    let pole = Vector3::new(
        d.tilt_rad.sin() * lon.cos(),
        d.tilt_rad.sin() * lon.sin(),
        d.tilt_rad.cos(),
    );
    -d.moment_a_m2 * pole
}

/// A 2 km line hanging below a station in a 51.6° orbit, with a dipole
/// field and current `current`.
fn orbital_line(current: ElectrodynamicConfig) -> (SystemConfig, DipoleConfig) {
    let mut c = free_line(10);
    c.environment.frame = Frame::Orbital {
        mean_motion_rad_s: N,
    };
    c.lead.motion = EndMotion::Fixed;
    c.tether.length_m = 2000.0;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([0.2, 0.1, -1.0]),
    };
    let d = DipoleConfig {
        inclination_rad: 51.6_f64.to_radians(),
        ascending_node_rad: 30_f64.to_radians(),
        argument_of_latitude_rad: 40_f64.to_radians(),
        orbit_radius_m: Some(R0),
        ..Default::default()
    };
    c.space.electrodynamic = Some(ElectrodynamicConfig {
        dipole: Some(d),
        ..current
    });
    (c, d)
}

#[test]
fn val_edt_tilted_dipole_along_the_orbit_matches_the_dipole_formula() {
    let given = ElectrodynamicConfig {
        current_a: 2.5,
        ..Default::default()
    };
    let (c, d) = orbital_line(given);
    let p = Params::new(&c).unwrap();
    let mut y = Simulation::new(&c).unwrap().initial_state();
    shaken(&p, &mut y);
    let t = 1234.5;
    let (f, _) = lorentz_forces(&c, t, &y);
    // The forces the field at each element's midpoint gives: ½ I ℓ × B
    // to each end.
    let q = hill_axes(&d, t);
    let m = moment(&d, t);
    let field_at = |p: &Vector3<f64>| -> Vector3<f64> {
        let r = q * (p + Vector3::new(0.0, 0.0, R0));
        q.transpose() * dipole(&m, &r)
    };
    let nodes = p.nodes();
    let mut expect = vec![Vector3::zeros(); nodes];
    for e in 0..nodes - 1 {
        let (a, b) = (node(&y, e).0, node(&y, e + 1).0);
        let half = 0.5 * 2.5 * (b - a).cross(&field_at(&(0.5 * (a + b))));
        expect[e] += half;
        expect[e + 1] += half;
    }
    let mut worst: f64 = 0.0;
    for i in 1..nodes {
        // (the lead is fixed: its force is not seen in its acceleration)
        worst = worst.max((f[i] - expect[i]).norm() / expect[i].norm());
    }
    let b0 = field_at(&Vector3::zeros());
    eprintln!(
        "dipole at the station: |B| = {:.4e} T; worst relative force error {worst:.2e}",
        b0.norm()
    );
    assert!(worst < 1e-9, "{worst}");
    assert!(b0.norm() > 1.5e-5 && b0.norm() < 6e-5);

    // The default dipole is IGRF-13's degree 1 (Gauss coefficients,
    // B = −∇V, V = a (a/r)² [g₁⁰ cos θ + (g₁¹ cos φ + h₁¹ sin φ) sin θ]),
    // at points of the orbit (t = 0: ECEF = ECI).
    let (g10, g11, h11, a) = (-29404.8e-9, -1450.9e-9, 4652.5e-9, 6_371_200.0);
    let m0 = moment(&DipoleConfig::default(), 0.0);
    for u in [0.0_f64, 1.0, 2.0, 3.0, 4.0, 5.0] {
        let dd = DipoleConfig {
            argument_of_latitude_rad: u,
            ..d
        };
        let r = hill_axes(&dd, 0.0) * Vector3::new(0.0, 0.0, R0);
        let (rr, th, ph) = (r.norm(), (r.z / r.norm()).acos(), r.y.atan2(r.x));
        let k = (a / rr).powi(3);
        let s = g11 * ph.cos() + h11 * ph.sin();
        let br = 2.0 * k * (g10 * th.cos() + s * th.sin());
        let bt = k * (g10 * th.sin() - s * th.cos());
        let bp = k * (g11 * ph.sin() - h11 * ph.cos());
        let er = r / rr;
        let et = Vector3::new(th.cos() * ph.cos(), th.cos() * ph.sin(), -th.sin());
        let ep = Vector3::new(-ph.sin(), ph.cos(), 0.0);
        let gauss = br * er + bt * et + bp * ep;
        let model = tether_core::forces::geomagnetic::dipole_field_t(&m0, &r);
        let err = (model - gauss).norm() / gauss.norm();
        eprintln!(
            "u = {u}: |B| = {:.5e} T, against IGRF-13 degree 1: {err:.1e}",
            gauss.norm()
        );
        assert!(err < 3e-4, "{err}");
    }
}

#[test]
fn val_edt_dipole_emf_uses_the_velocity_relative_to_the_corotating_plasma() {
    let motional = ElectrodynamicConfig {
        circuit: Some(CircuitConfig {
            resistance_ohm: 500.0,
            contactor_voltage_v: 0.0,
            contactor_resistance_ohm: 0.0,
        }),
        ..Default::default()
    };
    let (c, d) = orbital_line(motional);
    let p = Params::new(&c).unwrap();
    let mut y = Simulation::new(&c).unwrap().initial_state();
    shaken(&p, &mut y);
    let t = 321.0;
    let (f, st) = lorentz_forces(&c, t, &y);
    // The inertial velocity of a Hill-frame point: d/dt [Q(t) (p + r₀ ẑ)],
    // the frame's rate by central differences; the plasma turns with the
    // Earth.
    let h = 1e-2;
    let q = hill_axes(&d, t);
    let dq = (hill_axes(&d, t + h) - hill_axes(&d, t - h)) / (2.0 * h);
    let m = moment(&d, t);
    let we = Vector3::new(0.0, 0.0, d.earth_rotation_rad_s);
    let mut emf = 0.0;
    let nodes = p.nodes();
    let mut v_rel = vec![Vector3::zeros(); nodes];
    for (i, vr) in v_rel.iter_mut().enumerate() {
        let (pi, vi) = node(&y, i);
        let rh = pi + Vector3::new(0.0, 0.0, R0);
        let r = q * rh;
        *vr = q.transpose() * (q * vi + dq * rh - we.cross(&r));
    }
    for e in 0..nodes - 1 {
        let (a, b) = (node(&y, e).0, node(&y, e + 1).0);
        let mid = 0.5 * (a + b) + Vector3::new(0.0, 0.0, R0);
        let bh = q.transpose() * dipole(&m, &(q * mid));
        emf += (0.5 * (v_rel[e] + v_rel[e + 1])).cross(&bh).dot(&(b - a));
    }
    let i = emf / 500.0;
    // The drag power relative to the plasma, from the forces on the free
    // nodes and the lead's share (fixed: ½ I ℓ₀ × B₀ from the first element).
    let (a, b) = (node(&y, 0).0, node(&y, 1).0);
    let f_lead = 0.5
        * st.current_a
        * (b - a).cross(
            &(q.transpose() * dipole(&m, &(q * (0.5 * (a + b) + Vector3::new(0.0, 0.0, R0))))),
        );
    let drag = -(f_lead.dot(&v_rel[0]) + (1..nodes).map(|k| f[k].dot(&v_rel[k])).sum::<f64>());
    eprintln!(
        "dipole EMF {} V (here {emf} V), I {} A, drag power {drag} W against I^2 R = {} W",
        st.emf_v, st.current_a, st.ohmic_power_w
    );
    assert!(emf.abs() > 50.0, "{emf}");
    assert!((st.emf_v - emf).abs() <= 1e-7 * emf.abs());
    assert!((st.current_a - i).abs() <= 1e-7 * i.abs());
    assert!((drag - st.ohmic_power_w).abs() <= 1e-6 * st.ohmic_power_w);
}

#[test]
fn val_edt_run_checkpointed_midway_resumes_bit_identical() {
    use tether_core::output::Recorder;
    use tether_core::sim::{Checkpoint, Run};
    use tether_core::RunOptions;
    let motional = ElectrodynamicConfig {
        circuit: Some(CircuitConfig {
            resistance_ohm: 300.0,
            contactor_voltage_v: 15.0,
            contactor_resistance_ohm: 40.0,
        }),
        ..Default::default()
    };
    let (mut c, _) = orbital_line(motional);
    c.follower.mass_kg = 50.0;
    c.solver.end_time_s = 60.0;
    c.solver.rtol = 1e-8;
    c.solver.atol = 1e-10;
    let sim = Simulation::new(&c).unwrap();
    let opts = RunOptions::with_output_rate(5.0).unwrap();
    let mut rec_ref = Recorder::default();
    let s_ref = sim.run(&opts, &mut rec_ref).unwrap();
    let mut run = sim.start(&opts, Recorder::default()).unwrap();
    run.step_to(23.4).unwrap();
    let bytes = run.checkpoint().to_bytes();
    let rec = run.into_observer();
    let ck = Checkpoint::from_bytes(&bytes).unwrap();
    let sim2 = Simulation::new(ck.config()).unwrap();
    let (s, r) = Run::resume(&sim2, &ck, rec).unwrap().finish().unwrap();
    let strip = |s: &tether_core::Summary| tether_core::Summary {
        wall_time_s: 0.0,
        ..s.clone()
    };
    assert_eq!(strip(&s), strip(&s_ref));
    assert!(s.electrodynamic.unwrap().drag_energy_j > 0.0);
    assert_eq!(r.time_s, rec_ref.time_s);
    assert_eq!(r.circuit, rec_ref.circuit);
    assert_eq!(r.follower, rec_ref.follower);
}
