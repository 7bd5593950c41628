//! Library behind the `tether` command (also used by the Python package):
//! scenario files, output writers, sweeps and optimisation.
#![deny(missing_docs)]

pub mod scenario;
