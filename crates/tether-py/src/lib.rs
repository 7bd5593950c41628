//! The native module `tether._tether` of the Python package `tether`.
//!
//! It wraps the application layer (`tether_app`: the scenario loader, the
//! output column sets and summary document, sweeps and the reel
//! optimisation) and the engine (`tether_core`: runs with their recorded
//! samples, the standard atmosphere), the same code the `tether` command
//! runs; it does not depend on the command-line crate. The package `tether` (under `python/`) re-exports it and
//! adds the pandas and Dask layers.
//!
//! Every run releases the GIL while it simulates, and Ctrl-C stops it
//! (see the `interrupt` module).

mod atmosphere;
mod convert;
mod dispersion;
mod errors;
mod interrupt;
mod optimize;
mod run;
mod scenario;
mod stepping;
mod sweep;

use pyo3::prelude::*;

/// The native module `tether._tether`.
#[pymodule]
fn _tether(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::init(m.py())?;
    // Load numpy's C API now: loaded lazily by the first result, an import
    // interrupted by a pending Ctrl-C would be a panic there
    // ("Failed to access NumPy array API capsule").
    m.py().check_signals()?;
    let _ = numpy::PyArray1::<f64>::zeros(m.py(), 0, false);
    errors::register(m)?;
    scenario::register(m)?;
    m.add_class::<run::PyRunResult>()?;
    m.add_class::<run::PyBody>()?;
    m.add_class::<run::PyReel>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_class::<stepping::PyRun>()?;
    m.add_function(wrap_pyfunction!(stepping::start, m)?)?;
    m.add_function(wrap_pyfunction!(stepping::restore, m)?)?;
    m.add_function(wrap_pyfunction!(atmosphere::_atmosphere, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_columns, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::_sweep_point, m)?)?;
    m.add_function(wrap_pyfunction!(optimize::_optimize, m)?)?;
    m.add_function(wrap_pyfunction!(dispersion::_dispersion_plan, m)?)?;
    m.add_function(wrap_pyfunction!(dispersion::_dispersion, m)?)?;
    m.add_function(wrap_pyfunction!(dispersion::_dispersion_batch, m)?)?;
    m.add("METRIC_COLUMNS", tether_app::sweep::METRIC_COLUMNS.to_vec())?;
    m.add(
        "TIMESERIES_COLUMNS",
        tether_app::output::timeseries_csv::COLUMNS.to_vec(),
    )?;
    m.add(
        "TIMESERIES_CONTACT_COLUMNS",
        tether_app::output::timeseries_csv::CONTACT_COLUMNS.to_vec(),
    )?;
    m.add(
        "CONTACTS_COLUMNS",
        tether_app::output::timeseries_csv::CONTACTS_COLUMNS.to_vec(),
    )?;
    m.add("MAX_NESTING", convert::MAX_DEPTH)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
