//! The command line of `tether` (clap derive): the subcommands, parsing and
//! dispatch.
//!
//! Each subcommand is one variant of [`Command`] holding the argument
//! struct that its module under [`crate::commands`] defines (the module owns
//! its arguments and its implementation; this file only names them). Adding a
//! subcommand is: a module in `commands/` with its `XxxArgs` struct and
//! function, a variant here and one arm in [`dispatch`]. The dependency is
//! one way: `commands` never refers to this module.

use std::ffi::OsString;
use std::io::Write as _;
use std::process::ExitCode;

use clap::{CommandFactory, Parser, Subcommand};

use crate::commands::{atmosphere, check, converge, envelope, optimize, plot, run, shell};
use crate::exit::{exit_code, CliError};

/// Simulator of two bodies joined by a tether paying out from a reel:
/// dropped in the atmosphere (after Frost 1999), or near a space station
/// whose panels the line can hit (space tethers).
///
/// Scenarios are TOML files (docs/scenario.md); `tether run` runs one,
/// `tether check` validates it and estimates its cost, `envelope`,
/// `optimize` and `converge` are the studies, `plot` draws a run's
/// figures. Shell completions: `tether completions SHELL`; manual pages:
/// `tether man`.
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
    Run(run::RunArgs),
    /// Validate a scenario without running it and print derived quantities
    /// (element count, bead mass, stiffness, wave speed, stable step size).
    Check(crate::commands::check::CheckArgs),
    /// Print the U.S. Standard Atmosphere 1976 at one or more altitudes.
    Atmosphere(atmosphere::AtmosphereArgs),
    /// Sweep one parameter, or a grid of two (--param2, contour figures):
    /// envelope.csv and a figure per headline metric (optionally per
    /// deployment method, or with reel laws optimised at design values).
    Envelope(Box<envelope::EnvelopeArgs>),
    /// Optimise the reel resistance law's R1, R2 (Nelder–Mead).
    Optimize(optimize::OptimizeArgs),
    /// Bead-count convergence study: converge.csv and figures.
    Converge(converge::ConvergeArgs),
    /// Monte Carlo dispersion or Sobol' sensitivity study of uncertain
    /// inputs: dispersion.csv/.parquet, statistics, sensitivity, figures.
    Dispersion(crate::commands::dispersion::DispersionArgs),
    /// Draw the figures of a run from its run.mcap, of several runs
    /// overlaid, or of an envelope.csv.
    Plot(plot::PlotArgs),
    /// Print the shell completion script (bash, zsh, fish, elvish,
    /// powershell) on standard output.
    Completions(shell::CompletionsArgs),
    /// Print the manual page (roff) on standard output, or write one page
    /// per subcommand into a directory with --out.
    Man(shell::ManArgs),
}

/// Parses `args` (program name first), runs the command, prints any error
/// as `error: <message>` on standard error and returns the exit status
/// (see [`crate::exit`]).
pub fn main<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(cli) => cli,
        Err(e) => {
            // Help and version go to stdout with status 0; usage errors to
            // stderr with status 2.
            let _ = e.print();
            return ExitCode::from(e.exit_code().clamp(0, 255) as u8);
        }
    };
    let result = dispatch(&cli);
    if tether_app::output::atomic::interrupted() {
        // The interrupt handler is reporting what was written and ends the
        // process with status 130; do not race it with another status.
        loop {
            std::thread::park();
        }
    }
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // The reader of standard output went away: nothing to report.
        Err(e) if crate::exit::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            // Never panic on a closed or full standard error.
            let _ = writeln!(std::io::stderr(), "error: {e}");
            ExitCode::from(exit_code(&e))
        }
    }
}

/// Runs the parsed command.
pub fn dispatch(cli: &Cli) -> Result<(), CliError> {
    match &cli.command {
        Command::Run(a) => run::run(a),
        Command::Check(a) => check::check(a),
        Command::Atmosphere(a) => atmosphere::atmosphere(a),
        Command::Envelope(a) => envelope::envelope(a),
        Command::Optimize(a) => optimize::optimize(a),
        Command::Converge(a) => converge::converge(a),
        Command::Dispersion(a) => crate::commands::dispersion::dispersion(a),
        Command::Plot(a) => plot::plot(a),
        Command::Completions(a) => shell::completions(a, Cli::command()),
        Command::Man(a) => shell::man(a, Cli::command()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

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
