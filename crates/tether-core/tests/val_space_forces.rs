//! Validation of the space-tether forces and operations against closed
//! forms: the electrodynamic force sums to `I L × B`, an applied force
//! delivers the impulse `F Δt`, a rate retrieval hauls line in linearly and
//! absorbs one bead per element length, and a severed end flies free.

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{
    AppliedForceConfig, Damping, Deployment, ElectrodynamicConfig, EndMotion, ForceTarget,
    RetrievalConfig, RetrievalLaw, SeveranceConfig,
};
use tether_core::integrator::OdeSystem;
use tether_core::model::{Params, TetherOde};
use tether_core::{EventName, Simulation, SystemConfig};

/// A straight, unstretched line along +x in empty space (no gravity, no air).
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

/// Σ m_i a_i over every node from one right-hand-side evaluation, N.
fn total_force(c: &SystemConfig) -> [f64; 3] {
    let p = Params::new(c).unwrap();
    let sim = Simulation::new(c).unwrap();
    let y = sim.initial_state();
    let mut ode = TetherOde::new(&p);
    let mut d = vec![0.0; y.len()];
    ode.rhs(0.0, &y, &mut d);
    let mut f = [0.0; 3];
    for i in 0..p.nodes() {
        let m = ode.node_mass(i, c.tether.length_m);
        for k in 0..3 {
            f[k] += m * d[6 * i + 3 + k];
        }
    }
    f
}

#[test]
fn val_electrodynamic_force_sums_to_current_times_length_cross_field() {
    // Lorentz force on a straight current-carrying line: F = I L × B, with L
    // the vector from the lead to the follower (the current's direction).
    let mut c = free_line(8);
    let (i_a, b_t) = (3.0, [0.0, 2e-5, 5e-5]);
    c.space.electrodynamic = Some(ElectrodynamicConfig {
        current_a: i_a,
        magnetic_field_t: b_t,
        ..Default::default()
    });
    let f = total_force(&c);
    let l = [10.0, 0.0, 0.0];
    let expect = [
        i_a * (l[1] * b_t[2] - l[2] * b_t[1]),
        i_a * (l[2] * b_t[0] - l[0] * b_t[2]),
        i_a * (l[0] * b_t[1] - l[1] * b_t[0]),
    ];
    for k in 0..3 {
        assert!(
            (f[k] - expect[k]).abs() <= 1e-12 * 1e-3_f64.max(expect[k].abs()),
            "component {k}: {} N against I L x B = {} N",
            f[k],
            expect[k]
        );
    }
}

#[test]
fn val_applied_force_delivers_its_impulse() {
    // Momentum theorem: a free system in empty space gains exactly F Δt.
    let mut c = free_line(6);
    let force = [0.3, -0.2, 0.5];
    let (t0, t1) = (0.25, 0.75);
    c.space.applied_forces.push(AppliedForceConfig {
        target: ForceTarget::Bead(3),
        force_n: force,
        start_s: t0,
        end_s: t1,
    });
    c.solver.end_time_s = 1.5;
    let sim = Simulation::new(&c).unwrap();
    let (_, rec) = sim.run_recorded(10.0).unwrap();
    let bead_mass = sim.params().chain.bead_mass_kg;
    let k = rec.time_s.len() - 1;
    assert!((rec.time_s[k] - 1.5).abs() < 1e-12);
    let beads = c.tether.beads;
    let mut p = [0.0; 3];
    for (j, pj) in p.iter_mut().enumerate() {
        *pj += c.lead.mass_kg * rec.lead[k].velocity_m_s[j]
            + c.follower.mass_kg * rec.follower[k].velocity_m_s[j];
        for b in 0..beads {
            *pj += bead_mass * rec.bead_velocity_m_s[k * beads + b][j];
        }
    }
    for j in 0..3 {
        let expect = force[j] * (t1 - t0);
        assert!(
            (p[j] - expect).abs() < 1e-9,
            "momentum {j}: {} N s against F dt = {expect} N s",
            p[j]
        );
    }
}

#[test]
fn val_rate_retrieval_hauls_in_linearly_and_absorbs_a_bead_per_element() {
    // s(t) = L − v (t − t0) exactly; a bead is absorbed when the exit element
    // has shrunk to half the shortest exit length l_min / 2, i.e. the k-th at
    // t0 + (l_0 − l_min/2 + (k − 1) l) / v (l_0 the first, shorter element).
    let mut c = free_line(5);
    c.lead.motion = EndMotion::Fixed;
    let (v, t0, stop) = (0.8, 0.2, 1.0);
    c.space.retrieval = Some(RetrievalConfig {
        start_time_s: t0,
        law: RetrievalLaw::Rate { rate_m_s: v },
        stop_line_out_m: stop,
    });
    c.solver.end_time_s = 14.0;
    let sim = Simulation::new(&c).unwrap();
    let (s, rec) = sim.run_recorded(20.0).unwrap();
    let chain = &sim.params().chain;
    let l = c.tether.length_m;
    for (t, lo) in rec.time_s.iter().zip(&rec.line_out_m) {
        let expect = if *t <= t0 {
            l
        } else {
            (l - v * (t - t0)).max(stop)
        };
        assert!(
            (lo - expect).abs() < 1e-9,
            "t {t}: line out {lo} against {expect}"
        );
    }
    let l_min = c.solver.exit_min_length_fraction * chain.interior_length_m;
    let absorbed: Vec<f64> = rec
        .events
        .iter()
        .filter(|e| e.kind == EventName::BeadAbsorbed)
        .map(|e| e.time_s)
        .collect();
    // Line hauled in: L − stop = 9 m; beads reached: every bead whose
    // absorption point lies before the stop.
    let mut expect = Vec::new();
    let mut exit = chain.rest_length_m[0];
    let mut hauled_at_absorb = exit - 0.5 * l_min;
    for k in 1..chain.elements {
        if hauled_at_absorb > l - stop {
            break;
        }
        expect.push(t0 + hauled_at_absorb / v);
        exit = chain.rest_length_m[k];
        hauled_at_absorb += exit;
    }
    assert_eq!(absorbed.len(), expect.len(), "{absorbed:?} vs {expect:?}");
    for (a, e) in absorbed.iter().zip(&expect) {
        assert!((a - e).abs() < 1e-9, "absorbed at {a} s against {e} s");
    }
    assert_eq!(s.beads_absorbed, expect.len());
    assert!(rec
        .events
        .iter()
        .any(|e| e.kind == EventName::RetrievalStop));
}

#[test]
fn val_severed_follower_flies_free() {
    // After the last element is cut, nothing acts on the follower in empty
    // space: its velocity stays what it was at the cut.
    let mut c = free_line(4);
    c.lead.motion = EndMotion::Fixed;
    c.initial.follower_velocity_m_s = Some([0.0, 1.0, 0.0]);
    c.space.severance = Some(SeveranceConfig {
        element: Some(5),
        time_s: Some(0.6),
        breaking_load_n: None,
        on_contact: false,
        proximity_m: None,
        delay_s: 0.0,
    });
    c.solver.end_time_s = 1.5;
    let sim = Simulation::new(&c).unwrap();
    let (s, rec) = sim.run_recorded(20.0).unwrap();
    assert_eq!(s.severance_time_s, Some(0.6));
    let after: Vec<usize> = (0..rec.time_s.len())
        .filter(|&i| rec.time_s[i] > 0.6 + 1e-9)
        .collect();
    let v0 = rec.follower[after[0]].velocity_m_s;
    for &i in &after {
        let v = rec.follower[i].velocity_m_s;
        for k in 0..3 {
            assert!(
                (v[k] - v0[k]).abs() < 1e-12,
                "t {}: {v:?} vs {v0:?}",
                rec.time_s[i]
            );
        }
        assert_eq!(
            rec.tension_n[i * 5 + 4],
            0.0,
            "the cut element carries no tension"
        );
    }
    // Before the cut the line was pulling it round (its velocity turned).
    assert!(rec.follower[after[0]].velocity_m_s[0] < -1e-3);
}

#[test]
fn val_a_line_hauled_beyond_twice_its_length_stops_the_run() {
    // Both ends held, the reel hauls in: the line's strain passes 100 %
    // (tension > EA) when a bit more than half the line is in — the linear
    // elastic model's range ends there and the run stops with a named error
    // rather than report such loads.
    let mut c = free_line(4);
    c.lead.motion = EndMotion::Fixed;
    c.follower.motion = EndMotion::Fixed;
    let v = 1.0;
    c.space.retrieval = Some(RetrievalConfig {
        start_time_s: 0.0,
        law: RetrievalLaw::Rate { rate_m_s: v },
        stop_line_out_m: 0.5,
    });
    c.solver.end_time_s = 9.0;
    let err = Simulation::new(&c).unwrap().run_summary().unwrap_err();
    match err {
        tether_core::SimError::StrainLimit {
            time_s,
            tension_n,
            ea_n,
            ..
        } => {
            assert!(tension_n > ea_n);
            // Line out s(t) = L − v t and the line stays straight between
            // its fixed ends, so its mean strain L/s − 1 passes 1 at
            // s = L/2, t = 5 s; the stretch waves launched by the haul make
            // the local strain lead the mean by up to ~10 %.
            assert!(
                time_s > 4.5 && time_s <= 5.0 + 1e-9,
                "stopped at {time_s} s"
            );
        }
        other => panic!("expected the strain limit, got {other}"),
    }
}
