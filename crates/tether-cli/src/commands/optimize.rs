//! `tether optimize SCENARIO --law line-out|line-out-rate [--limits maximum|conservative|FILE]
//! [--weights C1,C2,C3,C4] [--starts K] [--jobs J] [--max-iters N] [--deviation-from REF]
//! [--search-tol auto|same|TOL] [--out DIR]`
//!
//! Minimises J = C1·Tg + C2·tss + C3·Tt + C4·|d| + barrier over the reel
//! law's (R1, R2) with argmin's Nelder–Mead from K starts in parallel (see
//! [`tether_app::optimize`] and [`tether_app::optimize::cost`] for the barrier, the
//! transform that keeps R ≥ 0, and the starts). Prints R1 and R2 in the
//! scenario's units and SI, J, and each constrained quantity beside its
//! limit; writes `optimum.json` (all of that, every start and the optimum
//! run's summary) and `history.csv` (one row per cost evaluation: `start`,
//! `iteration`, `r1`, `r2` in the scenario's units, `cost`, `best_cost`).
//!
//! The search runs at a looser integration tolerance than the scenario's
//! (`--search-tol`, default `auto`: ten times the scenario's, at most 1e-5,
//! [`tether_app::optimize::default_search_tolerance`]); the best point is
//! then run again at the scenario's own tolerances, and J, the quantities
//! and the optimum's summary printed and written are that run's.
//! `--search-tol same` searches at the scenario's tolerances.
//!
//! A progress bar on standard error (when it is a terminal, not with
//! `--quiet`) counts the Nelder–Mead iterations of every start, with the
//! runs made and the lowest J so far.
//!
//! Limits files are TOML with `max_accel_g`, `max_tss_s`,
//! `max_tension_n` or `max_tension_lbf`, and `max_abs_deviation_m` or
//! `max_abs_deviation_ft`.

use std::io::{self, Write};
use std::path::PathBuf;

use clap::{Args, ValueEnum};

use super::load_scenario;
use super::progress::optimize_bar;
use super::run::default_out_dir;
use super::ScenarioArgs;
use crate::exit::CliError;
use crate::plot::Display;
use tether_app::optimize::{
    default_search_tolerance, limits_from_arg, optimize_config_controlled, optimum_document,
    weights_of, DeviationReference, Law, NelderMeadOptions, OptimizeOptions, OptimizeResult,
};
use tether_app::output::atomic::AtomicOutputs;
use tether_app::output::summary_json::write_json;
use tether_app::scenario::Units;

/// Where the impact deviation d is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DeviationFrom {
    /// The same system without reel resistance.
    NoResistance,
    /// The untethered lead.
    Untethered,
}

/// Arguments of `tether optimize`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// The resistance law whose R1, R2 are optimised.
    #[arg(long, value_name = "LAW")]
    pub law: Law,
    /// Allowables: maximum, conservative (Frost 1999, Table 1) or a TOML file
    /// with max_accel_g, max_tss_s, max_tension_n (or max_tension_lbf) and
    /// max_abs_deviation_m (or max_abs_deviation_ft).
    #[arg(long, default_value = "maximum", value_name = "SET|FILE")]
    pub limits: String,
    /// Weights C1..C4 of Tg, tss, Tt, |d| (each term is divided by its limit).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "1,1,1,1",
        value_name = "C1,C2,C3,C4"
    )]
    pub weights: Vec<f64>,
    /// Number of starts (run in parallel).
    #[arg(long, default_value_t = 4)]
    pub starts: usize,
    /// Worker threads (default: every core).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Most Nelder–Mead iterations per start.
    #[arg(long, default_value_t = 60)]
    pub max_iters: u64,
    /// Where the lead impact deviation d is measured from.
    #[arg(long, value_enum, default_value_t = DeviationFrom::NoResistance)]
    pub deviation_from: DeviationFrom,
    /// Integration tolerance (rtol = atol) of the search runs: `auto` (ten
    /// times the scenario's, at most 1e-5), `same` (the scenario's) or a
    /// number > 0; the optimum is rerun at the scenario's own tolerances.
    #[arg(long, default_value = "auto", value_name = "auto|same|TOL")]
    pub search_tol: String,
    /// Output directory (default `./<scenario name>-optimize/`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print nothing but errors (no progress bar).
    #[arg(long, short)]
    pub quiet: bool,
}

/// The report of an optimum as text (scenario units and SI).
pub fn report(r: &OptimizeResult, units: Units) -> String {
    let d = Display(units);
    let (r1, r2) = r.law.to_units(r.r1, r.r2, units);
    let (u1, u2) = r.law.units(units);
    let (s1, s2) = r.law.units(Units::Si);
    let mut t = String::new();
    t.push_str(&format!("law: {}\n", r.law));
    t.push_str(&format!("R1 = {r1:.6} {u1}   ({:.6} {s1})\n", r.r1));
    t.push_str(&format!("R2 = {r2:.6} {u2}   ({:.6} {s2})\n", r.r2));
    t.push_str(&format!(
        "J  = {:.6}   ({})\n\n",
        r.cost,
        if r.feasible() {
            "every quantity within its limit"
        } else {
            "INFEASIBLE: a quantity is at or beyond its limit"
        }
    ));
    let q = &r.quantities;
    let l = &r.limits;
    let f = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.3}"));
    let rows = [
        ("max follower acceleration (g)", q.accel_g, l.max_accel_g),
        ("time to steady state (s)", q.tss_s, l.max_tss_s),
        (
            &*format!("max line load ({})", d.force_unit()),
            q.tension_n.map(|x| d.force(x)),
            d.force(l.max_tension_n),
        ),
        (
            &*format!("|lead impact deviation| ({})", d.length_unit()),
            q.deviation_m.map(|x| d.length(x.abs())),
            d.length(l.max_abs_deviation_m),
        ),
    ];
    t.push_str(&format!(
        "{:<34} {:>12} {:>12}\n",
        "quantity", "value", "limit"
    ));
    for (name, v, lim) in rows {
        t.push_str(&format!("{name:<34} {:>12} {:>12.3}\n", f(v), lim));
    }
    let evals: usize = r.starts.iter().map(|s| s.evaluations).sum();
    t.push_str(&format!("\n{} starts, {evals} runs\n", r.starts.len()));
    if let Some(tol) = r.search_tolerance {
        t.push_str(&format!(
            "(searched at rtol = atol = {tol:e}; the optimum above rerun at the scenario's tolerances)\n"
        ));
    }
    t
}

/// The search tolerance of `--search-tol` for a scenario with tolerances
/// `rtol`, `atol`.
pub fn search_tolerance(arg: &str, rtol: f64, atol: f64) -> Result<Option<f64>, CliError> {
    match arg {
        "auto" => Ok(default_search_tolerance(rtol, atol)),
        "same" => Ok(None),
        x => match x.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(Some(v)),
            _ => Err(CliError::Settings(format!(
                "--search-tol: expected auto, same or a number > 0, got {x:?}"
            ))),
        },
    }
}

/// Runs `tether optimize`.
pub fn optimize(a: &OptimizeArgs) -> Result<(), CliError> {
    let s = load_scenario(&a.scenario)?;
    let search = search_tolerance(
        &a.search_tol,
        s.config().solver.rtol,
        s.config().solver.atol,
    )?;
    let limits =
        limits_from_arg(&a.limits, a.law).map_err(|e| CliError::Settings(e.to_string()))?;
    let weights = weights_of(&a.weights)?;
    if a.starts == 0 {
        return Err(CliError::Settings("--starts must be at least 1".into()));
    }
    let opts = OptimizeOptions {
        nelder_mead: NelderMeadOptions {
            max_iters: a.max_iters,
            ..Default::default()
        },
        deviation: match a.deviation_from {
            DeviationFrom::NoResistance => DeviationReference::NoResistance,
            DeviationFrom::Untethered => DeviationReference::Untethered,
        },
        search_tolerance: search,
    };
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&format!("{}-optimize", s.name())));
    if !a.quiet {
        eprintln!("optimising the {} law from {} starts ...", a.law, a.starts);
    }
    let bar = optimize_bar(1, a.starts, a.max_iters, a.quiet);
    let on_progress = |d: usize, t: usize| bar.report(d, t);
    let ctl = tether_app::control::Control::new().with_progress(&on_progress);
    let r = optimize_config_controlled(
        s.config(),
        a.law,
        &limits,
        weights,
        a.starts,
        a.jobs,
        &opts,
        &ctl,
    );
    bar.bar.finish_and_clear();
    let r = r.map_err(|e| CliError::Settings(e.to_string()))?;
    let units = s.units();
    let mut files = AtomicOutputs::new(&dir)?;
    let json_path = dir.join("optimum.json");
    let f = files.create("optimum.json")?;
    write_json(
        io::BufWriter::new(f),
        &optimum_document(&r, units, s.name()),
    )
    .map_err(|e| CliError::output(&json_path, e))?;
    let hist_path = dir.join("history.csv");
    let f = files.create("history.csv")?;
    let mut w = csv::Writer::from_writer(io::BufWriter::new(f));
    let mut write = || -> Result<(), csv::Error> {
        w.write_record(["start", "iteration", "r1", "r2", "cost", "best_cost"])?;
        for h in &r.history {
            let (r1, r2) = r.law.to_units(h.r1, h.r2, units);
            w.write_record([
                h.start.to_string(),
                h.iteration.to_string(),
                format!("{r1}"),
                format!("{r2}"),
                format!("{}", h.cost),
                format!("{}", h.best_cost),
            ])?;
        }
        w.flush()?;
        Ok(())
    };
    write().map_err(|e| CliError::output(&hist_path, io::Error::other(e)))?;
    drop(w);
    let paths = files.commit()?;
    if !a.quiet {
        // Written in one piece, so that a closed or full standard output
        // is one error (see `print_out`).
        let mut out: Vec<u8> = Vec::new();
        let _ = write!(out, "{}", report(&r, units));
        for p in paths {
            let _ = writeln!(out, "wrote {}", p.display());
        }
        super::print_out(&out)?;
    }
    Ok(())
}
