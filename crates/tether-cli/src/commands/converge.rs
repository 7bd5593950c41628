//! `tether converge SCENARIO [--beads 10,20,50,100,200] [--deployment pop-out,all-out]
//! [--initial-line-out L] [--jobs J] [--grid-rate HZ] [--out DIR] [--quiet]`
//!
//! The bead-count convergence study (Frost 1999, §3.1): writes
//! `converge.csv` (one row per bead count and method: beads, deployment,
//! max follower position error against the finest run of the same method,
//! max line load, steps accepted and rejected, right-hand-side evaluations,
//! wall time, error), `step_density.csv` (deployment, beads, bin start,
//! accepted steps in the 0.5 s bin) and the figures
//! `converge_position_error.png`, `converge_max_load.png`,
//! `converge_steps.png` and `step_density_<method>.png` (figs. 4–8).
//!
//! Before the runs, each one's cost is estimated from DOPRI5's stability
//! bound ([`tether_core::stability::estimate_steps`], as `tether check`
//! prints it): a run estimated to exceed `simulation.max_steps` (it would
//! fail) or [`EXPENSIVE_WORK`] element-steps (minutes of work) gets a
//! warning on standard error, with the estimate (an explicit method's
//! bound: the default `"auto"` integrator needs far fewer steps where the
//! line is stiff). The defaults (10–200 beads, both methods, the thesis'
//! study) finish in about 80 s wall on two shared cores (9.4 s of CPU). A progress bar
//! (standard error, a terminal, not `--quiet`) counts the runs and names
//! the ones running.

use std::io::{self, Write};
use std::path::PathBuf;

use clap::Args;

use super::load_scenario;
use super::progress::progress_bar;
use super::run::default_out_dir;
use super::ScenarioArgs;
use crate::exit::CliError;
use crate::plot::{converge_figures, Display};
use tether_app::converge::{
    case_config, cases, run_convergence_with, ConvergeOptions, ConvergeProgress, Method,
    CONVERGE_COLUMNS,
};
use tether_app::format::{format_number, Dim};
use tether_app::output::atomic::AtomicOutputs;
use tether_app::scenario::Units;

/// Arguments of `tether converge`.
#[derive(Debug, Clone, Args)]
pub struct ConvergeArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Bead counts, comma-separated (the largest is the reference). The
    /// default study (the thesis' 10–200 beads) takes about 80 s wall on two shared
    /// cores.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "10,20,50,100,200",
        value_name = "N,..."
    )]
    pub beads: Vec<usize>,
    /// Deployment methods, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "pop-out,all-out",
        value_name = "METHOD,..."
    )]
    pub deployment: Vec<Method>,
    /// Line out at the start of the all-out runs, in the scenario's length
    /// unit (default: the scenario's own when it is all-out, else 0).
    #[arg(long, value_name = "LENGTH")]
    pub initial_line_out: Option<f64>,
    /// Rate of the common output grid for the position error, Hz.
    #[arg(long, default_value_t = 20.0)]
    pub grid_rate: f64,
    /// Worker threads (default: every core; wall times then include
    /// sharing the machine).
    #[arg(long, short)]
    pub jobs: Option<usize>,
    /// Output directory (default `./<scenario name>-converge/`).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No table and no progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// A run the stability estimate predicts to be expensive: more estimated
/// steps × elements than this (the 100-bead all-out run from zero line out,
/// about 12 s, is 2.3e7) gets a warning before the study starts.
pub const EXPENSIVE_WORK: f64 = 5e7;

/// The upper end of the accepted steps of an all-out run under
/// `simulation.integrator = "auto"` as a fraction of DOPRI5's stability
/// bound (docs/benchmarks.md, the all-out table: 5,684 / 22,942 = 0.25 at 10
/// beads, 29,825 / 231,151 = 0.13 at 100, 51,805 / 462,346 = 0.11 at 200;
/// the run starts under the W-method, so the bound of its short early line
/// does not bind). Pop-out runs use the upper end of
/// [`super::check::W_METHOD_STEP_RATIOS`].
pub const W_METHOD_ALL_OUT_RATIO: f64 = 0.3;

/// Warnings for the study's runs whose estimated steps
/// ([`tether_core::stability::estimate_steps`]) exceed
/// `simulation.max_steps` (they would fail) or whose estimated work
/// (steps × elements) exceeds [`EXPENSIVE_WORK`].
pub fn expensive_runs(base: &tether_core::SystemConfig, opts: &ConvergeOptions) -> Vec<String> {
    let mut out = Vec::new();
    for (method, beads) in cases(opts) {
        let c = case_config(base, opts, method, beads);
        let Ok(e) = tether_core::stability::estimate_steps(&c) else {
            continue;
        };
        let steps = format_number(Some(e.steps.ceil()), Dim::Count);
        let hint = match method {
            Method::AllOut => "fewer beads, or more line out at the start (--initial-line-out)",
            Method::PopOut => "fewer beads",
        };
        // Under "auto" / "rosenbrock" the bound is DOPRI5's, not the run's:
        // the W-method takes the stiff phases (tether check's note).
        let bound = c.solver.method == tether_core::integrator::MethodKind::Dopri5;
        if !bound {
            let (lo, hi) = super::check::W_METHOD_STEP_RATIOS;
            let hi = match method {
                Method::AllOut => W_METHOD_ALL_OUT_RATIO,
                Method::PopOut => hi,
            };
            if lo * e.steps > c.solver.max_steps as f64 {
                out.push(format!(
                    "the {beads}-bead {method} run is estimated to need at least about {} steps \
                     ({lo} x DOPRI5's stability bound of {steps}, the fewest the shipped \
                     scenarios take under simulation.integrator = \"{}\"), more than \
                     simulation.max_steps = {}: it will likely fail; use {hint}, or raise \
                     simulation.max_steps",
                    format_number(Some((lo * e.steps).ceil()), Dim::Count),
                    c.solver.method.as_str(),
                    c.solver.max_steps
                ));
            } else if hi * e.steps * (beads + 1) as f64 > EXPENSIVE_WORK {
                out.push(format!(
                    "the {beads}-bead {method} run is estimated to need up to about {} steps of {} \
                     elements ({hi} x DOPRI5's stability bound of {steps}: simulation.integrator = \
                     \"{}\" takes the stiff phases with the W-method, whose steps accuracy sets): \
                     it may take minutes; use {hint} for a quicker study",
                    format_number(Some((hi * e.steps).ceil()), Dim::Count),
                    beads + 1,
                    c.solver.method.as_str()
                ));
            }
            continue;
        }
        if e.steps > c.solver.max_steps as f64 {
            out.push(format!(
                "the {beads}-bead {method} run is estimated to need at least about {steps} steps \
                 (DOPRI5's stability bound), more than simulation.max_steps = {}: it will fail; \
                 use {hint}, or raise simulation.max_steps",
                c.solver.max_steps
            ));
        } else if e.steps * (beads + 1) as f64 > EXPENSIVE_WORK {
            out.push(format!(
                "the {beads}-bead {method} run is estimated to need at least about {steps} steps \
                 of {} elements (DOPRI5's stability bound; accuracy may ask for several times \
                 more): expect it to take minutes; use {hint} for a quicker study",
                beads + 1
            ));
        }
    }
    out
}

/// Runs `tether converge`.
pub fn converge(a: &ConvergeArgs) -> Result<(), CliError> {
    let s = load_scenario(&a.scenario)?;
    if a.beads.is_empty() || a.beads.contains(&0) {
        return Err(CliError::Settings("--beads needs bead counts >= 1".into()));
    }
    // The scenario's own bounds (tether.beads from 1 to 100000).
    for &n in &a.beads {
        let mut c = s.config().clone();
        c.tether.beads = n;
        c.validate()
            .map_err(|e| CliError::Settings(format!("--beads {n}: {e}")))?;
    }
    if !(a.grid_rate.is_finite() && a.grid_rate > 0.0) {
        return Err(CliError::Settings("--grid-rate must be > 0".into()));
    }
    let mut beads = a.beads.clone();
    beads.sort_unstable();
    beads.dedup();
    let mut methods = a.deployment.clone();
    methods.dedup();
    let opts = ConvergeOptions {
        beads,
        methods,
        grid_rate_hz: a.grid_rate,
        all_out_initial_line_out_m: a.initial_line_out.map(|l| match s.units() {
            Units::Us => l * tether_core::units::FOOT_M,
            Units::Si => l,
        }),
        jobs: a.jobs,
        ..Default::default()
    };
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| default_out_dir(&format!("{}-converge", s.name())));
    for w in expensive_runs(s.config(), &opts) {
        eprintln!("warning: {w}");
    }
    let total = opts.beads.len() * opts.methods.len();
    if !a.quiet {
        eprintln!("running {total} cases ...");
    }
    let bar = progress_bar(total as u64, a.quiet, "runs");
    let running = std::sync::Mutex::new(Vec::<String>::new());
    let study = run_convergence_with(s.config(), &opts, &|p| {
        let mut r = running.lock().unwrap_or_else(|e| e.into_inner());
        match p {
            ConvergeProgress::Started { beads, method, .. } => r.push(format!("{beads} {method}")),
            ConvergeProgress::Finished { row, .. } => {
                let name = format!("{} {}", row.beads, row.deployment);
                r.retain(|x| *x != name);
                bar.println(format!(
                    "{name}: {} in {:.1} s",
                    row.error.as_deref().unwrap_or("done"),
                    row.wall_time_s
                ));
                bar.inc(1);
            }
        }
        bar.set_message(if r.is_empty() {
            String::new()
        } else {
            format!("running {}", r.join(", "))
        });
    });
    bar.finish_and_clear();
    let mut files = AtomicOutputs::new(&dir)?;
    let csv_path = dir.join("converge.csv");
    let f = files.create("converge.csv")?;
    let mut w = csv::Writer::from_writer(io::BufWriter::new(f));
    let mut write = || -> Result<(), csv::Error> {
        w.write_record(CONVERGE_COLUMNS)?;
        for r in &study.runs {
            w.write_record(r.row.record())?;
        }
        w.flush()?;
        Ok(())
    };
    write().map_err(|e| CliError::output(&csv_path, io::Error::other(e)))?;
    drop(w);
    let density_path = dir.join("step_density.csv");
    let f = files.create("step_density.csv")?;
    let mut w = csv::Writer::from_writer(io::BufWriter::new(f));
    let mut write = || -> Result<(), csv::Error> {
        w.write_record(["deployment", "beads", "bin_start_s", "steps"])?;
        for r in &study.runs {
            for (b, c) in r.step_bins.iter().enumerate() {
                w.write_record([
                    r.row.deployment.clone(),
                    r.row.beads.to_string(),
                    format!("{}", b as f64 * opts.bin_s),
                    c.to_string(),
                ])?;
            }
        }
        w.flush()?;
        Ok(())
    };
    write().map_err(|e| CliError::output(&density_path, io::Error::other(e)))?;
    drop(w);
    let mut paths = files.commit()?;
    paths.extend(converge_figures(&dir, &study, s.units()).map_err(CliError::Settings)?);
    if !a.quiet {
        let d = Display(s.units());
        // Written in one piece, so that a closed or full standard output
        // is one error (see `print_out`).
        let mut out: Vec<u8> = Vec::new();
        let _ = writeln!(
            out,
            "{:>6} {:>9} {:>14} {:>14} {:>10} {:>9} {:>10} {:>9}",
            "beads",
            "method",
            format!("pos err ({})", d.length_unit()),
            format!("Tmax ({})", d.force_unit()),
            "accepted",
            "rejected",
            "rhs evals",
            "wall (s)"
        );
        for r in &study.runs {
            let x = &r.row;
            if let Some(e) = &x.error {
                let _ = writeln!(out, "{:>6} {:>9}  error: {e}", x.beads, x.deployment);
                continue;
            }
            let f = |v: Option<f64>, p: usize| v.map_or("—".into(), |v| format!("{v:.p$}"));
            let _ = writeln!(
                out,
                "{:>6} {:>9} {:>14} {:>14} {:>10} {:>9} {:>10} {:>9.2}",
                x.beads,
                x.deployment,
                f(x.max_follower_position_error_m.map(|v| d.length(v)), 3),
                f(x.max_tension_n.map(|v| d.force(v)), 1),
                x.steps_accepted.unwrap_or(0),
                x.steps_rejected.unwrap_or(0),
                x.rhs_evals.unwrap_or(0),
                x.wall_time_s
            );
        }
        for p in paths {
            let _ = writeln!(out, "wrote {}", p.display());
        }
        super::print_out(&out)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    fn convergence_scenario() -> tether_app::scenario::Scenario {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/frost1999/convergence.toml");
        tether_app::scenario::Scenario::from_path(&p).unwrap()
    }

    #[derive(Debug, Parser)]
    struct Wrap {
        #[command(flatten)]
        a: ConvergeArgs,
    }

    #[test]
    fn default_study_is_not_predicted_expensive() {
        // The command's defaults are the library's (10 to 200 beads), and
        // none of their runs is predicted to be expensive under the default
        // integrator (the 200-bead all-out run from zero line out takes
        // 51,805 steps under "auto"); under DOPRI5 alone that run is
        // (650,611 steps, docs/benchmarks.md).
        let w = Wrap::try_parse_from(["converge", "x.toml"]).unwrap();
        let opts = ConvergeOptions::default();
        assert_eq!(w.a.beads, opts.beads);
        assert_eq!(w.a.deployment, opts.methods);
        assert_eq!(opts.beads.last(), Some(&200));
        let mut s = convergence_scenario();
        assert_eq!(expensive_runs(s.config(), &opts), Vec::<String>::new());
        let heavy = ConvergeOptions {
            beads: vec![200],
            methods: vec![Method::AllOut],
            ..Default::default()
        };
        s.set("simulation.integrator=\"dopri5\"").unwrap();
        let w = expensive_runs(s.config(), &heavy);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(
            w[0].contains("200-bead all-out") && w[0].contains("minutes"),
            "{w:?}"
        );
    }
}
