//! Holds the project to the values `docs/frost1999.md` documents for the
//! thesis studies, within the tolerances stated there (the table
//! "Regression values").
//!
//! Every case runs in-process. The 20-bead cases take a few seconds in any
//! build. The 100-bead (and 50-bead all-out) cases take 2–4 s each in a
//! release build but far longer in a debug build: their tests are
//! `#[ignore]`d in debug builds only (`cargo test --release`, what
//! `scripts/test-all.sh` and CI run, runs them; so does
//! `cargo test -- --include-ignored`). None returns early.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use tether_app::optimize::{cost::ReelCost, Law, Limits, Transform};
use tether_app::scenario::{apply_sets, Scenario};
use tether_app::sweep::{
    metric_values, run_config, run_config_transient, METRIC_COLUMNS, TRANSIENT_COLUMN,
};
use tether_core::units::{FOOT_M, POUND_FORCE_N};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scenario_path(name: &str) -> PathBuf {
    repo().join(format!("scenarios/frost1999/{name}.toml"))
}

fn load(name: &str, sets: &[&str]) -> Scenario {
    let mut s = Scenario::from_path(&scenario_path(name)).unwrap();
    let sets: Vec<String> = sets.iter().map(|x| x.to_string()).collect();
    apply_sets(&mut s, &sets).unwrap();
    s
}

/// Every metric of a run (SI, by `envelope.csv` column), with the transient
/// line load.
type Metrics = HashMap<String, Option<f64>>;

fn in_process(name: &str, sets: &[&str]) -> Metrics {
    let s = load(name, sets);
    let (summary, transient) = run_config_transient(s.config()).unwrap();
    let mut m: Metrics = METRIC_COLUMNS
        .iter()
        .map(|c| c.to_string())
        .zip(metric_values(&summary))
        .collect();
    m.insert(TRANSIENT_COLUMN.to_string(), Some(transient));
    m
}

/// Runs a 100-bead case in-process. They take 2–4 s each in a release
/// build and far longer in a debug build, so the tests that use them are
/// `#[ignore]`d in debug builds (`cargo test --release` runs them, and so
/// does `--include-ignored` in any build); no test skips itself.
fn heavy(name: &str, sets: &[&str]) -> Metrics {
    in_process(name, sets)
}

fn get(m: &Metrics, k: &str) -> f64 {
    m.get(k)
        .copied()
        .flatten()
        .unwrap_or_else(|| panic!("{k} missing: {m:?}"))
}

/// Checks `value` against the documented `expected` within `tol` (absolute
/// when `relative` is false).
fn close(what: &str, value: f64, expected: f64, tol: f64, relative: bool) {
    let err = if relative {
        (value - expected).abs() / expected.abs()
    } else {
        (value - expected).abs()
    };
    assert!(
        err <= tol,
        "{what}: {value} differs from the documented {expected} by {err} (tolerance {tol}{})",
        if relative { " relative" } else { "" }
    );
}

const LBF: f64 = POUND_FORCE_N;
const FT: f64 = FOOT_M;

// ---- documented values (docs/frost1999.md, "Regression values") ----
// Tolerances: times 1 %, steady-state times 0.5 s, loads 3 %, rates 1 %,
// ranges 0.5 %, accelerations 3 %.

/// The nominal case at 20 beads (the bead count of the envelope studies).
#[test]
fn regress_nominal_20_beads() {
    let m = in_process("nominal", &["tether.beads=20"]);
    close(
        "full-out time",
        get(&m, "line_fully_out_time_s"),
        5.5525,
        0.01,
        true,
    );
    close("snatch time", get(&m, "snatch_time_s"), 5.7545, 0.01, true);
    close(
        "max tension (lbf)",
        get(&m, "max_tension_n") / LBF,
        1988.1,
        0.03,
        true,
    );
    close(
        "max follower accel (g)",
        get(&m, "max_follower_accel_g"),
        90.73,
        0.03,
        true,
    );
    close(
        "max line-out rate (ft/s)",
        get(&m, "max_line_out_rate_m_s") / FT,
        301.23,
        0.01,
        true,
    );
    close(
        "time to steady state",
        get(&m, "time_to_steady_state_s"),
        16.17,
        0.5,
        false,
    );
    close(
        "lead range (ft)",
        get(&m, "lead_range_m") / FT,
        17876.9,
        0.005,
        true,
    );
    close(
        "lead impact deviation (ft)",
        get(&m, "lead_impact_deviation_m") / FT,
        -1216.8,
        0.02,
        true,
    );
}

/// Table 2 nominal case, 100 beads, pop-out, no reel resistance.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "100-bead runs: slow in a debug build; cargo test --release runs them"
)]
fn regress_nominal_100_beads() {
    let m = heavy("nominal", &[]);
    let full = get(&m, "line_fully_out_time_s");
    assert!(
        full < 5.67,
        "the thesis: fully out in less than 5.67 s, got {full}"
    );
    close("full-out time", full, 5.5523, 0.01, true);
    close("snatch time", get(&m, "snatch_time_s"), 5.7543, 0.01, true);
    close(
        "snatch load (lbf)",
        get(&m, "max_tension_n") / LBF,
        2021.8,
        0.03,
        true,
    );
    close(
        "transient load (lbf)",
        get(&m, TRANSIENT_COLUMN) / LBF,
        2021.8,
        0.03,
        true,
    );
    close(
        "max follower accel (g)",
        get(&m, "max_follower_accel_g"),
        83.49,
        0.03,
        true,
    );
    close(
        "time to steady state",
        get(&m, "time_to_steady_state_s"),
        16.11,
        0.5,
        false,
    );
    close(
        "lead range (ft)",
        get(&m, "lead_range_m") / FT,
        17874.2,
        0.005,
        true,
    );
    close(
        "untethered lead range (ft)",
        get(&m, "untethered_lead_range_m") / FT,
        19093.7,
        0.005,
        true,
    );
}

/// Section 4.1 with the thesis' resistance parameters.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "100-bead runs: slow in a debug build; cargo test --release runs them"
)]
fn regress_reel_laws_at_the_thesis_parameters() {
    let nominal = heavy("nominal", &[]);
    let rate = heavy("reel-line-out-rate", &[]);
    let line = heavy("reel-line-out", &[]);
    let t0 = get(&nominal, TRANSIENT_COLUMN);
    // Line-out-rate law: a plateau near 42 ft/s, slow pay-out.
    close(
        "rate law: line-out-rate plateau (ft/s)",
        get(&rate, "max_line_out_rate_m_s") / FT,
        43.095,
        0.01,
        true,
    );
    close(
        "rate law: full-out time",
        get(&rate, "line_fully_out_time_s"),
        23.498,
        0.01,
        true,
    );
    close(
        "rate law: time to steady state",
        get(&rate, "time_to_steady_state_s"),
        26.93,
        0.5,
        false,
    );
    close(
        "rate law: transient load (lbf)",
        get(&rate, TRANSIENT_COLUMN) / LBF,
        869.3,
        0.03,
        true,
    );
    close(
        "rate law: load reduction (%)",
        100.0 * (1.0 - get(&rate, TRANSIENT_COLUMN) / t0),
        57.0,
        2.0,
        false,
    );
    // Line-out law: fast pay-out, slowed before snatch.
    close(
        "line-out law: peak line-out rate (ft/s)",
        get(&line, "max_line_out_rate_m_s") / FT,
        209.06,
        0.01,
        true,
    );
    close(
        "line-out law: full-out time",
        get(&line, "line_fully_out_time_s"),
        13.096,
        0.01,
        true,
    );
    close(
        "line-out law: time to steady state",
        get(&line, "time_to_steady_state_s"),
        18.54,
        0.5,
        false,
    );
    close(
        "line-out law: transient load (lbf)",
        get(&line, TRANSIENT_COLUMN) / LBF,
        421.4,
        0.03,
        true,
    );
    close(
        "line-out law: load reduction (%)",
        100.0 * (1.0 - get(&line, TRANSIENT_COLUMN) / t0),
        79.2,
        2.0,
        false,
    );
}

/// Section 3.2: drag ratio 5 at mass ratio 1 %; section 3.3: drag ratio 5
/// at mass ratio 100 %.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "100-bead runs: slow in a debug build; cargo test --release runs them"
)]
fn regress_drag_ratio_five() {
    let m = heavy("drag-ratio-mass1pct", &["follower.drag_ratio=5"]);
    let loss = 100.0 * (1.0 - get(&m, "lead_range_m") / get(&m, "untethered_lead_range_m"));
    close("range loss at drag ratio 5 (%)", loss, 13.8, 0.3, false);
    close(
        "full-out time at drag ratio 5",
        get(&m, "line_fully_out_time_s"),
        4.152,
        0.01,
        true,
    );
    let h = heavy("drag-ratio-mass100pct", &["follower.drag_ratio=5"]);
    close(
        "mass 100 %: first snatch",
        get(&h, "snatch_time_s"),
        24.906,
        0.01,
        true,
    );
    close(
        "mass 100 %: time of the largest load",
        get(&h, "max_tension_time_s"),
        34.67,
        0.01,
        true,
    );
    close(
        "mass 100 %: largest load (lbf)",
        get(&h, "max_tension_n") / LBF,
        4011.0,
        0.03,
        true,
    );
}

/// Section 3.1: the all-out method predicts lower loads and takes many
/// more steps than pop-out (50 beads).
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "100-bead runs: slow in a debug build; cargo test --release runs them"
)]
fn regress_deployment_methods_at_50_beads() {
    let pop = heavy("convergence", &["tether.beads=50"]);
    let all = heavy(
        "convergence",
        &["tether.beads=50", "deployment.method=all-out"],
    );
    close(
        "pop-out max load (lbf)",
        get(&pop, "max_tension_n") / LBF,
        2019.7,
        0.03,
        true,
    );
    close(
        "all-out max load (lbf)",
        get(&all, "max_tension_n") / LBF,
        1655.8,
        0.03,
        true,
    );
    let steps = |m: &Metrics| get(m, "steps_accepted") + get(m, "steps_rejected");
    // The short early line of all-out deployment is stiff: it costs more
    // steps than pop-out (more than 10× under DOPRI5 alone; about 1.2× with
    // the default automatic switching, which starts an all-out run under
    // the L-stable method: docs/benchmarks.md, the all-out table).
    assert!(
        steps(&all) > 1.1 * steps(&pop),
        "all-out {} vs pop-out {} steps",
        steps(&all),
        steps(&pop)
    );
}

/// The line-out optimum found at 20 beads beats the thesis' parameters on
/// this model's cost (two runs, not the whole optimisation).
#[test]
fn regress_line_out_optimum_beats_the_thesis_parameters() {
    let s = load("nominal", &["tether.beads=20"]);
    let mut base = s.config().clone();
    base.reel.resistance = tether_core::reel::ResistanceLaw::None;
    let reference = run_config(&base).unwrap().lead_impact_deviation_m;
    let cost = ReelCost {
        base: s.config().clone(),
        law: Law::LineOut,
        limits: Limits::maximum(Law::LineOut),
        weights: [1.0; 4],
        transform: Transform::for_law(Law::LineOut),
        deviation_offset_m: reference,
        log: Default::default(),
    };
    let [t1, t2] = Law::LineOut.thesis_optimum_si();
    let thesis = cost.evaluate(t1, t2);
    let ours = cost.evaluate(0.238881 * LBF / FT, 310.650 * FT);
    close(
        "J at the thesis' parameters",
        thesis.cost,
        2.076,
        0.02,
        true,
    );
    close("J at the documented optimum", ours.cost, 1.3999, 0.02, true);
    assert!(ours.cost < thesis.cost);
    let tss = ours.summary.unwrap().time_to_steady_state_s.unwrap();
    close(
        "time to steady state at the optimum",
        tss,
        10.34,
        0.5,
        false,
    );
}
