//! Library behind the `tether` command (also used by the Python package):
//! scenario files, output writers, sweeps and optimisation.
#![deny(missing_docs)]

pub mod cli;
pub mod commands;
pub mod exit;
pub mod output;
pub mod scenario;

pub mod converge;
pub mod optimize;
pub mod plot;
pub mod sweep;
