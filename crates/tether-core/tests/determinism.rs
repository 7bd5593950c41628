//! Determinism: a run is a pure function of its configuration. The same
//! configuration gives bit-identical summaries (all but the wall-clock time)
//! and recordings, run after run and from several threads at once sharing
//! one `Simulation`; asking for output (or for more of it) does not change
//! the trajectory; and the right-hand side keeps no hidden state between
//! evaluations.
//!
//! The reference is exact equality of every f64 bit pattern (hashed with
//! FNV-1a over the bits, so NaN placeholders of unreleased beads compare
//! equal too).

use tether_core::deployment::initial_state;
use tether_core::integrator::{Dopri5, OdeSystem, StepOutcome, Stepper};
use tether_core::model::{EventKind, Params, TetherOde};
use tether_core::{Recorder, Simulation, Summary, SystemConfig};

/// FNV-1a over 64-bit words.
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn word(&mut self, w: u64) {
        for b in w.to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn f(&mut self, x: f64) {
        self.word(x.to_bits());
    }
    fn opt(&mut self, x: Option<f64>) {
        match x {
            Some(v) => {
                self.word(1);
                self.f(v);
            }
            None => self.word(0),
        }
    }
    fn fs(&mut self, xs: &[f64]) {
        self.word(xs.len() as u64);
        xs.iter().for_each(|&x| self.f(x));
    }
}

/// Every summary field except `wall_time_s`.
fn hash_summary(s: &Summary) -> u64 {
    let mut h = Fnv::new();
    h.opt(s.line_fully_out_time_s);
    h.opt(s.snatch_time_s);
    h.opt(s.snatch_load_n);
    h.f(s.max_tension_n);
    h.f(s.max_tension_time_s);
    h.word(s.max_tension_element as u64);
    h.f(s.max_follower_accel_g);
    h.f(s.max_line_out_rate_m_s);
    h.opt(s.time_to_steady_state_s);
    h.opt(s.lead_impact_time_s);
    h.opt(s.follower_impact_time_s);
    h.f(s.lead_range_m);
    h.f(s.follower_range_m);
    h.opt(s.untethered_lead_range_m);
    h.opt(s.lead_impact_deviation_m);
    h.word(s.beads_released as u64);
    h.f(s.end_time_s);
    h.word(s.steps_accepted);
    h.word(s.steps_rejected);
    h.word(s.rhs_evals);
    h.word(s.contacts as u64);
    h.opt(s.first_contact_time_s);
    h.opt(s.max_contact_force_n);
    h.f(s.time_in_contact_s);
    h.word(s.face_impacts as u64);
    h.opt(s.severance_time_s);
    h.word(s.beads_absorbed as u64);
    h.0
}

/// Every f64 of a recording, its events and step times.
fn hash_recording(r: &Recorder) -> u64 {
    let mut h = Fnv::new();
    h.fs(&r.time_s);
    for b in r.lead.iter().chain(&r.follower) {
        h.fs(&b.position_m);
        h.fs(&b.velocity_m_s);
        h.fs(&b.acceleration_m_s2);
    }
    h.fs(&r.line_out_m);
    h.fs(&r.line_out_rate_m_s);
    h.fs(&r.reel_resistance_n);
    h.fs(&r.tension_n);
    for p in &r.bead_position_m {
        h.fs(p);
    }
    for v in &r.bead_velocity_m_s {
        h.fs(v);
    }
    h.fs(&r.contact_force_n);
    for (i, c) in &r.contacts {
        h.word(*i as u64);
        h.word((c.id * 1000 + c.quad * 10 + c.edge) as u64);
        h.word(c.element as u64);
        h.fs(&c.point_m);
        h.fs(&c.force_n);
        h.word(u64::from(c.sliding));
    }
    h.fs(&r.max_tension_n);
    for &e in &r.max_tension_element {
        h.word(e as u64);
    }
    for e in &r.events {
        h.f(e.time_s);
        h.word(e.kind as u64);
        for b in e.detail.bytes() {
            h.word(u64::from(b));
        }
    }
    h.fs(&r.step_times_s);
    h.word(r.elements as u64);
    h.word(r.beads as u64);
    h.0
}

/// The nominal case cut down to run quickly in debug builds while going
/// through every phase of a deployment: separation, all bead releases, full
/// deployment, the snatch and the rebound.
fn config() -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = 10;
    c.solver.end_time_s = 8.0;
    c
}

fn run(sim: &Simulation) -> (u64, u64, Summary, Recorder) {
    let (s, r) = sim.run_recorded(50.0).unwrap();
    (hash_summary(&s), hash_recording(&r), s, r)
}

#[test]
fn same_config_twice_is_bit_identical() {
    let c = config();
    let (hs1, hr1, s1, r1) = run(&Simulation::new(&c).unwrap());
    let (hs2, hr2, s2, r2) = run(&Simulation::new(&c).unwrap());
    assert!(s1.line_fully_out_time_s.is_some() && s1.snatch_time_s.is_some());
    assert_eq!(
        Summary {
            wall_time_s: 0.0,
            ..s1.clone()
        },
        Summary {
            wall_time_s: 0.0,
            ..s2
        }
    );
    assert_eq!(r1.time_s.len(), r2.time_s.len());
    assert_eq!(hs1, hs2, "summaries differ");
    assert_eq!(hr1, hr2, "recordings differ");
    // The same Simulation run twice, too.
    let sim = Simulation::new(&c).unwrap();
    let (a, b) = (run(&sim), run(&sim));
    assert_eq!((a.0, a.1), (b.0, b.1));
    assert_eq!((a.0, a.1), (hs1, hr1));
    println!(
        "deterministic: {} steps, {} samples, summary hash {hs1:016x}, recording hash {hr1:016x}",
        s1.steps_accepted,
        r1.time_s.len()
    );
}

#[test]
fn four_threads_sharing_a_simulation_are_bit_identical() {
    let c = config();
    let sim = Simulation::new(&c).unwrap();
    let (hs, hr, _, _) = run(&sim);
    let results: Vec<(u64, u64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4)
            .map(|_| {
                scope.spawn(|| {
                    let (a, b, _, _) = run(&sim);
                    (a, b)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, r) in results.iter().enumerate() {
        assert_eq!(*r, (hs, hr), "thread {i} differs from the serial run");
    }
}

/// Output is observation only: the summary-only run and runs recorded at
/// 50 Hz and 100 Hz take the same steps and find the same events at the same
/// times, and the samples they share (every 100 Hz sample at an even index
/// is at the same time as a 50 Hz one: 1/50 = 2 × 1/100 exactly in binary)
/// are bit-identical. Extremes may differ (samples are extra observation
/// points), so they are not compared.
#[test]
fn output_rate_does_not_change_the_trajectory() {
    let c = config();
    let sim = Simulation::new(&c).unwrap();
    let only = sim.run_summary().unwrap();
    let (s50, r50) = sim.run_recorded(50.0).unwrap();
    let (s100, r100) = sim.run_recorded(100.0).unwrap();
    for (name, s) in [("50 Hz", &s50), ("100 Hz", &s100)] {
        assert_eq!(
            (s.steps_accepted, s.steps_rejected, s.rhs_evals),
            (only.steps_accepted, only.steps_rejected, only.rhs_evals),
            "{name}: step counts differ from the summary-only run"
        );
        assert_eq!(
            s.line_fully_out_time_s, only.line_fully_out_time_s,
            "{name}"
        );
        assert_eq!(s.snatch_time_s, only.snatch_time_s, "{name}");
        assert_eq!(
            s.lead_range_m.to_bits(),
            only.lead_range_m.to_bits(),
            "{name}"
        );
        assert_eq!(
            s.follower_range_m.to_bits(),
            only.follower_range_m.to_bits(),
            "{name}"
        );
    }
    assert_eq!(r50.events, r100.events);
    assert_eq!(r50.step_times_s, r100.step_times_s);
    for (k, &t) in r50.time_s.iter().enumerate() {
        let j = 2 * k;
        assert_eq!(t.to_bits(), r100.time_s[j].to_bits());
        assert_eq!(r50.follower[k], r100.follower[j], "follower state at {t}");
        assert_eq!(r50.lead[k], r100.lead[j], "lead state at {t}");
        assert_eq!(
            r50.line_out_m[k].to_bits(),
            r100.line_out_m[j].to_bits(),
            "line out at {t}"
        );
    }
}

/// The right-hand side is a function of (t, y) and the discrete mode only:
/// evaluating it at another state in between, or on a fresh model, gives the
/// same bits. (A cache or scratch value that leaked from one evaluation into
/// the next would make results depend on who else called it — the output
/// sampler, the event locator.) Checked at the state of a pop-out run in
/// mid-deployment, with air, after several bead releases.
#[test]
fn rhs_has_no_hidden_state() {
    let mut c = config();
    c.solver.end_time_s = 3.5;
    let p = Params::new(&c).unwrap();
    let mut ode = TetherOde::new(&p);
    let y0 = initial_state(&p).unwrap();
    let method = Dopri5::new(1e-6, 1e-6).unwrap();
    let mut st = Stepper::new(&method, &mut ode, 0.0, &y0, c.solver.end_time_s).unwrap();
    let mut checked = 0;
    let mut prev: Option<(f64, Vec<f64>)> = None;
    loop {
        let outcome = st.step(&mut ode).unwrap();
        let (t, y) = (st.t(), st.y().to_vec());
        if let Some((t_old, y_old)) = &prev {
            let mut d1 = vec![0.0; y.len()];
            let mut d2 = vec![0.0; y.len()];
            let mut d3 = vec![0.0; y.len()];
            ode.rhs(t, &y, &mut d1);
            ode.rhs(*t_old, y_old, &mut d2);
            ode.rhs(t, &y, &mut d3);
            let mut fresh = TetherOde::new(&p);
            fresh.mode = ode.mode.clone();
            fresh.rebuild_events();
            let mut d4 = vec![f64::NAN; y.len()];
            fresh.rhs(t, &y, &mut d4);
            let bits = |d: &[f64]| d.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&d1),
                bits(&d3),
                "rhs changed after another evaluation at t = {t}"
            );
            assert_eq!(
                bits(&d1),
                bits(&d4),
                "rhs differs on a fresh model at t = {t}"
            );
            checked += 1;
        }
        prev = Some((t, y.clone()));
        match outcome {
            StepOutcome::Accepted => {}
            StepOutcome::Finished => break,
            StepOutcome::Event { index, t } => {
                let mut y = st.y().to_vec();
                match ode.active_events()[index] {
                    EventKind::Release(j) => {
                        tether_core::deployment::release_bead(&p, &mut y, j);
                        ode.mode.released += 1;
                    }
                    other => panic!("unexpected event {other:?}"),
                }
                ode.rebuild_events();
                st.restart(&mut ode, t, &y).unwrap();
                prev = None;
            }
        }
    }
    println!(
        "rhs purity: {checked} states checked, {} beads released",
        ode.mode.released
    );
    assert!(ode.mode.released >= 3 && checked > 50);
}

/// A space run with edge contacts (made, sliding, released), face impacts,
/// an applied force and a severance: the contact state committed between
/// steps must not make a run depend on anything but its configuration.
fn space_config() -> SystemConfig {
    use tether_core::atmosphere::Atmosphere;
    use tether_core::config::{
        AppliedForceConfig, Damping, Deployment, EndMotion, ForceTarget, QuadConfig,
        SeveranceConfig,
    };
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.ground = false;
    c.lead.motion = EndMotion::Fixed;
    c.initial.lead_position_m = [0.0; 3];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = Some([5.0, 0.4, 0.0]);
    c.deployment = Deployment::FullyDeployed {
        direction: Some([0.0, 0.0, -1.0]),
    };
    c.follower.mass_kg = 1.0;
    c.tether.length_m = 2.0;
    c.tether.linear_density_kg_m = 0.01;
    c.tether.axial_stiffness_n = 2e3;
    c.tether.beads = 4;
    c.tether.damping = Damping::Ratio { ratio: 0.05 };
    c.solver.end_time_s = 2.0;
    c.space.quads.push(QuadConfig {
        name: "panel".into(),
        corners_m: vec![
            [0.8, -1.0, -0.6],
            [2.0, -1.0, -0.6],
            [2.0, 1.0, -0.6],
            [0.8, 1.0, -0.6],
        ],
        thickness_m: 0.005,
        friction: 0.3,
        restitution: 0.5,
    });
    c.space.applied_forces.push(AppliedForceConfig {
        target: ForceTarget::Bead(2),
        force_n: [0.0, 0.5, 0.0],
        start_s: 0.2,
        end_s: 0.4,
    });
    c.space.severance = Some(SeveranceConfig {
        element: Some(2),
        time_s: Some(1.5),
        breaking_load_n: None,
        on_contact: false,
        proximity_m: None,
        delay_s: 0.0,
    });
    c
}

#[test]
fn space_run_with_contacts_is_bit_identical_across_threads() {
    let c = space_config();
    let sim = Simulation::new(&c).unwrap();
    let (hs, hr, s, _) = run(&sim);
    assert!(s.contacts >= 1, "the space case must make contact: {s:?}");
    assert_eq!(s.severance_time_s, Some(1.5));
    let results: Vec<(u64, u64)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..4)
            .map(|_| {
                scope.spawn(|| {
                    let (a, b, _, _) = run(&sim);
                    (a, b)
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, r) in results.iter().enumerate() {
        assert_eq!(*r, (hs, hr), "thread {i} differs from the serial run");
    }
    let again = run(&Simulation::new(&c).unwrap());
    assert_eq!((again.0, again.1), (hs, hr), "a fresh Simulation differs");
}

#[test]
fn space_output_rate_does_not_change_the_trajectory() {
    let mut c = space_config();
    // A slack drop onto the panel too, so a node comes to rest on a face.
    c.initial.follower_velocity_m_s = Some([4.0, 0.3, 0.0]);
    let sim = Simulation::new(&c).unwrap();
    let (_, a) = sim.run_recorded(20.0).unwrap();
    let (_, b) = sim.run_recorded(64.0).unwrap();
    let summary_only = sim.run_summary().unwrap();
    assert_eq!(a.step_times_s, b.step_times_s, "step times differ");
    assert_eq!(a.events, b.events, "events differ");
    assert_eq!(
        summary_only.steps_accepted as usize,
        a.step_times_s.len(),
        "the summary-only run took other steps"
    );
}
