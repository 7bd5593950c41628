//! The application layer of tether, between the engine (`tether-core`) and
//! its front ends (the `tether` command in `tether-cli`, the Python package
//! in `tether-py`).
//!
//! | module | what it does |
//! | --- | --- |
//! | [`scenario`] | scenario files (TOML, SI or US units): reading, `--set` overrides, writing, errors at file:line:column |
//! | [`output`] | the outputs of a run: `summary.json`, `timeseries.csv`, `contacts.csv`, `run.mcap` (Foxglove scene), all-or-nothing file writing |
//! | [`sweep`] | one-parameter sweeps run in parallel, their metrics and `envelope.csv` |
//! | [`optimize`] | Nelder–Mead optimisation of the reel resistance law under limits |
//! | [`converge`] | bead-count convergence studies |
//! | [`dispersion`] | Monte Carlo dispersion and sensitivity studies: distributions, seeded sampling, run tables in CSV and Parquet, statistics, Sobol' indices |
//! | [`control`] | progress callbacks and stop flags of the long computations above |
//! | [`format`](mod@format) | units of table quantities (SI and US) and the number format of tables and labels |
//! | [`input`] | reading input files with a size cap (64 MiB for text, 4 GiB for MCAP) and UTF-8 positions |
//! | [`error`] | [`AppError`], the error of all of the above |
//!
//! Nothing here prints or reads the terminal: progress is reported through
//! callbacks, and the front ends turn [`AppError`] into exit statuses or
//! exceptions.
#![deny(missing_docs)]

pub mod control;
pub mod converge;
pub mod dispersion;
pub mod error;
pub mod format;
pub mod input;
pub mod optimize;
pub mod output;
pub mod scenario;
pub mod sweep;

pub use error::AppError;

use tether_core::Simulation;

/// Builds the simulation of a scenario; an engine configuration error is
/// reported at the scenario key it concerns (file:line:column).
pub fn simulation_of(s: &scenario::Scenario) -> Result<Simulation, AppError> {
    Simulation::new(s.config()).map_err(|e| AppError::Scenario(s.config_error(&e)))
}
