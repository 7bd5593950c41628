//! Command-line definitions of `tether` (clap derive).
//!
//! Each subcommand is one variant of [`Command`] holding its own argument
//! struct, and is implemented by one module under [`crate::commands`]. Adding
//! a subcommand is: a variant here, an `XxxArgs` struct, a module in
//! `commands/` and one arm in [`crate::commands::dispatch`].

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// Simulator of two bodies joined by a tether paying out from a reel,
/// dropped in the atmosphere (after Frost 1999).
#[derive(Debug, Clone, Parser)]
#[command(name = "tether", version)]
#[command(propagate_version = true, arg_required_else_help = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Clone, Subcommand)]
pub enum Command {
    /// Run a scenario and write summary.json, timeseries.csv and run.mcap.
    Run(RunArgs),
    /// Validate a scenario without running it and print derived quantities
    /// (element count, bead mass, stiffness, wave speed, stable step size).
    Check(CheckArgs),
    /// Print the U.S. Standard Atmosphere 1976 at one or more altitudes.
    Atmosphere(AtmosphereArgs),
    /// Sweep one parameter: envelope.csv and a figure per headline metric
    /// (optionally with reel laws optimised at design values).
    Envelope(crate::commands::envelope::EnvelopeArgs),
    /// Optimise the reel resistance law's R1, R2 (Nelder–Mead).
    Optimize(crate::commands::optimize::OptimizeArgs),
    /// Bead-count convergence study: converge.csv and figures.
    Converge(crate::commands::converge::ConvergeArgs),
    /// Draw the figures of a run from its run.mcap.
    Plot(crate::commands::plot::PlotArgs),
}

/// The scenario file and its command-line overrides, shared by the commands
/// that load a scenario.
#[derive(Debug, Clone, Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML).
    #[arg(value_name = "SCENARIO")]
    pub scenario: PathBuf,
    /// Override a scenario value, e.g. `--set tether.beads=50` (repeatable;
    /// values in the scenario's units, TOML syntax).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Arguments of `tether run`.
#[derive(Debug, Clone, Args)]
pub struct RunArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Output directory (created if missing). Default: `./<scenario name>/`
    /// in the current directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print summary.json to standard output instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Print no table and no progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Arguments of `tether check`.
#[derive(Debug, Clone, Args)]
pub struct CheckArgs {
    /// Scenario and overrides.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Print the derived quantities as JSON (SI units).
    #[arg(long)]
    pub json: bool,
}

/// Unit system of a command's input and table output.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UnitSystem {
    /// SI: m, kg/m³, Pa, K, m/s.
    Si,
    /// US customary: ft, slug/ft³, lbf/ft², °R, ft/s.
    Us,
}

/// Arguments of `tether atmosphere`.
#[derive(Debug, Clone, Args)]
pub struct AtmosphereArgs {
    /// Geometric altitude(s), comma-separated, in m (or ft with `--units us`),
    /// from -5 km to 86 km.
    #[arg(
        long,
        required = true,
        value_name = "H[,H...]",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    pub altitude: Vec<f64>,
    /// Units of the altitude input and of the table.
    #[arg(long, value_enum, default_value_t = UnitSystem::Si)]
    pub units: UnitSystem,
    /// Print a JSON list of objects (always SI: altitude_m, density_kg_m3,
    /// pressure_pa, temperature_k, speed_of_sound_m_s).
    #[arg(long)]
    pub json: bool,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn definitions_are_consistent() {
        Cli::command().debug_assert();
    }

    #[test]
    fn negative_altitudes_parse() {
        let cli =
            Cli::try_parse_from(["tether", "atmosphere", "--altitude", "-1000,0,11000"]).unwrap();
        match cli.command {
            Command::Atmosphere(a) => assert_eq!(a.altitude, vec![-1000.0, 0.0, 11000.0]),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn repeated_sets() {
        let cli = Cli::try_parse_from([
            "tether",
            "run",
            "s.toml",
            "--set",
            "a.b=1",
            "--set",
            "c.d=[1,2,3]",
            "--out",
            "o",
        ])
        .unwrap();
        match cli.command {
            Command::Run(r) => {
                assert_eq!(r.scenario.set, vec!["a.b=1", "c.d=[1,2,3]"]);
                assert_eq!(r.out, Some(PathBuf::from("o")));
            }
            other => panic!("{other:?}"),
        }
    }
}
