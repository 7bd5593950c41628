//! A seeded randomised sweep of the four shipped space scenarios and their
//! variants (issue 18, item 2): initial velocities, cut times, retrieval
//! rates, skip-rope speeds and panel positions drawn at random, each run
//! checked from its record, with this file's own geometry:
//!
//! * no straight piece of the line (between nodes and recorded contact
//!   points) meets a panel's plane more than the panel's thickness inside
//!   its edges at any output sample (the plane from the corners, the
//!   crossing point, its distance from each edge's line: the arithmetic of
//!   `val_line_stays_clear_of_panels`);
//! * no run fails;
//! * in the frictionless, elastic, undamped variants (μ = 0, RC = 1, damping
//!   ratio 0, no retrieval) the energy is never gained beyond a tolerance:
//!   E = Σ ½ m v² + Σ m (½ n² y² − 3/2 n² z²) + Σ ½ (EA/l0)(SL − l0)²₊, the
//!   Hill frame's Jacobi integral (the Coriolis terms do no work) plus the
//!   elastic energy over each element's path through its contact points
//!   (with μ = 0 the pieces of an element carry one tension, so that is the
//!   element's elastic energy). A release (1.5 thicknesses of hysteresis),
//!   a slip off a corner and the cut may only lose energy.
//!
//! The run count is `TETHER_SPACE_SWEEP_RUNS` (default 12, the seeded sample
//! the normal test run takes), the seed `TETHER_SPACE_SWEEP_SEED` (default
//! 18), the worker threads `TETHER_SPACE_SWEEP_THREADS` (default 2);
//! `TETHER_SPACE_SWEEP_FIRST` (default 0) skips the runs before it, so a
//! sweep can be split over processes. The full sweep (docs/space.md, *The 1,000-run sweep*):
//!
//! ```sh
//! TETHER_SPACE_SWEEP_RUNS=1000 cargo test --release -p tether-app \
//!     --test val_space_sweep -- --include-ignored --nocapture
//! ```
//!
//! Each run is drawn from the seed and its index alone, so run i is the same
//! in every sweep whatever the count or the threads; a failing run prints
//! its `--set` assignments, to be reproduced with `tether run`.

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use nalgebra::Vector3;
use tether_app::scenario::{apply_sets, Scenario};
use tether_core::config::{Frame, QuadConfig};
use tether_core::{Recorder, Simulation};

type V3 = Vector3<f64>;

/// Output rate of the checked record, Hz.
const RATE_HZ: f64 = 20.0;

/// Largest energy gain allowed in the conservative variants, as a fraction
/// of the energy scale (the initial kinetic plus elastic energy plus the
/// largest |Hill potential| of the follower over the run).
const ENERGY_TOLERANCE: f64 = 1e-3;

const SCENARIOS: [&str; 4] = [
    "solar-panel-swing",
    "too-fast-retrieval",
    "skip-rope-retrieval",
    "severance-recoil",
];

fn scenario_path(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/space")
        .join(format!("{name}.toml"))
}

fn env_usize(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .map(|v| v.parse().unwrap_or_else(|_| panic!("{name}={v}: a count")))
        .unwrap_or(default)
}

/// SplitMix64: run i's numbers depend on the seed and i only.
struct Rng(u64);

impl Rng {
    fn new(seed: u64, run: u64) -> Rng {
        let mut r = Rng(seed ^ run.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        r.next();
        r
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [a, b).
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * ((self.next() >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// A panel's corners shifted by `d`, m, as a `--set` value.
fn shifted(q: &QuadConfig, d: [f64; 3]) -> String {
    let pts: Vec<String> = q
        .corners_m
        .iter()
        .map(|c| format!("[{},{},{}]", c[0] + d[0], c[1] + d[1], c[2] + d[2]))
        .collect();
    format!("[{}]", pts.join(","))
}

/// One run of the sweep: its scenario, its `--set` assignments and whether
/// it is a conservative variant (energy checked).
#[derive(Debug, Clone)]
struct Case {
    run: usize,
    scenario: &'static str,
    sets: Vec<String>,
    conservative: bool,
}

fn draw(seed: u64, run: usize) -> Case {
    let mut r = Rng::new(seed, run as u64);
    let scenario = SCENARIOS[run % 4];
    let base = Scenario::from_path(&scenario_path(scenario)).unwrap();
    let quads = base.config().space.quads.clone();
    let mut sets = Vec::new();
    let f = |x: f64| format!("{x:.4}");
    // The conservative variants: the swing and the recoil (no reel doing
    // work), one run in three.
    let conservative = matches!(scenario, "solar-panel-swing" | "severance-recoil")
        && r.uniform(0.0, 1.0) < 1.0 / 3.0;
    match scenario {
        "solar-panel-swing" => {
            let (vx, vy) = (r.uniform(0.2, 0.9), r.uniform(0.0, 0.45));
            sets.push(format!("follower.velocity=[{},{},0]", f(vx), f(vy)));
            // The wing from y = 2…10 m (as shipped) to −4…4 m (the line
            // reaches its corner), a little up or down and along.
            let d = [
                r.uniform(-1.0, 1.0),
                r.uniform(-6.0, 0.5),
                r.uniform(-0.5, 1.0),
            ];
            sets.push(format!(
                "structure.quad[0].corners={}",
                shifted(&quads[0], d)
            ));
        }
        "too-fast-retrieval" => {
            let rate = r.uniform(0.2, 1.2);
            sets.push(format!("retrieval.rate={}", f(rate)));
            sets.push(format!("follower.velocity=[0,0,{}]", f(-rate)));
            let d = [
                r.uniform(-3.0, 3.0),
                r.uniform(-3.0, 3.0),
                r.uniform(-2.0, 10.0),
            ];
            sets.push(format!(
                "structure.quad[0].corners={}",
                shifted(&quads[0], d)
            ));
        }
        "skip-rope-retrieval" => {
            sets.push(format!(
                "deployment.skip_rope_speed={}",
                f(r.uniform(0.1, 0.8))
            ));
            let rate = r.uniform(0.1, 0.3);
            sets.push(format!("retrieval.rate={}", f(rate)));
            sets.push(format!("follower.velocity=[0,0,{}]", f(-rate)));
            let dz = r.uniform(-2.0, 3.0);
            for (i, q) in quads.iter().enumerate() {
                let d = [0.0, 0.0, dz];
                sets.push(format!("structure.quad[{i}].corners={}", shifted(q, d)));
            }
        }
        "severance-recoil" => {
            sets.push(format!("severance.time={}", f(r.uniform(30.0, 110.0))));
            let d = [
                r.uniform(-2.0, 2.0),
                r.uniform(-2.0, 2.0),
                r.uniform(-1.0, 2.0),
            ];
            sets.push(format!(
                "structure.quad[0].corners={}",
                shifted(&quads[0], d)
            ));
        }
        _ => unreachable!(),
    }
    if conservative {
        sets.push("tether.damping_ratio=0".into());
        for i in 0..quads.len() {
            sets.push(format!("structure.quad[{i}].friction=0"));
            sets.push(format!("structure.quad[{i}].restitution=1"));
        }
    }
    Case {
        run,
        scenario,
        sets,
        conservative,
    }
}

/// How far inside the panel's edges the segment `a → b` meets its plane, m
/// (`None` unless its ends are on opposite sides of the plane).
fn depth_inside(q: &QuadConfig, a: &V3, b: &V3) -> Option<f64> {
    let c: Vec<V3> = q.corners_m.iter().map(|&p| V3::from(p)).collect();
    let k = c.len();
    // The diagonals of a quadrilateral, two edges of a triangle.
    let n = (c[2] - c[0]).cross(&(c[k - 1] - c[1])).normalize();
    let (da, db) = (n.dot(&(a - c[0])), n.dot(&(b - c[0])));
    if da * db >= 0.0 {
        return None;
    }
    let x = a + (b - a) * (da / (da - db));
    (0..k)
        .map(|i| {
            let e = (c[(i + 1) % k] - c[i]).normalize();
            n.cross(&e).dot(&(x - c[i]))
        })
        .reduce(f64::min)
}

/// The nodes at sample k (absorbed beads: NaN) and the pieces of each
/// element in the air: (element from 1, the points from its lead-side node
/// through its contact points to its follower-side node).
fn pieces(rec: &Recorder, k: usize, cut: Option<(usize, f64)>) -> Vec<(usize, Vec<V3>)> {
    let nb = rec.beads;
    let t = rec.time_s[k];
    let mut nodes = vec![V3::from(rec.lead[k].position_m)];
    nodes.extend((0..nb).map(|j| V3::from(rec.bead_position_m[k * nb + j])));
    nodes.push(V3::from(rec.follower[k].position_m));
    let first = (1..nodes.len())
        .find(|&i| nodes[i].iter().all(|x| x.is_finite()))
        .unwrap();
    let mut out = Vec::new();
    for e in 0..nodes.len() - 1 {
        let (a, b) = if e == 0 { (0, first) } else { (e, e + 1) };
        if e > 0 && e < first {
            continue;
        }
        if cut.is_some_and(|(el, ts)| el == e + 1 && t >= ts) {
            continue;
        }
        let mut on: Vec<V3> = rec
            .contacts
            .iter()
            .filter(|(i, c)| *i == k && c.element == e + 1)
            .map(|(_, c)| V3::from(c.point_m))
            .collect();
        on.sort_by(|x, y| (x - nodes[a]).norm().total_cmp(&(y - nodes[a]).norm()));
        let mut pts = vec![nodes[a]];
        pts.extend(on);
        pts.push(nodes[b]);
        out.push((e + 1, pts));
    }
    out
}

/// What one run gave.
#[derive(Debug, Clone)]
struct Outcome {
    case: Case,
    error: Option<String>,
    /// Deepest piece past the thickness, m, and when (s).
    through: Option<(f64, f64)>,
    /// Largest energy gain over the energy scale (conservative runs).
    energy_gain: Option<f64>,
    steps: u64,
    wall_s: f64,
    contacts: usize,
}

fn run_case(case: Case) -> Outcome {
    let mut s = Scenario::from_path(&scenario_path(case.scenario)).unwrap();
    apply_sets(&mut s, &case.sets).unwrap_or_else(|e| panic!("{case:?}: {e}"));
    let c = s.config().clone();
    let start = Instant::now();
    let sim = Simulation::new(&c).unwrap_or_else(|e| panic!("{case:?}: {e}"));
    let chain = sim.params().chain.clone();
    let result = sim.run_recorded(RATE_HZ);
    let wall_s = start.elapsed().as_secs_f64();
    let (summary, rec) = match result {
        Ok(x) => x,
        Err(e) => {
            return Outcome {
                case,
                error: Some(e.to_string()),
                through: None,
                energy_gain: None,
                steps: 0,
                wall_s,
                contacts: 0,
            }
        }
    };
    let cut = c
        .space
        .severance
        .and_then(|sv| sv.element.zip(summary.severance_time_s));
    let mut through: Option<(f64, f64)> = None;
    for k in 0..rec.time_s.len() {
        for (_, pts) in pieces(&rec, k, cut) {
            for w in pts.windows(2) {
                for q in &c.space.quads {
                    if let Some(d) = depth_inside(q, &w[0], &w[1]) {
                        let over = d - q.thickness_m;
                        if over > 1e-9 && through.is_none_or(|(o, _)| over > o) {
                            through = Some((over, rec.time_s[k]));
                        }
                    }
                }
            }
        }
    }
    let energy_gain = case.conservative.then(|| {
        let Frame::Orbital {
            mean_motion_rad_s: n,
        } = c.environment.frame
        else {
            panic!(
                "{:?}: the space scenarios are in the orbital frame",
                case.scenario
            )
        };
        let ea = c.tether.axial_stiffness_n;
        let (m_f, m_b) = (c.follower.mass_kg, chain.bead_mass_kg);
        let nb = rec.beads;
        let potential = |x: &V3| 0.5 * n * n * x.y * x.y - 1.5 * n * n * x.z * x.z;
        let energy = |k: usize| {
            let xf = V3::from(rec.follower[k].position_m);
            let vf = V3::from(rec.follower[k].velocity_m_s);
            let mut e = m_f * (0.5 * vf.norm_squared() + potential(&xf));
            let mut scale = 0.5 * m_f * vf.norm_squared() + m_f * potential(&xf).abs();
            for j in 0..nb {
                let x = V3::from(rec.bead_position_m[k * nb + j]);
                let v = V3::from(rec.bead_velocity_m_s[k * nb + j]);
                if x.iter().all(|c| c.is_finite()) {
                    e += m_b * (0.5 * v.norm_squared() + potential(&x));
                }
            }
            for (el, pts) in pieces(&rec, k, cut) {
                let sl: f64 = pts.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
                let l0 = chain.rest_length_m[el - 1];
                if sl > l0 {
                    let u = 0.5 * ea / l0 * (sl - l0) * (sl - l0);
                    e += u;
                    scale += u;
                }
            }
            (e, scale)
        };
        let (e0, mut scale) = energy(0);
        let mut worst = f64::NEG_INFINITY;
        let mut series = Vec::with_capacity(rec.time_s.len());
        for k in 0..rec.time_s.len() {
            let (e, s) = energy(k);
            scale = scale.max(s);
            series.push(e);
        }
        for e in series {
            worst = worst.max((e - e0) / scale);
        }
        worst
    });
    Outcome {
        case,
        error: None,
        through,
        energy_gain,
        steps: summary.steps_accepted,
        wall_s,
        contacts: summary.contacts,
    }
}

#[test]
#[ignore = "seeded space sweep: 12 runs (~15 s); TETHER_SPACE_SWEEP_RUNS=1000 for the full sweep"]
fn val_space_sweep_keeps_the_line_clear_and_conserves_energy() {
    let runs = env_usize("TETHER_SPACE_SWEEP_RUNS", 12);
    // Runs `first..runs` only: a sweep split over processes.
    let first = env_usize("TETHER_SPACE_SWEEP_FIRST", 0);
    let seed = env_usize("TETHER_SPACE_SWEEP_SEED", 18) as u64;
    let threads = env_usize("TETHER_SPACE_SWEEP_THREADS", 2).max(1);
    let next = AtomicUsize::new(first);
    let done: Mutex<Vec<Outcome>> = Mutex::new(Vec::with_capacity(runs));
    let start = Instant::now();
    std::thread::scope(|sc| {
        for _ in 0..threads {
            sc.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= runs {
                    break;
                }
                let o = run_case(draw(seed, i));
                if o.error.is_some() || o.through.is_some() {
                    eprintln!("run {i}: {o:?}");
                }
                // One line per run, so that a sweep stopped early still
                // says what it found.
                eprintln!(
                    "sweep-run {i} {} failed={} through={:?} gain={:?} steps={} wall={:.2}",
                    o.case.scenario,
                    o.error.is_some(),
                    o.through,
                    o.energy_gain,
                    o.steps,
                    o.wall_s
                );
                let mut d = done.lock().unwrap();
                d.push(o);
                if d.len().is_multiple_of(50) {
                    eprintln!("{} runs, {:.0} s", d.len(), start.elapsed().as_secs_f64());
                }
            });
        }
    });
    let wall = start.elapsed().as_secs_f64();
    let mut all = done.into_inner().unwrap();
    all.sort_by_key(|o| o.case.run);
    println!(
        "space sweep: runs {first}..{runs}, seed {seed}, {threads} threads, {wall:.1} s wall\n\
         | scenario | runs | failed | through a panel | with contact | conservative | worst energy gain | wall time per run, s (mean / max) | steps (mean / max) |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    for name in SCENARIOS {
        let of: Vec<&Outcome> = all.iter().filter(|o| o.case.scenario == name).collect();
        if of.is_empty() {
            continue;
        }
        let n = of.len() as f64;
        let gains: Vec<f64> = of.iter().filter_map(|o| o.energy_gain).collect();
        println!(
            "| {name} | {} | {} | {} | {} | {} | {} | {:.2} / {:.2} | {:.0} / {} |",
            of.len(),
            of.iter().filter(|o| o.error.is_some()).count(),
            of.iter().filter(|o| o.through.is_some()).count(),
            of.iter().filter(|o| o.contacts > 0).count(),
            gains.len(),
            gains
                .iter()
                .cloned()
                .reduce(f64::max)
                .map_or("–".into(), |g| format!("{g:.2e}")),
            of.iter().map(|o| o.wall_s).sum::<f64>() / n,
            of.iter().map(|o| o.wall_s).fold(0.0, f64::max),
            of.iter().map(|o| o.steps as f64).sum::<f64>() / n,
            of.iter().map(|o| o.steps).max().unwrap_or(0),
        );
    }
    let failed: Vec<&Outcome> = all.iter().filter(|o| o.error.is_some()).collect();
    let through: Vec<&Outcome> = all.iter().filter(|o| o.through.is_some()).collect();
    let gained: Vec<&Outcome> = all
        .iter()
        .filter(|o| o.energy_gain.is_some_and(|g| g > ENERGY_TOLERANCE))
        .collect();
    for o in failed.iter().chain(&through).chain(&gained) {
        println!(
            "run {} {} {:?}: error {:?}, through {:?}, energy gain {:?}",
            o.case.run, o.case.scenario, o.case.sets, o.error, o.through, o.energy_gain
        );
    }
    assert!(
        failed.is_empty() && through.is_empty() && gained.is_empty(),
        "{} failed, {} through a panel, {} gained energy beyond {ENERGY_TOLERANCE:e}",
        failed.len(),
        through.len(),
        gained.len()
    );
}
