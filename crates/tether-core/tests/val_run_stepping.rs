//! The steppable run ([`tether_core::Run`]): stepping to any times,
//! checkpointing and resuming give the results of the run that goes straight
//! through, bit for bit; the host's inputs act as the physics says; bad
//! requests and corrupt checkpoints are errors, never panics.
//!
//! Independent references: the uninterrupted run (for stepping and
//! checkpoints: the same steps must be taken, so every bit must agree), the
//! impulse–momentum law (an external force changes the system's momentum by
//! its impulse), the kinematics of a prescribed end, and the reel's
//! equilibrium (a brake above the exit tension stops the reel).

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Damping, Deployment, EndMotion};
use tether_core::model::TetherOde;
use tether_core::output::{EventName, NoOutput, Recorder};
use tether_core::reel::ReelMode;
use tether_core::sim::{Checkpoint, CheckpointError, Run, RunError};
use tether_core::{RunOptions, SimError, Simulation, Summary, SystemConfig};

/// The nominal drop cut down to 20 beads and 12 s: separation, pop-out
/// releases, full deployment, the snatch and the tow.
fn drop_config() -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 20;
    c.solver.end_time_s = 12.0;
    c
}

fn opts() -> RunOptions {
    RunOptions::with_output_rate(50.0).unwrap()
}

/// Exact bytes of a summary (wall time excluded) and a recording: f64s by
/// their bits, so NaN (beads not yet released) compares too.
fn bits(s: &Summary, r: &Recorder) -> (Vec<u8>, Vec<u8>) {
    let s = Summary {
        wall_time_s: 0.0,
        ..s.clone()
    };
    (
        postcard::to_allocvec(&s).unwrap(),
        postcard::to_allocvec(r).unwrap(),
    )
}

fn straight(sim: &Simulation) -> (Summary, Recorder) {
    let mut rec = Recorder::default();
    let s = sim.run(&opts(), &mut rec).unwrap();
    (s, rec)
}

/// Beads released at the run's time (released beads have finite positions).
fn released_beads<O: tether_core::Observer>(run: &Run<'_, O>) -> usize {
    let p = run.positions_m();
    p[1..p.len() - 1]
        .iter()
        .filter(|x| x[0].is_finite())
        .count()
}

#[test]
fn checkpoint_mid_pop_out_resumes_bit_identical() {
    let c = drop_config();
    let sim = Simulation::new(&c).unwrap();
    let (s_ref, r_ref) = straight(&sim);
    assert!(s_ref.snatch_time_s.is_some() && s_ref.line_fully_out_time_s.is_some());

    let mut run = sim.start(&opts(), Recorder::default()).unwrap();
    // Into the pop-out, between bead releases.
    run.step_to(0.9).unwrap();
    let released = released_beads(&run);
    assert!(
        released > 0 && released < c.tether.beads,
        "checkpoint mid pop-out: {released} of {} beads out",
        c.tether.beads
    );
    let bytes = run.checkpoint().to_bytes();
    let rec = run.into_observer();

    // A fresh simulation from the checkpoint alone.
    let ck = Checkpoint::from_bytes(&bytes).unwrap();
    assert_eq!(ck.time_s(), 0.9);
    let sim2 = Simulation::new(ck.config()).unwrap();
    let (s, r) = Run::resume(&sim2, &ck, rec).unwrap().finish().unwrap();
    assert_eq!(bits(&s, &r), bits(&s_ref, &r_ref), "resumed run differs");
    println!(
        "checkpoint at 0.9 s ({released} beads out, {} bytes): resumed run bit-identical \
         ({} steps, {} samples, snatch load {:.1} N)",
        bytes.len(),
        s.steps_accepted,
        r.time_s.len(),
        s.snatch_load_n.unwrap()
    );
}

#[test]
fn checkpoints_at_many_times_resume_bit_identical() {
    let c = drop_config();
    let sim = Simulation::new(&c).unwrap();
    let (s_ref, _) = straight(&sim);
    let (want, _) = bits(&s_ref, &Recorder::default());
    // Checkpoint, resume and chain again at several times across all phases.
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    for &t in &[0.0, 0.0, 0.31, 1.7, 4.05, 6.0, 6.2, 9.99, 12.0] {
        run.step_to(t).unwrap();
        let ck = Checkpoint::from_bytes(&run.checkpoint().to_bytes()).unwrap();
        run = Run::resume(&sim, &ck, NoOutput).unwrap();
    }
    assert!(run.is_finished());
    let (s, _) = run.finish().unwrap();
    let (got, _) = bits(&s, &Recorder::default());
    assert_eq!(got, want);
}

#[test]
fn stepped_to_100_irregular_times_matches_straight_run() {
    let c = drop_config();
    let sim = Simulation::new(&c).unwrap();
    let (s_ref, r_ref) = straight(&sim);
    let mut run = sim.start(&opts(), Recorder::default()).unwrap();
    // 100 irregular times: a fixed pseudo-random sequence of gaps.
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut gaps = Vec::new();
    for _ in 0..100 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        gaps.push((x >> 11) as f64 / (1u64 << 53) as f64 + 1e-3);
    }
    let total: f64 = gaps.iter().sum();
    let mut t = 0.0;
    let mut last_time = 0.0;
    for g in &gaps {
        t = (t + g * c.solver.end_time_s / total).min(c.solver.end_time_s);
        run.step_to(t).unwrap();
        assert_eq!(run.time_s(), t);
        // Reading the state does not change the run.
        let p = run.positions_m();
        let v = run.velocities_m_s();
        let tn = run.tensions_n();
        assert_eq!(p.len(), c.tether.beads + 2);
        assert_eq!(v.len(), c.tether.beads + 2);
        assert_eq!(tn.len(), c.tether.beads + 1);
        assert!(tn.iter().all(|x| x.is_finite() && *x >= 0.0));
        assert!(run.time_s() >= last_time);
        last_time = run.time_s();
    }
    let (s, r) = run.finish().unwrap();
    assert_eq!(bits(&s, &r), bits(&s_ref, &r_ref), "stepped run differs");
}

/// The state read inside a step is the dense output: at a sample time it
/// equals the sample the straight run recorded.
#[test]
fn state_read_between_steps_equals_the_recorded_sample() {
    let c = drop_config();
    let sim = Simulation::new(&c).unwrap();
    let (_, r_ref) = straight(&sim);
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    for k in [37usize, 120, 333, 598] {
        let t = r_ref.time_s[k];
        run.step_to(t).unwrap();
        let p = run.positions_m();
        let v = run.velocities_m_s();
        assert_eq!(p[0], r_ref.lead[k].position_m, "lead position at {t} s");
        assert_eq!(v[c.tether.beads + 1], r_ref.follower[k].velocity_m_s);
        let reel = run.reel();
        assert_eq!(reel.line_out_m, r_ref.line_out_m[k]);
        let tn = run.tensions_n();
        let tmax = tn.iter().cloned().fold(0.0, f64::max);
        assert_eq!(tmax, r_ref.max_tension_n[k], "max tension at {t} s");
    }
}

/// A free line in vacuum without gravity: the internal forces cancel, so the
/// system's momentum changes exactly by the external impulse F·Δt.
#[test]
fn val_external_force_changes_momentum_by_its_impulse() {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.gravity_m_s2 = 0.0;
    c.environment.ground = false;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([-1.0, 0.0, 0.0]),
    };
    c.tether.damping = Damping::Ratio { ratio: 0.05 };
    c.tether.beads = 8;
    c.tether.length_m = 50.0;
    c.initial.separation_time_s = 0.0;
    c.initial.lead_position_m = [0.0; 3];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = None;
    c.solver.end_time_s = 2.0;
    let sim = Simulation::new(&c).unwrap();
    let ode = TetherOde::new(sim.params());
    let n = c.tether.beads + 1;
    let momentum = |v: &[[f64; 3]]| {
        let mut p = [0.0; 3];
        for (i, vi) in v.iter().enumerate() {
            let m = ode.node_mass(i, c.tether.length_m);
            for k in 0..3 {
                p[k] += m * vi[k];
            }
        }
        p
    };
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    run.step_to(0.3).unwrap();
    let p0 = momentum(&run.velocities_m_s());
    let f = [-120.0, -40.0, 75.0];
    run.set_external_force(n, f).unwrap();
    assert_eq!(run.external_force_n(n).unwrap(), f);
    run.step_to(0.8).unwrap();
    run.set_external_force(n, [0.0; 3]).unwrap();
    run.step_to(1.5).unwrap();
    let p1 = momentum(&run.velocities_m_s());
    let scale: f64 = f.iter().map(|x| x * x).sum::<f64>().sqrt() * 0.5;
    for k in 0..3 {
        let want = p0[k] + f[k] * 0.5;
        assert!(
            (p1[k] - want).abs() < 1e-7 * scale,
            "momentum[{k}] {} kg m/s, expected {want} (impulse {})",
            p1[k],
            f[k] * 0.5
        );
    }
    // The follower was pulled away from the lead (it trails at −x): the
    // line stretched and carried the pull to the lead.
    let v = run.velocities_m_s();
    assert!(v[0][0] < 0.0, "lead pulled back by the line: {:?}", v[0]);
}

/// A prescribed end moves at the velocity set, from the time it is set.
#[test]
fn val_prescribed_end_moves_at_the_velocity_set() {
    let mut c = drop_config();
    let v1 = [60.0, 0.0, -1.0];
    c.lead.motion = EndMotion::PrescribedVelocity { velocity_m_s: v1 };
    c.initial.lead_velocity_m_s = v1;
    let sim = Simulation::new(&c).unwrap();
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    run.step_to(2.0).unwrap();
    let x0 = run.positions_m()[0];
    let v2 = [40.0, 5.0, 2.0];
    run.set_end_velocity(0, v2).unwrap();
    run.step_to(3.5).unwrap();
    let x1 = run.positions_m()[0];
    for k in 0..3 {
        let want = x0[k] + v2[k] * 1.5;
        assert!(
            (x1[k] - want).abs() < 1e-9 * (1.0 + want.abs()),
            "lead position[{k}] {} m, expected {want} m",
            x1[k]
        );
    }
    assert_eq!(run.velocities_m_s()[0], v2);
    // Only a prescribed end can be driven.
    let n = c.tether.beads + 1;
    assert!(matches!(
        run.set_end_velocity(n, v2),
        Err(SimError::Run(RunError::InvalidInput { .. }))
    ));
}

/// A brake above the exit tension stops the reel (event reel-stall); taken
/// off, the reel runs again at once (reel-restart).
#[test]
fn val_reel_brake_set_between_steps_stops_the_reel() {
    let c = drop_config();
    let sim = Simulation::new(&c).unwrap();
    let mut run = sim
        .start(&RunOptions::default(), Recorder::default())
        .unwrap();
    run.step_to(1.5).unwrap();
    let before = run.reel();
    assert_eq!(before.mode, ReelMode::Running);
    assert!(before.rate_m_s > 10.0, "paying out: {before:?}");
    run.set_reel_resistance(Some(1e7)).unwrap();
    run.step_to(2.5).unwrap();
    let held = run.reel();
    assert_eq!(held.mode, ReelMode::Stalled, "{held:?}");
    assert_eq!(held.rate_m_s, 0.0);
    let stall_t = run
        .observer()
        .events
        .iter()
        .find(|e| e.kind == EventName::ReelStall)
        .map(|e| e.time_s)
        .expect("a reel-stall event");
    assert!(stall_t > 1.5 && stall_t < 2.5, "stalled at {stall_t} s");
    run.step_to(3.0).unwrap();
    assert_eq!(
        run.reel().line_out_m,
        held.line_out_m,
        "held line does not move"
    );
    run.set_reel_resistance(None).unwrap();
    assert!(run
        .observer()
        .events
        .iter()
        .any(|e| e.kind == EventName::ReelRestart && e.time_s == 3.0));
    run.step_to(3.5).unwrap();
    assert!(run.reel().line_out_m > held.line_out_m, "pays out again");
}

#[test]
fn bad_requests_are_errors() {
    let c = drop_config();
    let sim = Simulation::new(&c).unwrap();
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    run.step_to(1.0).unwrap();
    for t in [0.5, f64::NAN, 12.5, f64::INFINITY] {
        let e = run.step_to(t).unwrap_err();
        assert!(
            matches!(e, SimError::Run(RunError::TimeOutOfRange { .. })),
            "{e}"
        );
        assert!(e.to_string().contains("simulation.end_time"), "{e}");
    }
    let e = run.set_external_force(99, [1.0, 0.0, 0.0]).unwrap_err();
    assert!(e.to_string().contains("node 99"), "{e}");
    let e = run.set_external_force(3, [f64::NAN, 0.0, 0.0]).unwrap_err();
    assert!(e.to_string().contains("bead 3"), "{e}");
    let e = run.set_reel_resistance(Some(-1.0)).unwrap_err();
    assert!(e.to_string().contains("reel resistance = -1 N"), "{e}");
    assert_eq!(
        run.time_s(),
        1.0,
        "failed requests leave the run where it was"
    );
    run.step_to(12.0).unwrap();
    assert!(run.is_finished());
    assert!(matches!(
        run.set_external_force(0, [1.0, 0.0, 0.0]),
        Err(SimError::Run(RunError::Finished { .. }))
    ));
}

#[test]
fn corrupt_or_foreign_checkpoints_are_errors() {
    let c = drop_config();
    let sim = Simulation::new(&c).unwrap();
    let mut run = sim.start(&RunOptions::default(), NoOutput).unwrap();
    run.step_to(2.0).unwrap();
    let bytes = run.checkpoint().to_bytes();
    assert_eq!(
        Checkpoint::from_bytes(b"not a checkpoint").unwrap_err(),
        CheckpointError::NotACheckpoint
    );
    let mut v2 = bytes.clone();
    v2[8] = 99;
    assert!(matches!(
        Checkpoint::from_bytes(&v2),
        Err(CheckpointError::Version { found: 99, .. })
    ));
    // Every truncation is an error, never a panic.
    for len in (0..bytes.len()).step_by(97) {
        assert!(
            Checkpoint::from_bytes(&bytes[..len]).is_err(),
            "truncated at {len}"
        );
    }
    let mut long = bytes.clone();
    long.push(0);
    assert!(matches!(
        Checkpoint::from_bytes(&long),
        Err(CheckpointError::Corrupt(_))
    ));
    // Resumed on another configuration.
    let mut other = c.clone();
    other.tether.axial_stiffness_n *= 2.0;
    let sim2 = Simulation::new(&other).unwrap();
    let ck = Checkpoint::from_bytes(&bytes).unwrap();
    assert!(matches!(
        Run::resume(&sim2, &ck, NoOutput),
        Err(SimError::Checkpoint(CheckpointError::OtherConfiguration))
    ));
}
