//! Python bindings of tether (placeholder until the Python issue lands).
use pyo3::prelude::*;

/// The native module `tether._tether`.
#[pymodule]
fn _tether(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
