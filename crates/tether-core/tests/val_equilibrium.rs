//! The static-equilibrium start (`deployment.initial_shape = "equilibrium"`,
//! `tether_core::equilibrium`) against independent references:
//!
//! 1. the **elastic catenary** between two fixed points (Irvine, *Cable
//!    Structures*, MIT Press 1981, §2.2: an elastic cable of unstretched
//!    length L0, weight w per unit unstretched length, axial stiffness EA,
//!    span l and level difference h), its closed form written out here and
//!    solved for the horizontal tension H and the vertical reaction V by a
//!    Newton iteration of this file's own; the bead model (weight lumped at
//!    the beads, each at the middle of its cell of line) converges to it at
//!    second order in the bead count;
//! 2. a **towed line** (the lead moving at a constant prescribed velocity,
//!    as `scenarios/bench/tow.toml`): the equilibrium start is the steady
//!    state that a long dynamic run from the straight start settles into,
//!    and a run started from it stays there.

use nalgebra::Vector3;
use tether_core::config::{Deployment, EndMotion, Frame, InitialShape, SystemConfig};
use tether_core::deployment::equilibrium_start;
use tether_core::drag_table::DragTable;
use tether_core::model::Params;
use tether_core::Simulation;

fn node(y: &[f64], i: usize) -> Vector3<f64> {
    Vector3::new(y[6 * i], y[6 * i + 1], y[6 * i + 2])
}

/// Irvine's elastic catenary: a cable from (0, 0) to (l, h) (x horizontal,
/// z up), unstretched length `l0`, weight `w` per unit unstretched length,
/// stiffness `ea`. With the Lagrangian coordinate s from the first support,
/// H the horizontal tension and V the first support's upward reaction, the
/// tension's vertical component is `w s − V` and
///
/// ```text
/// x(s) = H s / EA + (H / w) [asinh((w s − V)/H) + asinh(V/H)]
/// z(s) = (w s²/2 − V s) / EA + (1/w) [√(H² + (w s − V)²) − √(H² + V²)]
/// ```
///
/// (Irvine's eqs. 2.5–2.6 in this file's signs); `x(l0) = l`, `z(l0) = h`
/// fix H and V.
#[derive(Debug, Clone, Copy)]
struct Catenary {
    w: f64,
    ea: f64,
    h_n: f64,
    v_n: f64,
}

impl Catenary {
    fn at(w: f64, ea: f64, h: f64, v: f64, s: f64) -> (f64, f64) {
        let x = h * s / ea + (h / w) * (((w * s - v) / h).asinh() + (v / h).asinh());
        let z = (0.5 * w * s * s - v * s) / ea
            + ((h * h + (w * s - v).powi(2)).sqrt() - (h * h + v * v).sqrt()) / w;
        (x, z)
    }

    /// Solves for H and V by Newton's method (central-difference Jacobian,
    /// step halving on the residual norm) from the level parabola's guess.
    fn solve(l0: f64, w: f64, ea: f64, span: f64, rise: f64) -> Catenary {
        let chord = span.hypot(rise);
        // Parabola: sag from the length excess, H = w l² / (8 sag).
        let sag = (3.0 * span * (l0 - chord).max(1e-3 * l0) / 8.0).sqrt();
        let mut hv = [w * l0 * span / (8.0 * sag), 0.5 * w * l0];
        let f = |hv: [f64; 2]| {
            let (x, z) = Self::at(w, ea, hv[0], hv[1], l0);
            [x - span, z - rise]
        };
        let norm = |r: [f64; 2]| r[0].hypot(r[1]);
        for _ in 0..200 {
            let r = f(hv);
            if norm(r) < 1e-13 * l0 {
                break;
            }
            let mut j = [[0.0; 2]; 2];
            for c in 0..2 {
                let d = 1e-7 * hv[0].abs().max(hv[1].abs());
                let (mut p, mut m) = (hv, hv);
                p[c] += d;
                m[c] -= d;
                let (rp, rm) = (f(p), f(m));
                for row in 0..2 {
                    j[row][c] = (rp[row] - rm[row]) / (2.0 * d);
                }
            }
            let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
            let dh = -(j[1][1] * r[0] - j[0][1] * r[1]) / det;
            let dv = -(-j[1][0] * r[0] + j[0][0] * r[1]) / det;
            let mut t = 1.0;
            loop {
                let trial = [hv[0] + t * dh, hv[1] + t * dv];
                if trial[0] > 0.0 && norm(f(trial)) < norm(r) || t < 1e-10 {
                    hv = trial;
                    break;
                }
                t *= 0.5;
            }
        }
        assert!(
            norm(f(hv)) < 1e-10 * l0,
            "the closed form's H, V did not converge"
        );
        Catenary {
            w,
            ea,
            h_n: hv[0],
            v_n: hv[1],
        }
    }

    fn point(&self, s: f64) -> (f64, f64) {
        Self::at(self.w, self.ea, self.h_n, self.v_n, s)
    }
}

const L0: f64 = 100.0;
const W: f64 = 10.0; // N/m
const EA: f64 = 1.0e5; // N
const CHORD: f64 = 80.0;
const ANGLE: f64 = 15.0; // degrees, the follower above the lead

/// A line hanging between two fixed points in vacuum: the lead at the
/// origin's altitude 100 m, the follower at `CHORD` along a direction
/// `ANGLE` above the horizontal.
fn hanging(beads: usize) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = tether_core::atmosphere::Atmosphere::Vacuum;
    c.environment.ground = false;
    c.environment.frame = Frame::FlatEarth;
    c.initial.lead_position_m = [0.0, 0.0, 100.0];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.lead.motion = EndMotion::Fixed;
    c.follower.motion = EndMotion::Fixed;
    c.tether.length_m = L0;
    c.tether.linear_density_kg_m = W / c.environment.gravity_m_s2;
    c.tether.axial_stiffness_n = EA;
    c.tether.beads = beads;
    let a = ANGLE.to_radians();
    c.deployment = Deployment::FullyDeployed {
        direction: Some([a.cos(), 0.0, a.sin()]),
    };
    c.initial.span_m = Some(CHORD);
    c.initial.shape = InitialShape::equilibrium();
    c.solver.end_time_s = 1.0;
    c
}

/// Largest errors of the bead model's equilibrium against the catenary:
/// H, V (relative), and the node positions (m, at each node's rest arc
/// length), with the solve's iterations.
fn catenary_errors(beads: usize, exact: &Catenary) -> (f64, f64, f64, u32) {
    let c = hanging(beads);
    let p = Params::new(&c).unwrap();
    let e = equilibrium_start(&p)
        .unwrap()
        .expect("an equilibrium start");
    let y = &e.state;
    let origin = node(y, 0);
    // H: every element's horizontal tension component (all equal at
    // equilibrium); V: the first element's vertical component.
    let d0 = node(y, 1) - origin;
    let k0 = EA / p.chain.rest_length_m[0];
    let t0 = k0 * (d0.norm() - p.chain.rest_length_m[0]);
    let h_model = t0 * d0.x / d0.norm();
    // The support's upward reaction on the line: against the element's pull.
    let v_model = -t0 * d0.z / d0.norm();
    let mut pos_err = 0.0f64;
    for i in 0..p.nodes() {
        let s = p.chain.arc_length_to_node_m(i);
        let (x, z) = exact.point(s);
        let r = node(y, i) - origin;
        pos_err = pos_err.max((r.x - x).hypot(r.z - z)).max(r.y.abs());
    }
    (
        (h_model - exact.h_n).abs() / exact.h_n,
        (v_model - exact.v_n).abs() / exact.v_n.abs(),
        pos_err,
        e.report.iterations,
    )
}

/// The elastic catenary: H, V and the shape converge to Irvine's closed
/// form at second order in the bead count, from a slack straight start.
#[test]
fn val_equilibrium_elastic_catenary_converges_to_irvine() {
    let a = ANGLE.to_radians();
    let exact = Catenary::solve(L0, W, EA, CHORD * a.cos(), CHORD * a.sin());
    assert!(exact.h_n > 0.0 && exact.v_n > 0.0 && exact.v_n < W * L0);
    let mut last: Option<(f64, f64, f64)> = None;
    for beads in [10, 20, 40, 80] {
        let (eh, ev, ex, iterations) = catenary_errors(beads, &exact);
        println!(
            "beads {beads:3}: H {:.4} N (closed form), error {eh:.3e}; V error {ev:.3e}; \
             position error {ex:.3e} m; {iterations} Newton iterations",
            exact.h_n
        );
        if let Some((ph, pv, px)) = last {
            // Second order: each doubling divides the errors by about 4.
            for (name, prev, now) in [("H", ph, eh), ("V", pv, ev), ("position", px, ex)] {
                let ratio = prev / now;
                assert!(
                    (3.0..5.5).contains(&ratio),
                    "{name} error ratio {ratio:.2} at {beads} beads (second order: 4)"
                );
            }
        }
        last = Some((eh, ev, ex));
    }
    let (eh, ev, ex) = last.unwrap();
    assert!(eh < 2e-4 && ev < 5e-5 && ex < 5e-3, "{eh:e} {ev:e} {ex:e}");
}

/// The towed line of `scenarios/bench/tow.toml` with 20 beads: 100 m of
/// the thesis' line behind a lead flying level at 50 m/s (prescribed), a
/// 5 kg drogue (C_d 1.0 on 0.2 m²), US 1976 air at 1000 m.
fn towed(shape: InitialShape, end_time_s: f64) -> SystemConfig {
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.ground = false;
    c.initial.lead_position_m = [0.0, 0.0, 1000.0];
    c.initial.lead_velocity_m_s = [50.0, 0.0, 0.0];
    c.lead.mass_kg = 1000.0;
    c.lead.reference_area_m2 = 1.0;
    c.lead.motion = EndMotion::PrescribedVelocity {
        velocity_m_s: [50.0, 0.0, 0.0],
    };
    c.follower.mass_kg = 5.0;
    c.follower.reference_area_m2 = 0.2;
    c.follower.drag = DragTable::new(vec![0.0], vec![1.0]).unwrap();
    c.follower.drag_ratio = 1.0;
    c.tether.length_m = 100.0;
    c.tether.linear_density_kg_m = 0.1459 / c.environment.gravity_m_s2;
    c.tether.diameter_m = 0.0025;
    c.tether.axial_stiffness_n = 278_013.0;
    c.tether.beads = 20;
    c.deployment = Deployment::FullyDeployed { direction: None };
    c.initial.shape = shape;
    c.solver.end_time_s = end_time_s;
    c
}

/// Node positions relative to the lead at output sample `k` (lead, beads,
/// follower).
fn relative_nodes(rec: &tether_core::Recorder, beads: usize, k: usize) -> Vec<Vector3<f64>> {
    let lead = Vector3::from(rec.lead[k].position_m);
    let mut out = vec![Vector3::zeros()];
    for b in 0..beads {
        out.push(Vector3::from(rec.bead_position_m[k * beads + b]) - lead);
    }
    out.push(Vector3::from(rec.follower[k].position_m) - lead);
    out
}

/// The equilibrium start of the towed line is the steady state a long run
/// from the straight start settles into.
#[test]
fn val_equilibrium_towed_line_matches_the_settled_dynamic_run() {
    let beads = 20;
    let c = towed(InitialShape::equilibrium(), 1.0);
    let p = Params::new(&c).unwrap();
    let e = equilibrium_start(&p).unwrap().unwrap();
    println!("equilibrium solve: {:?}", e.report);
    assert!(e.report.relative_residual < 1e-8, "{:?}", e.report);
    let lead = node(&e.state, 0);
    let eq: Vec<Vector3<f64>> = (0..p.nodes()).map(|i| node(&e.state, i) - lead).collect();
    // Every node starts with the lead's velocity.
    for i in 0..p.nodes() {
        let v = Vector3::new(e.state[6 * i + 3], e.state[6 * i + 4], e.state[6 * i + 5]);
        assert_eq!(v, Vector3::new(50.0, 0.0, 0.0));
    }
    // The straight start, flown for 40 s.
    let sim = Simulation::new(&towed(InitialShape::Straight, 40.0)).unwrap();
    let (_, rec) = sim.run_recorded(1.0).unwrap();
    let last = rec.time_s.len() - 1;
    let settled = relative_nodes(&rec, beads, last);
    let before = relative_nodes(&rec, beads, last - 5);
    let mut diff = 0.0f64;
    let mut drift = 0.0f64;
    for i in 0..p.nodes() {
        diff = diff.max((settled[i] - eq[i]).norm());
        drift = drift.max((settled[i] - before[i]).norm());
    }
    let follower = eq[p.nodes() - 1];
    println!(
        "follower at {:.4?} m from the lead; settled run differs by {diff:.3e} m (its own \
         drift over the last 5 s {drift:.3e} m)",
        follower.as_slice()
    );
    // The towed shape is far from straight: the drogue hangs below.
    assert!(follower.z < -5.0, "{follower:?}");
    assert!(
        diff < 1e-3,
        "equilibrium and settled run differ by {diff} m"
    );
}

/// A run started from the towed equilibrium stays there: nodes move with
/// the lead and the tensions hold, over 5 s.
#[test]
fn val_equilibrium_towed_start_stays_steady() {
    let beads = 20;
    let sim = Simulation::new(&towed(InitialShape::equilibrium(), 5.0)).unwrap();
    let (_, rec) = sim.run_recorded(10.0).unwrap();
    let elements = beads + 1;
    let start = relative_nodes(&rec, beads, 0);
    let t0: Vec<f64> = rec.tension_n[..elements].to_vec();
    let t_max = t0.iter().fold(0.0f64, |m, &t| m.max(t));
    let (mut moved, mut dt) = (0.0f64, 0.0f64);
    for k in 0..rec.time_s.len() {
        let now = relative_nodes(&rec, beads, k);
        for (a, b) in now.iter().zip(&start) {
            moved = moved.max((a - b).norm());
        }
        for (t, t_start) in rec.tension_n[k * elements..(k + 1) * elements]
            .iter()
            .zip(&t0)
        {
            dt = dt.max((t - t_start).abs());
        }
    }
    println!(
        "over 5 s: largest node displacement from the start (lead frame) {moved:.3e} m, \
         largest tension change {dt:.3e} N (of {t_max:.3} N)"
    );
    assert!(moved < 1e-5, "nodes moved {moved} m");
    assert!(dt < 1e-5 * t_max, "tension changed by {dt} N");
}

/// What has no equilibrium is a configuration error naming the key and
/// why: a free system, ends held at different velocities, a slack line
/// with nothing to straighten it, too few iterations.
#[test]
fn equilibrium_start_errors_name_the_key() {
    let expect = |c: SystemConfig, key: &str, why: &str| {
        let e = Simulation::new(&c).unwrap_err();
        assert_eq!(e.key, key, "{e}");
        assert!(e.to_string().contains(why), "{e}");
    };
    let mut c = hanging(10);
    c.lead.motion = EndMotion::Free;
    c.follower.motion = EndMotion::Free;
    expect(c, "deployment.initial_shape", "it falls");
    let mut c = hanging(10);
    c.follower.motion = EndMotion::PrescribedVelocity {
        velocity_m_s: [1.0, 0.0, 0.0],
    };
    expect(c, "deployment.initial_shape", "same velocity");
    let mut c = hanging(10);
    c.environment.gravity_m_s2 = 0.0;
    expect(c, "deployment.initial_shape", "slack");
    let mut c = hanging(10);
    c.initial.shape = InitialShape::Equilibrium {
        tolerance: 1e-9,
        max_iterations: 3,
    };
    expect(c, "deployment.initial_shape", "no convergence in 3");
    let mut c = hanging(10);
    c.deployment = Deployment::PopOut;
    c.initial.span_m = None;
    expect(c, "deployment.initial_shape", "fully-deployed");
    let mut c = towed(InitialShape::equilibrium(), 1.0);
    c.initial.follower_velocity_m_s = Some([40.0, 0.0, 0.0]);
    expect(c, "follower.velocity", "held end's velocity");
    // The straight start of a span shorter than the line is slack and
    // evenly spread on the chord.
    let mut c = hanging(10);
    c.initial.shape = InitialShape::Straight;
    let y = Simulation::new(&c).unwrap().initial_state();
    let a = ANGLE.to_radians();
    let f = node(&y, 11);
    assert!(
        (f - Vector3::new(0.0, 0.0, 100.0) - Vector3::new(a.cos(), 0.0, a.sin()) * CHORD).norm()
            < 1e-12
    );
}

/// Bending in the statics (the banded Jacobian of block bandwidth 2): a
/// horizontal cantilever clamped at a fixed lead under its own weight and
/// a tip mass, whose static tip deflection is
/// `w L⁴/(8 EI) + P L³/(3 EI)` (Euler–Bernoulli, small deflection),
/// converging with the bead count as the dynamic mean of
/// `tests/val_bending.rs` does (docs/model.md, *Bending*).
#[test]
fn val_equilibrium_cantilever_under_its_own_weight() {
    let (l, rho, ei, tip) = (1.0, 0.1, 100.0, 0.005);
    let mut last = f64::INFINITY;
    for beads in [5, 10, 20] {
        let mut c = SystemConfig::frost1999_nominal();
        c.environment.atmosphere = tether_core::atmosphere::Atmosphere::Vacuum;
        c.environment.ground = false;
        c.deployment = Deployment::FullyDeployed {
            direction: Some([1.0, 0.0, 0.0]),
        };
        c.lead.motion = EndMotion::Fixed;
        c.initial.lead_position_m = [0.0; 3];
        c.initial.lead_velocity_m_s = [0.0; 3];
        c.follower.mass_kg = tip;
        c.tether.length_m = l;
        c.tether.linear_density_kg_m = rho;
        c.tether.axial_stiffness_n = 1.0e5;
        c.tether.beads = beads;
        c.tether.bending_stiffness_n_m2 = ei;
        c.tether.lead_tangent = Some([1.0, 0.0, 0.0]);
        c.initial.shape = InitialShape::equilibrium();
        let g = c.environment.gravity_m_s2;
        let exact = rho * g * l.powi(4) / (8.0 * ei) + tip * g * l.powi(3) / (3.0 * ei);
        let p = Params::new(&c).unwrap();
        let e = equilibrium_start(&p).unwrap().unwrap();
        let depth = -node(&e.state, beads + 1).z;
        let err = (depth - exact).abs() / exact;
        println!(
            "cantilever, {beads} beads: tip deflection {depth:.6e} m against {exact:.6e} m, \
             error {err:.3e}; {} iterations, relative residual {:.1e}",
            e.report.iterations, e.report.relative_residual
        );
        assert!(err < last / 3.0, "second order with bead count");
        last = err;
    }
    assert!(last < 3e-3, "{last}");
}

/// An axial law in the statics: a line hanging from a fixed lead with a
/// 2 kg weight, under a tabulated strain–tension curve; each element's
/// static strain is the table's inverse at the weight it carries (the
/// follower and the beads below it).
#[test]
fn val_equilibrium_hanging_weight_follows_the_tension_table() {
    let strain = vec![0.0, 0.002, 0.01, 0.05];
    let tension = vec![0.0, 10.0, 30.0, 80.0];
    let mut c = SystemConfig::frost1999_nominal();
    c.environment.atmosphere = tether_core::atmosphere::Atmosphere::Vacuum;
    c.environment.ground = false;
    c.deployment = Deployment::FullyDeployed {
        direction: Some([0.3, 0.0, -1.0]),
    };
    c.lead.motion = EndMotion::Fixed;
    c.initial.lead_position_m = [0.0, 0.0, 100.0];
    c.initial.lead_velocity_m_s = [0.0; 3];
    c.follower.mass_kg = 2.0;
    c.tether.length_m = 10.0;
    c.tether.linear_density_kg_m = 0.05;
    c.tether.beads = 9;
    c.tether.axial_law = tether_core::config::AxialLaw::Table {
        strain: strain.clone(),
        tension_n: tension.clone(),
    };
    c.tether.axial_stiffness_n =
        tether_core::config::AxialLaw::table_max_slope_n(&strain, &tension);
    c.initial.shape = InitialShape::equilibrium();
    let g = c.environment.gravity_m_s2;
    let p = Params::new(&c).unwrap();
    let e = equilibrium_start(&p).unwrap().unwrap();
    let inverse = |t: f64| {
        let i = (1..tension.len()).find(|&i| t <= tension[i]).unwrap();
        strain[i - 1]
            + (t - tension[i - 1]) * (strain[i] - strain[i - 1]) / (tension[i] - tension[i - 1])
    };
    let n = p.chain.elements;
    let mut worst = 0.0f64;
    for k in 0..n {
        let carried = g * (c.follower.mass_kg + p.chain.bead_mass_kg * (n - 1 - k) as f64);
        let d = (node(&e.state, k + 1) - node(&e.state, k)).norm();
        let eps = d / p.chain.rest_length_m[k] - 1.0;
        worst = worst.max((eps - inverse(carried)).abs() / inverse(carried));
        // The line hangs straight down.
        let u = (node(&e.state, k + 1) - node(&e.state, k)) / d;
        assert!((u.z + 1.0).abs() < 1e-9, "element {k} direction {u:?}");
    }
    println!("table law: largest relative strain error {worst:.2e}");
    assert!(worst < 1e-8, "{worst}");
}
