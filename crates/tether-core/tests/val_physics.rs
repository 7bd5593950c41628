//! Validation of the tether physics against independent references:
//! conservation laws (energy, linear and angular momentum), the small-swing
//! pendulum period, the tension-only element law, the closed-form snatch load
//! of a mass on a light elastic line, and the terminal speed of a dragged body.
//!
//! Every reference here is computed in this file from first principles (or
//! from a published value); none is an earlier output of the engine.
//!
//! Systems are built from the thesis' nominal case with the relevant fields
//! changed, in vacuum and (unless gravity is the point) without gravity, so
//! that each test isolates one piece of physics.

use std::f64::consts::PI;

use tether_core::atmosphere::Atmosphere;
use tether_core::config::{Damping, Deployment, EndMotion, Vec3};
use tether_core::deployment::initial_state;
use tether_core::drag_table::DragTable;
use tether_core::integrator::{Dopri5, OdeSystem, StepOutcome, Stepper};
use tether_core::model::{Params, TetherOde};
use tether_core::reference::{fly_to_ground, FreeBody};
use tether_core::{Simulation, SystemConfig};

// ------------------------------------------------------------------ helpers

/// A fully deployed, undamped line in vacuum, no ground, lead at the origin.
#[allow(clippy::too_many_arguments)]
fn vacuum_line(
    beads: usize,
    length_m: f64,
    density_kg_m: f64,
    ea_n: f64,
    lead_kg: f64,
    follower_kg: f64,
    direction: Vec3,
    gravity: f64,
) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = Atmosphere::Vacuum;
    c.environment.gravity_m_s2 = gravity;
    c.environment.ground = false;
    c.deployment = Deployment::FullyDeployed {
        direction: Some(direction),
    };
    c.tether.damping = Damping::Ratio { ratio: 0.0 };
    c.tether.beads = beads;
    c.tether.length_m = length_m;
    c.tether.linear_density_kg_m = density_kg_m;
    c.tether.axial_stiffness_n = ea_n;
    c.lead.mass_kg = lead_kg;
    c.follower.mass_kg = follower_kg;
    c.initial.lead_position_m = [0.0; 3];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.initial.follower_velocity_m_s = None;
    c
}

fn p3(y: &[f64], i: usize) -> [f64; 3] {
    [y[6 * i], y[6 * i + 1], y[6 * i + 2]]
}

fn v3(y: &[f64], i: usize) -> [f64; 3] {
    [y[6 * i + 3], y[6 * i + 4], y[6 * i + 5]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Integrates a fully deployed system with the engine's ODE and DOPRI5,
/// calling `each(ode, t, y)` at t = 0 and after every accepted step. A fully
/// deployed line in vacuum without ground has no events; one firing is a
/// failure of the test set-up.
fn integrate(
    cfg: &SystemConfig,
    rtol: f64,
    atol: f64,
    mut each: impl FnMut(&TetherOde<'_>, f64, &[f64]),
) -> u64 {
    let params = Params::new(cfg).expect("valid config");
    let mut ode = TetherOde::new(&params);
    let y0 = initial_state(&params).expect("valid initial state");
    let method = Dopri5::new(rtol, atol).unwrap();
    let mut st = Stepper::new(&method, &mut ode, 0.0, &y0, cfg.solver.end_time_s).unwrap();
    let mut dy = vec![0.0; y0.len()];
    ode.rhs(0.0, &y0, &mut dy);
    each(&ode, 0.0, &y0);
    loop {
        match st.step(&mut ode).unwrap() {
            StepOutcome::Accepted => each(&ode, st.t(), st.y()),
            StepOutcome::Finished => {
                each(&ode, st.t(), st.y());
                break;
            }
            StepOutcome::Event { index, .. } => {
                panic!("unexpected event {:?}", ode.active_events()[index])
            }
        }
    }
    st.stats().accepted
}

/// Kinetic, elastic and gravitational energy, J, computed here from the state
/// alone: Σ ½ m v², Σ ½ (EA/l)(d − l)² over taut elements, Σ m g z.
fn energies(ode: &TetherOde<'_>, y: &[f64]) -> (f64, f64, f64) {
    let p = ode.p;
    let c = &p.config;
    let n = p.chain.elements;
    let s = c.tether.length_m;
    let g = c.environment.gravity_m_s2;
    let (mut ke, mut pe_el, mut pe_g) = (0.0, 0.0, 0.0);
    for i in 0..=n {
        let m = ode.node_mass(i, s);
        let v = norm(v3(y, i));
        ke += 0.5 * m * v * v;
        pe_g += m * g * y[6 * i + 2];
    }
    for e in 0..n {
        let l = p.chain.rest_length_m[e];
        let d = norm(sub(p3(y, e + 1), p3(y, e)));
        if d > l {
            let k = c.tether.axial_stiffness_n / l;
            pe_el += 0.5 * k * (d - l) * (d - l);
        }
    }
    (ke, pe_el, pe_g)
}

fn momentum(ode: &TetherOde<'_>, y: &[f64]) -> ([f64; 3], [f64; 3], f64) {
    let n = ode.p.chain.elements;
    let s = ode.p.config.tether.length_m;
    let (mut p, mut h, mut scale) = ([0.0; 3], [0.0; 3], 0.0);
    for i in 0..=n {
        let m = ode.node_mass(i, s);
        let v = v3(y, i);
        let r = p3(y, i);
        let rv = cross(r, v);
        for k in 0..3 {
            p[k] += m * v[k];
            h[k] += m * rv[k];
        }
        scale += m * norm(v);
    }
    (p, h, scale)
}

// ------------------------------------------------------------- 1. energy

/// Free–free line, no gravity, no drag, no damping: the total mechanical
/// energy E = Σ ½ m v² + Σ ½ k (d − l)² (taut elements only) is an exact
/// invariant of the model's equations (the tension is the gradient of that
/// elastic energy, continuous at d = l). The follower starts with a
/// transverse and an outward velocity, so the line swings round, snatches,
/// goes slack and taut again: elastic energy is exchanged (asserted below),
/// so a wrong stiffness, mass or force direction would show up as drift.
///
/// Bound: DOPRI5 at rtol 1e-10 makes a local error ~1e-10 per step relative;
/// over ~10⁴ steps the energy drift is ~1e-8–1e-7 even with the kinks at
/// slack/taut transitions. 1e-6 leaves an order of magnitude of margin, while
/// an error in the element law (e.g. k = EA/L instead of EA/l) changes the
/// energy by the elastic share, > 1e-2 (asserted).
#[test]
fn val_energy_conserved_undamped_free_line_in_vacuum() {
    let mut cfg = vacuum_line(4, 10.0, 0.1, 100.0, 10.0, 2.0, [1.0, 0.0, 0.0], 0.0);
    cfg.initial.follower_velocity_m_s = Some([1.0, 3.0, 0.5]);
    cfg.solver.end_time_s = 10.0;
    let mut e0 = None;
    let (mut worst, mut max_el) = (0.0f64, 0.0f64);
    let mut h0 = None;
    let mut worst_h = 0.0f64;
    let steps = integrate(&cfg, 1e-10, 1e-12, |ode, _t, y| {
        let (ke, el, pg) = energies(ode, y);
        let e = ke + el + pg;
        let e0 = *e0.get_or_insert(e);
        worst = worst.max((e - e0).abs() / e0);
        max_el = max_el.max(el / e0);
        // Angular momentum about the origin (central internal forces, no
        // external force): also an exact invariant.
        let (_, h, _) = momentum(ode, y);
        let h0 = *h0.get_or_insert(h);
        let hn = norm(h0);
        worst_h = worst_h.max(norm(sub(h, h0)) / hn);
    });
    println!(
        "energy: max relative drift {worst:.3e}, max elastic share {max_el:.3e}, \
         angular momentum drift {worst_h:.3e}, {steps} steps"
    );
    assert!(
        max_el > 1e-2,
        "the line must stretch for the test to mean anything ({max_el})"
    );
    assert!(worst < 1e-6, "energy drift {worst:.3e}");
    assert!(worst_h < 1e-6, "angular momentum drift {worst_h:.3e}");
}

/// The same invariant with gravity: a swinging chain hung from a fixed anchor
/// (a fixed node does no work, and gravity is conservative), released at 60°
/// from the vertical. E includes Σ m g z. The drift is measured against the
/// energy scale of the swing, m_total g L (the zero of potential energy is
/// arbitrary, so E itself is not a scale).
#[test]
fn val_energy_conserved_swinging_chain_with_gravity() {
    let a = 60f64.to_radians();
    let mut cfg = vacuum_line(
        4,
        10.0,
        0.1,
        1000.0,
        10.0,
        2.0,
        [a.sin(), 0.0, -a.cos()],
        9.80665,
    );
    cfg.lead.motion = EndMotion::Fixed;
    cfg.solver.end_time_s = 10.0;
    let scale = (2.0 + 1.0) * 9.80665 * 10.0;
    let mut e0 = None;
    let (mut worst, mut max_el) = (0.0f64, 0.0f64);
    let steps = integrate(&cfg, 1e-10, 1e-12, |ode, _t, y| {
        let (ke, el, pg) = energies(ode, y);
        let e = ke + el + pg;
        let e0 = *e0.get_or_insert(e);
        worst = worst.max((e - e0).abs() / scale);
        max_el = max_el.max(el / scale);
    });
    println!("energy with gravity: max drift {worst:.3e} of m g L, max elastic {max_el:.3e}, {steps} steps");
    assert!(max_el > 1e-4, "line must stretch ({max_el})");
    assert!(worst < 1e-6, "energy drift {worst:.3e}");
}

// ----------------------------------------------------------- 2. momentum

/// No gravity, no air: the only forces are the element tensions, applied
/// equal and opposite to the two end nodes of each element, so Σ m v is
/// constant. Runge–Kutta methods preserve linear invariants exactly, so the
/// drift is rounding only (~1e-15); 1e-9 catches any unbalanced force
/// (an action without reaction would change the momentum by O(1)).
#[test]
fn val_linear_momentum_conserved_without_gravity_and_air() {
    let mut cfg = vacuum_line(6, 10.0, 0.1, 100.0, 10.0, 2.0, [0.6, -0.8, 0.0], 0.0);
    cfg.initial.lead_velocity_m_s = [1.3, -0.7, 2.1];
    cfg.initial.follower_velocity_m_s = Some([-2.2, 1.9, -0.4]);
    cfg.solver.end_time_s = 10.0;
    let mut p0 = None;
    let mut worst = 0.0f64;
    let mut moved = 0.0f64;
    integrate(&cfg, 1e-6, 1e-6, |ode, _t, y| {
        let (p, _, scale) = momentum(ode, y);
        let p0 = *p0.get_or_insert(p);
        worst = worst.max(norm(sub(p, p0)) / scale);
        moved = moved.max(norm(sub(v3(y, 0), [1.3, -0.7, 2.1])));
    });
    println!(
        "momentum: max relative drift {worst:.3e}; lead velocity changed by up to {moved:.3} m/s"
    );
    assert!(moved > 0.1, "the line must act on the bodies ({moved})");
    assert!(worst < 1e-9, "momentum drift {worst:.3e}");
}

// ----------------------------------------------------------- 3. pendulum

/// A 100 kg follower on a light (line mass 1e-4 of the bob), stiff line of
/// L = 10 m hanging from a fixed lead in vacuum, released from rest at 3°.
///
/// Reference: the simple pendulum, T = 2π √(L_eff/g) (1 + θ0²/16 +
/// 11 θ0⁴/3072) with L_eff = L (1 + M g / EA) (the static stretch).
/// Neglected: the line mass (shortens the equivalent length by ~m_l/(4M)
/// ≈ 2.5e-5), the radial spring oscillation (ω_s/ω ≈ 32, not resonant; at
/// the zero crossings x = 0 whatever the radius). Sampled crossings are
/// interpolated linearly where the swing is straight (error ≪ 1e-5). The
/// total error budget is < 1e-4; the bound 1e-3 has margin and is still
/// five times tighter than the stretch correction itself, and far tighter
/// than e.g. a wrong length (half-length end elements mis-summed: 5–10 %).
#[test]
fn val_small_swing_pendulum_period() {
    let (l, m, ea, g) = (10.0, 100.0, 1.0e6, 9.80665);
    let th0 = 3f64.to_radians();
    let mut cfg = vacuum_line(1, l, 1e-3, ea, 5.0, m, [th0.sin(), 0.0, -th0.cos()], g);
    cfg.lead.motion = EndMotion::Fixed;
    cfg.solver.end_time_s = 11.5;
    cfg.solver.rtol = 1e-9;
    cfg.solver.atol = 1e-10;
    let (_, rec) = Simulation::new(&cfg).unwrap().run_recorded(200.0).unwrap();
    let x: Vec<f64> = rec.follower.iter().map(|b| b.position_m[0]).collect();
    let mut crossings = Vec::new();
    for k in 1..x.len() {
        if (x[k - 1] > 0.0) != (x[k] > 0.0) {
            let f = x[k - 1] / (x[k - 1] - x[k]);
            crossings.push(rec.time_s[k - 1] + f * (rec.time_s[k] - rec.time_s[k - 1]));
        }
    }
    assert!(crossings.len() >= 4, "{crossings:?}");
    let period =
        2.0 * (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    let l_eff = l * (1.0 + m * g / ea);
    let reference =
        2.0 * PI * (l_eff / g).sqrt() * (1.0 + th0 * th0 / 16.0 + 11.0 * th0.powi(4) / 3072.0);
    let rel = (period - reference) / reference;
    println!(
        "pendulum: {} crossings, period {period:.6} s, reference {reference:.6} s, rel {rel:.2e}",
        crossings.len()
    );
    assert!(
        rel.abs() < 1e-3,
        "period {period} vs {reference} ({rel:.2e})"
    );
}

// ------------------------------------------------ 4. tension-only elements

/// Two free bodies moving towards each other (and sideways) in vacuum: the
/// line goes slack, the bodies pass, and the line goes taut again on the
/// other side. At every sample and every element, computed from the
/// recorded geometry: an element shorter than its rest length carries
/// exactly 0 (a line cannot push), no tension is ever negative, and a taut
/// undamped element carries Hooke's law T = (EA/l)(d − l). The test asserts
/// that both slack and taut elements occurred, so it is not vacuous.
#[test]
fn val_slack_line_carries_no_compression() {
    let (l, ea) = (10.0, 200.0);
    let mut cfg = vacuum_line(4, l, 0.05, ea, 3.0, 2.0, [1.0, 0.0, 0.0], 0.0);
    cfg.initial.lead_velocity_m_s = [1.0, 0.3, 0.0];
    cfg.initial.follower_velocity_m_s = Some([-1.0, -0.2, 0.1]);
    cfg.solver.end_time_s = 14.0;
    let sim = Simulation::new(&cfg).unwrap();
    let rest = sim.params().chain.rest_length_m.clone();
    let (_, rec) = sim.run_recorded(50.0).unwrap();
    let ne = rec.elements;
    let nb = rec.beads;
    let (mut slack, mut taut) = (0usize, 0usize);
    let mut worst_hooke = 0.0f64;
    for (k, _) in rec.time_s.iter().enumerate() {
        let mut nodes = vec![rec.lead[k].position_m];
        nodes.extend_from_slice(&rec.bead_position_m[k * nb..(k + 1) * nb]);
        nodes.push(rec.follower[k].position_m);
        for e in 0..ne {
            let t = rec.tension_n[k * ne + e];
            let d = norm(sub(nodes[e + 1], nodes[e]));
            assert!(t >= 0.0, "negative tension {t} at sample {k} element {e}");
            if d < rest[e] {
                slack += 1;
                assert_eq!(
                    t, 0.0,
                    "slack element {e} (d = {d} < l = {}) carries {t} N",
                    rest[e]
                );
            } else {
                taut += 1;
                let hooke = ea / rest[e] * (d - rest[e]);
                worst_hooke = worst_hooke.max((t - hooke).abs());
            }
        }
    }
    println!("slack samples {slack}, taut samples {taut}, worst |T - Hooke| {worst_hooke:.3e} N");
    assert!(slack > 100 && taut > 100, "slack {slack}, taut {taut}");
    assert!(
        worst_hooke < 1e-9,
        "taut tension departs from Hooke by {worst_hooke}"
    );
}

// ----------------------------------------------------- 5. snatch closed form

/// A mass M moving away at v0 from a fixed anchor on a taut, initially
/// unstretched, massless elastic line of stiffness EA/L: a spring–mass
/// quarter oscillation, T(t) = v0 √(EA M/L) sin(ω t), ω = √(EA/(M L)). Peak
/// T = v0 √(EA M / L) at t = (π/2)√(M L/EA).
///
/// Here M = 10 kg, L = 10 m, EA = 1e4 N, v0 = 1 m/s: T_peak = 100 N at
/// 0.1571 s. The line mass is 1e-4 of M and the beads start on the linear
/// velocity profile of a uniformly stretching line (the quasi-static one),
/// so the departure from the massless limit is ~m_l/(6M) ≈ 2e-5 plus a
/// ripple of the same order; sampling at 10 kHz resolves the peak to
/// (ω Δt)²/8 ≈ 1e-6. Bound 0.5 % on the peak, 1 % on its time.
#[test]
fn val_snatch_peak_tension_closed_form() {
    let (m, l, ea, v0) = (10.0, 10.0, 1.0e4, 1.0);
    let mut cfg = vacuum_line(3, l, 1e-4, ea, 1.0, m, [1.0, 0.0, 0.0], 0.0);
    cfg.lead.motion = EndMotion::Fixed;
    cfg.initial.follower_velocity_m_s = Some([v0, 0.0, 0.0]);
    cfg.solver.end_time_s = 0.4;
    cfg.solver.rtol = 1e-9;
    cfg.solver.atol = 1e-12;
    let (summary, rec) = Simulation::new(&cfg)
        .unwrap()
        .run_recorded(10_000.0)
        .unwrap();
    let t_ref = v0 * (ea * m / l).sqrt();
    let tp_ref = 0.5 * PI * (m * l / ea).sqrt();
    let (k_max, &t_max) = rec
        .max_tension_n
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let tp = rec.time_s[k_max];
    println!(
        "snatch: peak {t_max:.4} N at {tp:.5} s (summary {:.4} N at {:.5} s); \
         reference {t_ref:.4} N at {tp_ref:.5} s",
        summary.max_tension_n, summary.max_tension_time_s
    );
    assert!(
        ((t_max - t_ref) / t_ref).abs() < 5e-3,
        "peak {t_max} vs {t_ref}"
    );
    assert!(
        ((summary.max_tension_n - t_ref) / t_ref).abs() < 5e-3,
        "summary peak {} vs {t_ref}",
        summary.max_tension_n
    );
    assert!(
        ((tp - tp_ref) / tp_ref).abs() < 1e-2,
        "peak time {tp} vs {tp_ref}"
    );
    assert!(
        ((summary.max_tension_time_s - tp_ref) / tp_ref).abs() < 1e-2,
        "summary peak time {} vs {tp_ref}",
        summary.max_tension_time_s
    );
}

// ---------------------------------------------------------- 6. terminal speed

/// Two identical bodies (m = 1 kg, A = 1 m², constant Cd = 1) joined by a
/// short horizontal line, dropped from rest in a constant-density atmosphere
/// (ρ = 1.225 kg/m³) under standard gravity. The line has no drag (diameter
/// 0) and a line mass of 1e-5 kg, so in steady fall the weight of the whole
/// system is carried by the two bodies' drag:
///   2 · ½ ρ Cd A v_t² = (2m + m_l) g  ⇒  v_t = √((2m + m_l) g/(ρ Cd A)),
/// i.e. the single-body √(2mg/(ρ Cd A)) = 4.0016 m/s to within m_l/(4m)
/// ≈ 2.5e-6. The approach is v_t tanh(g t / v_t): after 6 s (14.7 time
/// constants) the remainder is ~1e-12, so 1e-4 is a real test of the drag
/// law (a missing ½ or |v| would be off by 40 % or more). Early in the fall
/// the speed follows the tanh law (checked at 0.3 s to 1e-3).
#[test]
fn val_terminal_speed_in_constant_density_air() {
    let (m, area, cd, rho, g) = (1.0, 1.0, 1.0, 1.225, 9.80665);
    let (l, mu) = (2.0, 5e-6);
    let mut cfg = vacuum_line(1, l, mu, 100.0, m, m, [1.0, 0.0, 0.0], g);
    cfg.environment.atmosphere = Atmosphere::Constant {
        density_kg_m3: rho,
        speed_of_sound_m_s: 340.0,
    };
    cfg.initial.lead_position_m = [0.0, 0.0, 1000.0];
    cfg.tether.diameter_m = 0.0;
    cfg.tether.damping = Damping::Ratio { ratio: 0.3 };
    for body in [&mut cfg.lead, &mut cfg.follower] {
        body.reference_area_m2 = area;
        body.drag = DragTable::new(vec![0.0], vec![cd]).unwrap();
        body.drag_ratio = 1.0;
    }
    cfg.solver.end_time_s = 6.0;
    cfg.solver.rtol = 1e-9;
    cfg.solver.atol = 1e-10;
    let (_, rec) = Simulation::new(&cfg).unwrap().run_recorded(10.0).unwrap();
    let vt = ((2.0 * m + mu * l) * g / (rho * cd * area)).sqrt();
    let vt_single = (2.0 * m * g / (rho * cd * area)).sqrt();
    let last = rec.time_s.len() - 1;
    for (name, b) in [("lead", &rec.lead[last]), ("follower", &rec.follower[last])] {
        let v = -b.velocity_m_s[2];
        let rel = (v - vt) / vt;
        println!("terminal: {name} {v:.7} m/s, reference {vt:.7} (single body {vt_single:.7}), rel {rel:.2e}");
        assert!(rel.abs() < 1e-4, "{name}: {v} vs {vt}");
        assert!(b.velocity_m_s[0].abs() < 1e-4 * vt && b.velocity_m_s[1].abs() < 1e-4 * vt);
    }
    let k = rec
        .time_s
        .iter()
        .position(|&t| (t - 0.3).abs() < 1e-9)
        .unwrap();
    let early = vt * (g * 0.3 / vt).tanh();
    let v = -rec.lead[k].velocity_m_s[2];
    println!("terminal: at 0.3 s {v:.6} m/s, tanh law {early:.6}");
    assert!(((v - early) / early).abs() < 1e-3, "{v} vs {early}");
}

/// The untethered reference body of the impact-deviation metric
/// ([`FreeBody`]) against the same closed form: constant Cd, constant air,
/// long fall from rest: √(2 m g /(ρ Cd A)) to 1e-6.
#[test]
fn val_terminal_speed_free_reference_body() {
    let (m, area, cd, rho, g) = (2.0, 0.5, 0.8, 1.0, 9.80665);
    let mut cfg = SystemConfig::frost1999_nominal();
    cfg.environment.atmosphere = Atmosphere::Constant {
        density_kg_m3: rho,
        speed_of_sound_m_s: 340.0,
    };
    cfg.environment.gravity_m_s2 = g;
    let params = Params::new(&cfg).unwrap();
    let drag = DragTable::new(vec![0.0], vec![cd]).unwrap();
    let mut body = FreeBody {
        env: &params.env,
        drag: &drag,
        area_m2: area,
        mass_kg: m,
        ground: false,
    };
    let vt = (2.0 * m * g / (rho * cd * area)).sqrt();
    let method = Dopri5::new(1e-10, 1e-10).unwrap();
    let t_end = 20.0 * vt / g;
    let mut st = Stepper::new(
        &method,
        &mut body,
        0.0,
        &[0.0, 0.0, 1e4, 0.0, 0.0, 0.0],
        t_end,
    )
    .unwrap();
    while st.step(&mut body).unwrap() != StepOutcome::Finished {}
    let v = -st.y()[5];
    println!("free body: {v:.9} m/s vs {vt:.9}");
    assert!(((v - vt) / vt).abs() < 1e-6);
    // Same through the driver used by the engine (ground at z = 0 stops it).
    body.ground = true;
    let (t_hit, _, landed) =
        fly_to_ground(&mut body, &method, &[0.0, 0.0, 50.0, 0.0, 0.0, 0.0], 1e3).unwrap();
    // Fall from rest: z(t) = h − (v_t²/g) ln cosh(g t / v_t).
    let t_ref = (vt / g) * ((50.0 * g / (vt * vt)).exp()).acosh();
    println!("free body: lands at {t_hit:.6} s, closed form {t_ref:.6} s");
    assert!(landed && ((t_hit - t_ref) / t_ref).abs() < 1e-6);
}
