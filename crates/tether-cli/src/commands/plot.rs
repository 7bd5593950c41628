//! `tether plot DIR/run.mcap [--out DIR] [--units si|us]`, or
//! `tether plot DIR/envelope.csv [--limits SET|FILE] [--law LAW] [--units si|us] [--out DIR]`
//!
//! Given an `envelope.csv` (from `tether envelope`), redraws its figures in
//! the file's unit system (its `units` column: the parameter values are in
//! the scenario's units), the metrics converted to it; the figure files are
//! named after their axes' units (`max_tension_lbf.png` in US units). A file
//! without a `units` column (written before it existed) is drawn in SI
//! unless `--units` says otherwise.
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

use std::io::{self, Write};
use std::path::PathBuf;

use clap::Args;

use super::UnitSystem;
use crate::exit::CliError;
use crate::plot::{plot_run, read_run};
use tether_app::scenario::Units;

/// Arguments of `tether plot`.
#[derive(Debug, Clone, Args)]
pub struct PlotArgs {
    /// The run's MCAP file (written by `tether run`), or an envelope.csv.
    #[arg(value_name = "RUN.MCAP|ENVELOPE.CSV")]
    pub mcap: PathBuf,
    /// For an envelope.csv: the allowables to draw (maximum, conservative
    /// or a TOML file).
    #[arg(long, value_name = "SET|FILE")]
    pub limits: Option<String>,
    /// For an envelope.csv: the law of the limit set (default
    /// line-out-rate) and of the title.
    #[arg(long, value_name = "LAW")]
    pub law: Option<tether_app::optimize::Law>,
    /// Output directory (default: the MCAP file's directory).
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

/// Runs `tether plot`.
pub fn plot(a: &PlotArgs) -> Result<(), CliError> {
    if a.mcap.extension().is_some_and(|e| e == "csv") {
        return plot_envelope(a);
    }
    let rec = read_run(&a.mcap).map_err(CliError::Settings)?;
    let units = match a.units {
        Some(UnitSystem::Si) => Units::Si,
        Some(UnitSystem::Us) => Units::Us,
        None => Units::parse(rec.units()).unwrap_or(Units::Si),
    };
    let dir = a.out.clone().unwrap_or_else(|| {
        a.mcap
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), |p| p.to_path_buf())
    });
    let written =
        plot_run(&rec, &dir, units).map_err(|e| CliError::output(&dir, io::Error::other(e)))?;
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

fn plot_envelope(a: &PlotArgs) -> Result<(), CliError> {
    let t = crate::plot::read_envelope_csv(&a.mcap).map_err(CliError::Settings)?;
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
            a.mcap.display(),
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
    let dir = a.out.clone().unwrap_or_else(|| {
        a.mcap
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), |p| p.to_path_buf())
    });
    std::fs::create_dir_all(&dir).map_err(|e| CliError::output(&dir, e))?;
    let note = match (a.law, t.curves.len() > 1) {
        (Some(l), true) => format!("({l} law)"),
        _ => String::new(),
    };
    let written =
        crate::plot::envelope_figures(&dir, &t.param, units, &t.curves, limits.as_ref(), &note)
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
