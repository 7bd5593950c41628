//! The `tether` command: its command line (clap), one module per
//! subcommand, progress bars, figures (plotters), signal handling and the
//! exit statuses. The work itself — scenario files, runs and their output
//! files, sweeps, optimisation, convergence studies — is done by the
//! `tether_app` library, which the Python package uses as well.
#![deny(missing_docs)]

pub mod cli;
pub mod commands;
pub mod exit;
pub mod plot;
pub mod signal;
