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

use std::io::{self, Write};
use std::path::PathBuf;

use clap::Args;

use super::load_scenario;
use super::run::default_out_dir;
use super::ScenarioArgs;
use crate::exit::CliError;
use crate::plot::{converge_figures, Display};
use tether_app::converge::{run_convergence, ConvergeOptions, Method, CONVERGE_COLUMNS};
use tether_app::output::atomic::AtomicOutputs;
use tether_app::scenario::Units;

/// Arguments of `tether converge`.
#[derive(Debug, Clone, Args)]
pub struct ConvergeArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Bead counts, comma-separated (the largest is the reference).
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
    /// No table.
    #[arg(long, short)]
    pub quiet: bool,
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
    if !a.quiet {
        eprintln!(
            "running {} cases ...",
            opts.beads.len() * opts.methods.len()
        );
    }
    let study = run_convergence(s.config(), &opts);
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
