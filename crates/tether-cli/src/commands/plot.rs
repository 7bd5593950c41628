//! `tether plot DIR/run.mcap [--untethered] [--out DIR] [--units si|us]`,
//! `tether plot A/run.mcap B/run.mcap … [--labels A,B,…] [--untethered] --out DIR`, or
//! `tether plot DIR/envelope.csv [--limits SET|FILE] [--law LAW] [--units si|us] [--out DIR]`
//!
//! Given an `envelope.csv` (from `tether envelope`), redraws its figures in
//! the file's unit system (its `units` column: the parameter values are in
//! the scenario's units), the metrics converted to it; the figure files are
//! named after their axes' units (`max_tension_lbf.png` in US units). A file
//! without a `units` column (written before it existed) is drawn in SI
//! unless `--units` says otherwise. A grid sweep's file (two parameter
//! columns) gets its contour figures, a file with a `deployment` column one
//! curve (or contour panel) per method.
//!
//! Reads a run's MCAP file and draws, into the output directory (default:
//! the MCAP file's directory): `shape_sequence.png` (the tether in the x–z
//! plane relative to the lead at about 12 times, the element of maximum
//! tension marked with a diamond; thesis figs. 11 and 18),
//! `trajectory.png` (altitude against range of both bodies),
//! `line_out.png` (line out and line-out rate against time), `speeds.png`
//! and `tension_ends.png` (tension of the elements at the lead and at the
//! follower). Units: the scenario's (from the file's metadata) unless
//! `--units` is given.
//!
//! Given several MCAP files (drop runs), overlays them into `--out`: one
//! colour per run, named by `--labels` (default: each file's directory
//! name): `trajectory.png` (leads solid, followers dashed; thesis figs. 9,
//! 16, 21, 27), `line_out.png` (figs. 10, 17, 22, 33, 34), `speeds.png`
//! (leads above followers: figs. 12–13, 19–20, 23–24, 28–29),
//! `tension_ends.png` (lead end above follower end: figs. 30–32) and, when
//! every run has its `summary.json` beside its `run.mcap`, `maxima.png`
//! (bars of the transient line load, the follower's largest acceleration
//! and the time to steady state: figs. 35–37). Units: `--units`, else the
//! first run's scenario's.
//!
//! `--untethered` adds the untethered lead (the lead alone, released as in
//! the run's scenario, flown to the ground: [`crate::plot::untethered`]) to
//! the trajectory and speed figures, once per distinct lead flight.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use clap::Args;

use super::UnitSystem;
use crate::exit::CliError;
use crate::plot::{plot_overlay, plot_run_with, read_run, untethered_lead, LabelledRun, RunRecord};
use tether_app::scenario::Units;
use tether_core::Summary;

/// Arguments of `tether plot`.
#[derive(Debug, Clone, Args)]
pub struct PlotArgs {
    /// The run's MCAP file (written by `tether run`), several runs' MCAP
    /// files to overlay, or one envelope.csv.
    #[arg(value_name = "RUN.MCAP...|ENVELOPE.CSV", required = true, num_args = 1..)]
    pub mcap: Vec<PathBuf>,
    /// Legend names of the overlaid runs, comma-separated, one per MCAP
    /// file (default: each file's directory name).
    #[arg(long, value_delimiter = ',', value_name = "NAME,...")]
    pub labels: Vec<String>,
    /// Also draw the untethered lead (the lead alone, released as in the
    /// run's scenario) on the trajectory and speed figures.
    #[arg(long)]
    pub untethered: bool,
    /// For an envelope.csv: the allowables to draw (maximum, conservative
    /// or a TOML file).
    #[arg(long, value_name = "SET|FILE")]
    pub limits: Option<String>,
    /// For an envelope.csv: the law of the limit set (default
    /// line-out-rate) and of the title.
    #[arg(long, value_name = "LAW")]
    pub law: Option<tether_app::optimize::Law>,
    /// Output directory (default: the MCAP file's directory; required for
    /// several runs).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Units of the figures (default: the scenario's, as recorded in the MCAP
    /// file or in envelope.csv's `units` column).
    #[arg(long, value_enum)]
    pub units: Option<UnitSystem>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// The directory a file is in (`.` for a bare name).
fn parent_dir(p: &Path) -> PathBuf {
    p.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), |p| p.to_path_buf())
}

/// Prints `wrote …` for each path, in one piece (so that a closed or full
/// standard output is one error, see `print_out`).
fn report(written: &[PathBuf], notes: &[String], quiet: bool) -> Result<(), CliError> {
    for n in notes {
        super::print_err(&format!("note: {n}"));
    }
    if quiet {
        return Ok(());
    }
    let mut out: Vec<u8> = Vec::new();
    for p in written {
        let _ = writeln!(out, "wrote {}", p.display());
    }
    super::print_out(&out)
}

/// The units of the figures: `--units`, else the run's scenario's.
fn units_of(a: &PlotArgs, rec: &RunRecord) -> Units {
    match a.units {
        Some(UnitSystem::Si) => Units::Si,
        Some(UnitSystem::Us) => Units::Us,
        None => Units::parse(rec.units()).unwrap_or(Units::Si),
    }
}

/// The untethered lead of the run read from `path`, or a usage error
/// naming the file.
fn untethered_of(
    path: &Path,
    rec: &RunRecord,
) -> Result<crate::plot::mcap_read::BodyTrack, CliError> {
    if rec.is_space() {
        return Err(CliError::Settings(format!(
            "{}: --untethered: a space-tether run has no untethered lead to draw",
            path.display()
        )));
    }
    untethered_lead(rec, &parent_dir(path)).map_err(|e| {
        CliError::Settings(format!(
            "{}: --untethered: cannot fly the untethered lead: {e}",
            path.display()
        ))
    })
}

/// The summary in the `summary.json` beside `mcap`, if it is there and
/// readable.
fn summary_beside(mcap: &Path) -> Result<Summary, String> {
    let path = parent_dir(mcap).join("summary.json");
    let bytes = tether_app::input::read_capped(&path, tether_app::input::TEXT_LIMIT_BYTES)
        .map_err(|e| format!("no summary.json beside {} ({e})", mcap.display()))?;
    let doc: serde_json::Value = serde_json::from_slice(&bytes)
        .map_err(|e| format!("{}: not JSON ({e})", path.display()))?;
    if doc.get("max_tension_n").and_then(|v| v.as_f64()).is_none() {
        return Err(format!("{}: not a tether summary.json", path.display()));
    }
    let v: Vec<Option<f64>> = tether_app::sweep::METRIC_COLUMNS
        .iter()
        .map(|k| doc.get(*k).and_then(|x| x.as_f64()))
        .collect();
    Ok(tether_app::sweep::summary_from_metrics(&v))
}

/// Runs `tether plot`.
pub fn plot(a: &PlotArgs) -> Result<(), CliError> {
    let csv = a
        .mcap
        .iter()
        .any(|p| p.extension().is_some_and(|e| e == "csv"));
    if csv {
        if a.mcap.len() > 1 {
            return Err(CliError::Settings(
                "an envelope.csv is drawn alone: give one envelope.csv, or run.mcap files to overlay"
                    .into(),
            ));
        }
        if a.untethered || !a.labels.is_empty() {
            return Err(CliError::Settings(
                "--labels and --untethered are for run.mcap files, not an envelope.csv".into(),
            ));
        }
        return plot_envelope(a);
    }
    if a.mcap.len() > 1 {
        return plot_several(a);
    }
    if !a.labels.is_empty() {
        return Err(CliError::Settings(
            "--labels names overlaid runs: give two or more run.mcap files".into(),
        ));
    }
    let path = &a.mcap[0];
    let rec = read_run(path).map_err(CliError::Settings)?;
    let units = units_of(a, &rec);
    let free = if a.untethered {
        Some(untethered_of(path, &rec)?)
    } else {
        None
    };
    let dir = a.out.clone().unwrap_or_else(|| parent_dir(path));
    let written = plot_run_with(&rec, &dir, units, free.as_ref())
        .map_err(|e| CliError::output(&dir, io::Error::other(e)))?;
    report(&written, &[], a.quiet)
}

/// `tether plot A/run.mcap B/run.mcap …`: the runs overlaid.
fn plot_several(a: &PlotArgs) -> Result<(), CliError> {
    let n = a.mcap.len();
    if !a.labels.is_empty() && a.labels.len() != n {
        return Err(CliError::Settings(format!(
            "--labels gives {} names for {n} runs: expected one per run.mcap file",
            a.labels.len()
        )));
    }
    let Some(dir) = a.out.clone() else {
        return Err(CliError::Settings(format!(
            "{n} runs are overlaid: give --out DIR for their figures"
        )));
    };
    let mut recs = Vec::with_capacity(n);
    for p in &a.mcap {
        let rec = read_run(p).map_err(CliError::Settings)?;
        if rec.is_space() {
            return Err(CliError::Settings(format!(
                "{}: a space-tether run; overlays are drawn for drop runs (plot it alone)",
                p.display()
            )));
        }
        recs.push(rec);
    }
    let labels: Vec<String> = if a.labels.is_empty() {
        a.mcap
            .iter()
            .zip(&recs)
            .enumerate()
            .map(|(k, (p, r))| {
                p.parent()
                    .and_then(|d| d.file_name())
                    .map(|d| d.to_string_lossy().into_owned())
                    .or_else(|| r.scenario_name.clone())
                    .unwrap_or_else(|| format!("run {}", k + 1))
            })
            .collect()
    } else {
        a.labels.clone()
    };
    let units = units_of(a, &recs[0]);
    let mut free: Vec<crate::plot::mcap_read::BodyTrack> = Vec::new();
    if a.untethered {
        for (p, r) in a.mcap.iter().zip(&recs) {
            let u = untethered_of(p, r)?;
            // Runs released alike share one untethered lead.
            if !free.contains(&u) {
                free.push(u);
            }
        }
    }
    let mut notes = Vec::new();
    let summaries: Option<Vec<Summary>> = match a
        .mcap
        .iter()
        .map(|p| summary_beside(p))
        .collect::<Result<Vec<_>, _>>()
    {
        Ok(s) => Some(s),
        Err(e) => {
            notes.push(format!("maxima.png not drawn: {e}"));
            None
        }
    };
    let runs: Vec<LabelledRun<'_>> = labels
        .iter()
        .zip(&recs)
        .map(|(label, rec)| LabelledRun { label, rec })
        .collect();
    let written = plot_overlay(&runs, &free, summaries.as_deref(), &dir, units)
        .map_err(|e| CliError::output(&dir, io::Error::other(e)))?;
    report(&written, &notes, a.quiet)
}

fn plot_envelope(a: &PlotArgs) -> Result<(), CliError> {
    let csv = &a.mcap[0];
    let t = crate::plot::read_envelope_csv(csv).map_err(CliError::Settings)?;
    // The parameter column is in the sweep's units (recorded in the file's
    // `units` column); the figures default to them.
    let units = match a.units {
        Some(UnitSystem::Us) => Units::Us,
        Some(UnitSystem::Si) => Units::Si,
        None => t.units.unwrap_or(Units::Si),
    };
    if a.units.is_some() && t.units.is_some_and(|u| u != units) {
        return Err(CliError::Settings(format!(
            "{}: the parameter column is in {} units; --units {} would mislabel it",
            csv.display(),
            t.units.map_or("si", |u| u.as_str()),
            units.as_str()
        )));
    }
    let law = a.law.unwrap_or(tether_app::optimize::Law::LineOutRate);
    let limits = a
        .limits
        .as_deref()
        .map(|l| tether_app::optimize::limits_from_arg(l, law))
        .transpose()
        .map_err(|e| CliError::Settings(e.to_string()))?;
    let dir = a.out.clone().unwrap_or_else(|| parent_dir(csv));
    std::fs::create_dir_all(&dir).map_err(|e| CliError::output(&dir, e))?;
    let designs = t.curves.iter().any(|c| c.label.starts_with("design "));
    let note = match (a.law, designs) {
        (Some(l), true) => format!("({l} law)"),
        _ => String::new(),
    };
    let written = match &t.param2 {
        Some(p2) => {
            crate::plot::grid_figures(&dir, &t.param, p2, units, &t.curves, limits.as_ref(), &note)
        }
        None => {
            crate::plot::envelope_figures(&dir, &t.param, units, &t.curves, limits.as_ref(), &note)
        }
    }
    .map_err(|e| CliError::output(&dir, io::Error::other(e)))?;
    if !a.quiet {
        // Written in one piece, so that a closed or full standard output
        // is one error (see `print_out`).
        let mut out: Vec<u8> = Vec::new();
        for p in written {
            let _ = writeln!(out, "wrote {}", p.display());
        }
        super::print_out(&out)?;
    }
    Ok(())
}
