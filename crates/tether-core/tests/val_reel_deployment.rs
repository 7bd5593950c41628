//! Validation of the reel and of pop-out deployment against the model's
//! defining laws (Frost 1999, eqs. 21–24 and the release rule) and the
//! thesis' stated behaviour: the reel locks at s = L, bead releases are
//! ordered and keep the elastic force, the rate law caps the line-out rate,
//! the line-out law is zero below its threshold, friction stalls the reel,
//! mass is conserved through the releases, and the bodies move as one until
//! separation.

use tether_core::atmosphere::Atmosphere;
use tether_core::config::Damping;
use tether_core::deployment::{initial_state, release_bead};
use tether_core::drag_table::DragTable;
use tether_core::integrator::{Dopri5, MethodKind, OdeSystem, StepOutcome, Stepper};
use tether_core::model::{EventKind, Params, TetherOde};
use tether_core::reel::{ReelMode, ResistanceLaw};
use tether_core::units::{FOOT_M, POUND_FORCE_N};
use tether_core::{EventName, Recorder, Simulation, SystemConfig};

/// The nominal case with `beads` beads and end time `t_end`.
fn nominal(beads: usize, t_end: f64) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = beads;
    c.solver.end_time_s = t_end;
    c
}

fn events(rec: &Recorder, kind: EventName) -> Vec<&tether_core::Event> {
    rec.events.iter().filter(|e| e.kind == kind).collect()
}

// ------------------------------------------------------- (a) reel locks at L

/// No resistance: the follower (ballistic coefficient m/(Cd A) 50 times the
/// lead's) is held back by drag and pulls the line off a free reel. When s
/// reaches L the reel must lock: a line-fully-out event, and from then on
/// s = L exactly and s' = 0 exactly (not approximately: the lock is a state
/// reset). Before it s < L, s never decreases (a free reel driven by a
/// tension >= 0 cannot wind in) and never overshoots L.
#[test]
fn val_reel_locks_exactly_at_full_length() {
    let c = nominal(5, 8.0);
    let l = c.tether.length_m;
    let (summary, rec) = Simulation::new(&c).unwrap().run_recorded(50.0).unwrap();
    let full = events(&rec, EventName::LineFullyOut);
    assert_eq!(full.len(), 1, "{:?}", rec.events);
    let t_lock = full[0].time_s;
    assert_eq!(summary.line_fully_out_time_s, Some(t_lock));
    println!("lock at {t_lock:.4} s");
    let mut prev = 0.0;
    let mut after = 0;
    for (k, &t) in rec.time_s.iter().enumerate() {
        let (s, rate) = (rec.line_out_m[k], rec.line_out_rate_m_s[k]);
        assert!(s <= l, "line out {s} > L {l} at {t}");
        assert!(s >= prev, "line out decreased at {t}: {prev} -> {s}");
        assert!(rate >= 0.0, "negative line-out rate {rate} at {t}");
        prev = s;
        if t > t_lock {
            after += 1;
            assert_eq!(s, l, "line out after lock at {t}");
            assert_eq!(rate, 0.0, "rate after lock at {t}");
            assert_eq!(rec.reel_resistance_n[k], 0.0);
        } else if t < t_lock {
            assert!(s < l, "full before lock at {t}");
        }
    }
    assert!(after > 10);
    // A locked reel: line out and its rate never change again, even through
    // the snatch and the rebound that follow.
    assert!(
        events(&rec, EventName::Snatch).len() == 1,
        "{:?}",
        rec.events
    );
}

// ----------------------------------------------- (b, f) pop-out bead release

/// What was measured at one release.
struct Release {
    bead: usize,
    t: f64,
    before: f64,
    after_exit: f64,
    after_new: f64,
    exit_rest_after: f64,
    mass: f64,
}

/// Drives a pop-out run with the engine's integrator directly (to see the
/// state just before and after each release) until the line is fully out.
fn drive_pop_out(c: &SystemConfig) -> (Vec<Release>, f64, f64) {
    let p = Params::new(c).unwrap();
    let n = p.chain.elements;
    let r = p.reel_index();
    let mut ode = TetherOde::new(&p);
    let y0 = initial_state(&p).unwrap();
    let method = Dopri5::new(c.solver.rtol, c.solver.atol).unwrap();
    let mut st = Stepper::new(&method, &mut ode, 0.0, &y0, c.solver.end_time_s).unwrap();
    let mut dy = vec![0.0; y0.len()];
    let total_mass = |ode: &TetherOde<'_>, s: f64| -> f64 {
        (0..=n)
            .filter(|&i| ode.is_released(i))
            .map(|i| ode.node_mass(i, s))
            .sum()
    };
    let mut out = Vec::new();
    let mut worst_mass = 0.0f64;
    let expected_mass =
        c.lead.mass_kg + c.follower.mass_kg + c.tether.linear_density_kg_m * c.tether.length_m;
    loop {
        match st.step(&mut ode).unwrap() {
            StepOutcome::Accepted => {
                let m = total_mass(&ode, st.y()[r]);
                worst_mass = worst_mass.max((m - expected_mass).abs() / expected_mass);
            }
            StepOutcome::Finished => panic!("line not fully out by the end time"),
            StepOutcome::Event { index, t } => match ode.active_events()[index] {
                EventKind::Release(j) => {
                    let mut y = st.y().to_vec();
                    ode.rhs(t, &y, &mut dy);
                    let before = ode.tensions()[0];
                    release_bead(&p, &mut y, j);
                    ode.mode.released += 1;
                    ode.rebuild_events();
                    ode.rhs(t, &y, &mut dy);
                    let mass = total_mass(&ode, y[r]);
                    worst_mass = worst_mass.max((mass - expected_mass).abs() / expected_mass);
                    out.push(Release {
                        bead: j,
                        t,
                        before,
                        after_exit: ode.tensions()[0],
                        after_new: ode.tensions()[j],
                        exit_rest_after: y[r] - p.chain.suffix_length_m[j],
                        mass,
                    });
                    st.restart(&mut ode, t, &y).unwrap();
                }
                EventKind::LineFullyOut => return (out, worst_mass, expected_mass),
                other => panic!("unexpected event {other:?} at {t}"),
            },
        }
    }
}

/// Release order and count through the public driver: n − 1 bead-release
/// events, bead n−1 (next to the follower) first, bead 1 last, all before
/// the line is fully out.
#[test]
fn val_pop_out_releases_every_bead_in_order() {
    let c = nominal(8, 7.0);
    let (summary, rec) = Simulation::new(&c).unwrap().run_recorded(10.0).unwrap();
    let rel = events(&rec, EventName::BeadRelease);
    let names: Vec<&str> = rel.iter().map(|e| e.detail.as_str()).collect();
    let expected: Vec<String> = (1..=8).rev().map(|j| format!("bead {j}")).collect();
    assert_eq!(names, expected);
    assert_eq!(summary.beads_released, 8);
    let t_full = events(&rec, EventName::LineFullyOut)[0].time_s;
    assert!(rel.windows(2).all(|w| w[0].time_s < w[1].time_s));
    assert!(rel.last().unwrap().time_s < t_full);
}

/// The release rule (deployment module; thesis: "a velocity that leaves the
/// elastic force across the line unchanged"): the bead is put on the chord
/// dividing it in the ratio of the new rest lengths, so both new elements
/// have the strain — hence, undamped, the tension — of the old exit
/// element. Measured with `ode.tensions()` just before and just after
/// `release_bead`. Continuity to 1e-9 relative (rounding of the chord split
/// only). Also: the release happens on its event surface (new exit rest
/// length = l_min to 1e-6 m) and the total mass, lead (with the line still
/// on the reel) + released beads + follower, equals lead + follower + m_l L
/// at every release and every step (mass bookkeeping, rounding only).
#[test]
fn val_pop_out_release_keeps_elastic_force_and_mass() {
    let mut c = nominal(10, 8.0);
    c.tether.damping = Damping::Ratio { ratio: 0.0 };
    let p = Params::new(&c).unwrap();
    let l_min = p.exit_min_length_m;
    let (rel, worst_mass, m_tot) = drive_pop_out(&c);
    assert_eq!(rel.len(), 10);
    let order: Vec<usize> = rel.iter().map(|r| r.bead).collect();
    assert_eq!(order, (1..=10).rev().collect::<Vec<_>>());
    let mut taut = 0;
    for r in &rel {
        let scale = r.before.abs().max(1e-6);
        println!(
            "bead {:2} at {:.4} s: exit before {:.6} N, after: exit {:.6} N, new {:.6} N; exit rest {:.6} m (l_min {:.6}); mass {:.9} kg",
            r.bead, r.t, r.before, r.after_exit, r.after_new, r.exit_rest_after, l_min, r.mass
        );
        if r.before > 1.0 {
            taut += 1;
        }
        assert!(
            (r.after_exit - r.before).abs() / scale < 1e-9,
            "bead {}",
            r.bead
        );
        assert!(
            (r.after_new - r.before).abs() / scale < 1e-9,
            "bead {}",
            r.bead
        );
        assert!((r.exit_rest_after - l_min).abs() < 1e-6, "bead {}", r.bead);
    }
    println!("mass: worst relative error {worst_mass:.2e} of {m_tot:.6} kg");
    assert!(taut >= 8, "the line must be taut at the releases ({taut})");
    assert!(worst_mass < 1e-12);
}

/// With viscous (material) damping c = ηA/l the damping force is ηA times
/// the strain rate, so keeping the strain rate (the module's claim for the
/// released bead's velocity) keeps the *total* Voigt tension continuous too.
#[test]
fn val_pop_out_release_keeps_viscous_tension() {
    let mut c = nominal(10, 8.0);
    c.tether.damping = Damping::Viscous {
        coefficient_n_s: 2000.0,
    };
    let (rel, _, _) = drive_pop_out(&c);
    assert_eq!(rel.len(), 10);
    for r in &rel {
        let scale = r.before.abs().max(1e-6);
        println!(
            "viscous: bead {:2}: before {:.6} N, after exit {:.6} N, new {:.6} N",
            r.bead, r.before, r.after_exit, r.after_new
        );
        assert!(
            (r.after_exit - r.before).abs() / scale < 1e-9,
            "bead {}",
            r.bead
        );
        assert!(
            (r.after_new - r.before).abs() / scale < 1e-9,
            "bead {}",
            r.bead
        );
    }
}

// ------------------------------------------------------------ (c) rate law

/// Thesis optimum of the line-out-rate law, R1 = 1697.26 lbf/(ft/s)²,
/// R2 = 42.62 ft/s ("allows the line to accelerate to roughly 42 ft/s and
/// then limits the speed at this value").
///
/// Two references. (1) Thesis: the largest rate is within 3 ft/s of
/// 42.6 ft/s. (2) The reel equation itself, (I/r²) s'' = T − R1 (s' − R2)²:
/// at the maximum of s' (while running) s'' = 0, so s'_max = R2 +
/// √(T(t*)/R1) <= R2 + √(T_max/R1). Without the law the line would pay out
/// at ~180 ft/s on average (1000 ft in < 5.67 s), so the cap is real.
#[test]
fn val_rate_law_caps_line_out_rate_near_r2() {
    let r1 = 1697.26 * POUND_FORCE_N / (FOOT_M * FOOT_M);
    let r2 = 42.62 * FOOT_M;
    let mut c = nominal(10, 30.0);
    c.reel.resistance = ResistanceLaw::LineOutRate {
        gain_n_s2_per_m2: r1,
        threshold_m_s: r2,
    };
    let (summary, rec) = Simulation::new(&c).unwrap().run_recorded(100.0).unwrap();
    let t_lock = summary.line_fully_out_time_s.unwrap_or(f64::INFINITY);
    let ne = rec.elements;
    let t_max_pre = rec
        .time_s
        .iter()
        .enumerate()
        .filter(|(_, &t)| t < t_lock)
        .map(|(k, _)| rec.tension_n[k * ne])
        .fold(0.0, f64::max);
    let rate_max = rec.line_out_rate_m_s.iter().copied().fold(0.0, f64::max);
    let bound = r2 + (t_max_pre / r1).sqrt();
    println!(
        "rate law: max rate {:.3} ft/s (summary {:.3} ft/s), R2 {:.2} ft/s, bound R2 + sqrt(Tmax/R1) = {:.3} ft/s \
         (exit Tmax {:.1} N); line fully out at {:?} s",
        rate_max / FOOT_M,
        summary.max_line_out_rate_m_s / FOOT_M,
        r2 / FOOT_M,
        bound / FOOT_M,
        t_max_pre,
        summary.line_fully_out_time_s
    );
    assert!(rate_max > r2, "the rate must reach the law's threshold");
    assert!(rate_max <= bound * (1.0 + 1e-3), "{rate_max} > {bound}");
    assert!(
        ((summary.max_line_out_rate_m_s - 42.62 * FOOT_M) / FOOT_M).abs() < 3.0,
        "max rate {} ft/s",
        summary.max_line_out_rate_m_s / FOOT_M
    );
}

// ------------------------------------------------------- (d) line-out law

/// Line-out law at the thesis optimum R1 = 0.2511 lbf/ft, R2 = 314.83 ft
/// (eq. 24: F = R1 (s − R2) for s >= R2, else 0). Below R2 the law is zero,
/// so the run must be the same as the run without resistance (same
/// equations, same steps) until the line reaches R2; above it the recorded
/// resistance is R1 (s − R2) while the reel turns, and the brake makes the
/// line come out later than without it.
#[test]
fn val_line_out_law_is_zero_below_threshold() {
    let r1 = 0.2511 * POUND_FORCE_N / FOOT_M;
    let r2 = 314.83 * FOOT_M;
    let free = nominal(10, 8.0);
    let mut braked = free.clone();
    braked.reel.resistance = ResistanceLaw::LineOut {
        gain_n_per_m: r1,
        threshold_m: r2,
    };
    let (sf, rf) = Simulation::new(&free).unwrap().run_recorded(50.0).unwrap();
    let (sb, rb) = Simulation::new(&braked)
        .unwrap()
        .run_recorded(50.0)
        .unwrap();
    let mut compared = 0;
    let mut worst = 0.0f64;
    for k in 0..rb.time_s.len() {
        let s = rb.line_out_m[k];
        let running = sb.line_fully_out_time_s.is_none_or(|t| rb.time_s[k] < t);
        if s < r2 {
            assert_eq!(
                rb.reel_resistance_n[k], 0.0,
                "resistance below R2 at s = {s}"
            );
        } else if running {
            let f = r1 * (s - r2);
            assert!(
                (rb.reel_resistance_n[k] - f).abs() <= 1e-9 * f,
                "{} vs {f}",
                rb.reel_resistance_n[k]
            );
        }
        if s < 0.9 * r2 && rf.line_out_m[k] < 0.9 * r2 {
            compared += 1;
            for (a, b) in [
                (rb.line_out_m[k], rf.line_out_m[k]),
                (rb.follower[k].position_m[0], rf.follower[k].position_m[0]),
                (rb.follower[k].position_m[2], rf.follower[k].position_m[2]),
            ] {
                worst = worst.max((a - b).abs() / b.abs().max(1.0));
            }
        }
    }
    println!(
        "line-out law: {compared} samples below 0.9 R2 compared, worst difference {worst:.2e}; \
         full out at {:?} s free vs {:?} s braked",
        sf.line_fully_out_time_s, sb.line_fully_out_time_s
    );
    assert!(compared >= 5);
    assert!(worst <= 1e-12);
    let tf = sf
        .line_fully_out_time_s
        .expect("free reel fully out within 8 s");
    let tb = sb.line_fully_out_time_s.unwrap_or(f64::INFINITY);
    assert!(
        tb > tf,
        "the brake must delay full deployment ({tb} <= {tf})"
    );
}

// --------------------------------------------------------- (e) reel stall

/// A constant friction of 20 kN, far above anything the follower's drag can
/// pull (its whole drag at release is a few hundred N), must keep the reel
/// from paying out: no line comes out, no bead leaves, the line is never
/// fully out. Through the separation event (the reel is stalled when the
/// bodies separate at 0.5 s).
#[test]
fn val_friction_above_pull_stalls_reel_after_separation() {
    let mut c = nominal(5, 3.0);
    c.reel.friction_n = 20_000.0;
    c.initial.separation_time_s = 0.5;
    check_stalled(&c);
}

/// The same with separation at t = 0 (the nominal case's value), where the
/// reel starts in its running mode with s' = 0 and the resistance exceeding
/// the tension from the first instant.
#[test]
fn val_friction_above_pull_stalls_reel_from_start() {
    let mut c = nominal(5, 3.0);
    c.reel.friction_n = 20_000.0;
    check_stalled(&c);
}

fn check_stalled(c: &SystemConfig) {
    let (summary, rec) = Simulation::new(c).unwrap().run_recorded(20.0).unwrap();
    let (s_min, s_max) = rec
        .line_out_m
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| {
            (a.min(s), b.max(s))
        });
    let (r_min, r_max) = rec
        .line_out_rate_m_s
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| {
            (a.min(s), b.max(s))
        });
    println!(
        "stall: line out in [{s_min:.3e}, {s_max:.3e}] m, rate in [{r_min:.3e}, {r_max:.3e}] m/s, events {:?}",
        rec.events.iter().map(|e| e.kind.as_str()).collect::<Vec<_>>()
    );
    assert!(events(&rec, EventName::LineFullyOut).is_empty());
    assert!(events(&rec, EventName::BeadRelease).is_empty());
    assert!(events(&rec, EventName::ReelRestart).is_empty());
    assert_eq!(summary.beads_released, 0);
    assert_eq!(summary.line_fully_out_time_s, None);
    assert!(
        s_min >= 0.0 && s_max <= 1e-9,
        "line out moved: [{s_min}, {s_max}]"
    );
    assert!(
        r_min >= 0.0 && r_max <= 1e-9,
        "reel turned: [{r_min}, {r_max}]"
    );
    // The follower is held at the lead by the (unpaid) line.
    let last = rec.time_s.len() - 1;
    let gap: f64 = (0..3)
        .map(|i| (rec.follower[last].position_m[i] - rec.lead[last].position_m[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    assert!(gap < 1.0, "follower {gap} m from the lead with no line out");
}

/// A brake cannot drive the reel backwards: with a constant friction the
/// follower overcomes at times (150–600 N against a pull of a few hundred N)
/// the reel stalls, restarts and pays out, but the line-out rate is never
/// negative and the line out never decreases (reference: the reel equation
/// (I/r²) s'' = T − F_r for s' > 0, and s' = 0 while T <= F_r — friction
/// opposes motion, it does not cause it). Checked on the dense samples.
#[test]
fn val_reel_never_winds_in_with_friction() {
    for friction in [150.0, 300.0, 600.0] {
        let mut c = nominal(5, 6.0);
        c.reel.friction_n = friction;
        c.initial.separation_time_s = 0.2;
        let (_, rec) = Simulation::new(&c).unwrap().run_recorded(200.0).unwrap();
        let r_min = rec
            .line_out_rate_m_s
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        let s_min = rec.line_out_m.iter().copied().fold(f64::INFINITY, f64::min);
        println!(
            "friction {friction} N: min rate {r_min:.3e} m/s, min line out {s_min:.3e} m, events {:?}",
            rec.events.iter().map(|e| e.kind.as_str()).collect::<Vec<_>>()
        );
        assert!(
            r_min >= 0.0,
            "friction {friction}: reel ran backwards at {r_min} m/s"
        );
        for w in rec.line_out_m.windows(2) {
            assert!(
                w[1] >= w[0],
                "friction {friction}: line wound in: {} -> {}",
                w[0],
                w[1]
            );
        }
    }
}

// ----------------------------------------------------------- (g) separation

/// Before the separation time the system is one rigid body: the follower
/// sits at the lead (pop-out starts with no line out), so their positions
/// coincide exactly until 2 s and then part. With constant air and constant
/// Cd the common acceleration is also checked against the closed form
/// a = −g ẑ − ½ ρ (A_l Cd_l + A_f Cd_f) |v| v / (m_l + m_f + m_line)
/// (all line still on the reel) to 1e-9 relative.
#[test]
fn val_bodies_move_as_one_until_separation() {
    let mut c = nominal(5, 4.0);
    c.initial.separation_time_s = 2.0;
    let (rho, a_s) = (0.5, 310.0);
    c.environment.atmosphere = Atmosphere::Constant {
        density_kg_m3: rho,
        speed_of_sound_m_s: a_s,
    };
    c.lead.drag = DragTable::new(vec![0.0], vec![0.2]).unwrap();
    c.follower.drag = DragTable::new(vec![0.0], vec![0.2]).unwrap();
    let (_, rec) = Simulation::new(&c).unwrap().run_recorded(20.0).unwrap();
    let sep = events(&rec, EventName::Separation);
    assert_eq!(sep.len(), 1);
    assert!(
        (sep[0].time_s - 2.0).abs() < 1e-9,
        "separation at {}",
        sep[0].time_s
    );
    let m_tot =
        c.lead.mass_kg + c.follower.mass_kg + c.tether.linear_density_kg_m * c.tether.length_m;
    let cda = c.lead.reference_area_m2 * 0.2 * c.lead.drag_ratio
        + c.follower.reference_area_m2 * 0.2 * c.follower.drag_ratio;
    let mut worst_acc = 0.0f64;
    let mut max_gap_after = 0.0f64;
    for (k, &t) in rec.time_s.iter().enumerate() {
        let (lp, fp) = (rec.lead[k].position_m, rec.follower[k].position_m);
        if t <= 2.0 {
            assert_eq!(lp, fp, "positions differ at {t} before separation");
            assert_eq!(rec.lead[k].velocity_m_s, rec.follower[k].velocity_m_s);
            assert_eq!(rec.line_out_m[k], 0.0);
            if t < 2.0 {
                let v = rec.lead[k].velocity_m_s;
                let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                let g = [0.0, 0.0, c.environment.gravity_m_s2];
                for (i, (&vi, &gi)) in v.iter().zip(&g).enumerate() {
                    let a_ref = -0.5 * rho * cda * speed * vi / m_tot - gi;
                    let a = rec.lead[k].acceleration_m_s2[i];
                    worst_acc = worst_acc.max((a - a_ref).abs() / 9.80665);
                    assert_eq!(a, rec.follower[k].acceleration_m_s2[i]);
                }
            }
        } else if t >= 2.5 {
            let gap = (0..3).map(|i| (lp[i] - fp[i]).powi(2)).sum::<f64>().sqrt();
            max_gap_after = max_gap_after.max(gap);
            assert!(gap > 0.1, "bodies still together at {t}: {gap} m");
        }
    }
    println!("separation: worst joined acceleration error {worst_acc:.2e} g; gap after up to {max_gap_after:.2} m");
    assert!(worst_acc < 1e-9);
}

/// The reel stays locked while the bodies are joined (ReelMode::Locked in
/// the initial discrete state) and no line is out.
#[test]
fn val_reel_locked_before_separation() {
    let mut c = nominal(5, 1.0);
    c.initial.separation_time_s = 0.5;
    let p = Params::new(&c).unwrap();
    let ode = TetherOde::new(&p);
    assert_eq!(ode.mode.reel, ReelMode::Locked);
    assert!(ode.mode.joined);
}

// ------------------------------------------- end to end: the nominal case

/// LOOSE COMPARISON WITH THE THESIS, NOT A REGRESSION TEST. Frost (1999)
/// states for the nominal case (Table 2, no reel resistance): "The line
/// fully deploys in less than 5.67 seconds and hits the snatch load" (frame
/// 3 of the shape sequence, t = 5.67 s); "a maximum tether force of roughly
/// 2000 lbs. at the snatch point"; and the lead reaches the ground within
/// the 45 s simulated. The thesis' drag table is not published (the engine
/// uses a generic low-drag-bomb curve), so only these loose bounds are
/// asserted: full deployment before 5.67 s, snatch load 2000 lbf ± 25 %,
/// snatch (first distance maximum after full deployment) within 0.5 s of
/// 5.67 s, lead impact before 45 s.
fn check_nominal_against_thesis(beads: usize) {
    let mut c = SystemConfig::frost1999_nominal();
    c.tether.beads = beads;
    let s = Simulation::new(&c).unwrap().run_summary().unwrap();
    let lbf = |n: f64| n / POUND_FORCE_N;
    println!(
        "nominal, {beads} beads: full out {:?} s (thesis < 5.67), snatch at {:?} s (thesis ~5.67), \
         snatch load {:.0} lbf (thesis ~2000), lead impact {:?} s (thesis < 45)",
        s.line_fully_out_time_s,
        s.snatch_time_s,
        lbf(s.snatch_load_n.unwrap_or(0.0)),
        s.lead_impact_time_s
    );
    let t_full = s.line_fully_out_time_s.expect("line fully out");
    assert!(t_full < 5.67, "fully out at {t_full} s");
    let snatch = s.snatch_load_n.expect("snatch load");
    assert!(
        (lbf(snatch) - 2000.0).abs() <= 500.0,
        "snatch load {} lbf",
        lbf(snatch)
    );
    let t_snatch = s.snatch_time_s.expect("snatch");
    assert!((t_snatch - 5.67).abs() < 0.5, "snatch at {t_snatch} s");
    let impact = s.lead_impact_time_s.expect("lead impact");
    assert!(impact < 45.0, "lead impact at {impact} s");
}

/// The nominal case with 20 beads (fast enough for debug CI).
#[test]
fn val_nominal_case_loosely_matches_thesis() {
    check_nominal_against_thesis(20);
}

/// The same with the thesis' 100 beads (heavy: ~30 s in a debug build).
#[test]
#[ignore = "heavy: 100 beads over 45 s; run with cargo test --release -- --ignored"]
fn val_nominal_case_loosely_matches_thesis_100_beads() {
    check_nominal_against_thesis(100);
}

// ------------------------- all-out from zero line out: a free reel runs on

/// All-out from zero line out with no resistance law: the reel is driven by
/// the exit tension `T ≥ 0` alone, so its rate, starting at 0, can never
/// fall (s'' = T / m_reel ≥ 0) and the reel can never stall. Under DOPRI5
/// at 200 beads the stages once took the rate below zero at 4·10⁻⁵ s, the
/// reel stalled and (with R = 0, `T − R` never rises through zero) stayed
/// stalled, holding the line at 7·10⁻¹⁴ m. Now: no stall, the line pays
/// out, and after 2 ms the line out agrees with the 10-bead run's (the
/// reel–follower motion hardly depends on the bead count; the stalled run
/// was 100 % off) to 2 %.
#[test]
fn val_all_out_from_zero_line_out_free_reel_never_stalls() {
    let run = |beads: usize, method: MethodKind| {
        let mut c = nominal(beads, 0.002);
        c.deployment = tether_core::config::Deployment::AllOut {
            initial_line_out_m: 0.0,
            direction: None,
        };
        c.solver.method = method;
        Simulation::new(&c).unwrap().run_recorded(20_000.0).unwrap()
    };
    let (_, coarse) = run(10, MethodKind::Dopri5);
    let s_ref = *coarse.line_out_m.last().unwrap();
    for method in [MethodKind::Dopri5, MethodKind::Auto] {
        let (_, rec) = run(200, method);
        assert!(
            events(&rec, EventName::ReelStall).is_empty(),
            "{method:?}: {:?}",
            rec.events
        );
        let mut prev = 0.0;
        for (k, &s) in rec.line_out_m.iter().enumerate() {
            assert!(s >= prev, "{method:?}: line out fell at {}", rec.time_s[k]);
            prev = s;
        }
        let s = *rec.line_out_m.last().unwrap();
        println!("{method:?}: line out {s} m at 2 ms (10 beads: {s_ref} m)");
        assert!(
            (s - s_ref).abs() < 0.02 * s_ref,
            "{method:?}: line out {s} m, 10 beads {s_ref} m"
        );
    }
}
