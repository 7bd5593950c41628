//! Sweeps: the command line's [`run_sweep`] (rayon, GIL released) and one
//! sweep point at a time for the Dask path (`tether._dask`). Both give rows
//! built by [`row_dict`], so the two paths give identical tables.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use tether_cli::exit::CliError;
use tether_cli::sweep::{envelope_header, metric_values, run_point, run_sweep, SweepParam, SweepRow, METRIC_COLUMNS};

use crate::errors;
use crate::scenario::PyScenario;

fn parse_param(param: &str) -> PyResult<SweepParam> {
    param
        .parse::<SweepParam>()
        .map_err(|e| errors::from_cli(CliError::Usage(e.to_string())))
}

/// One row as a dict: the parameter (by its name), every metric of
/// `METRIC_COLUMNS` (NaN when it did not occur or the run failed) and
/// `error` (None for a successful run). The `index` column is added by the
/// caller.
fn row_dict<'py>(py: Python<'py>, p: &SweepParam, row: &SweepRow) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(p.name(), row.value)?;
    match &row.result {
        Ok(s) => {
            for (k, v) in METRIC_COLUMNS.iter().zip(metric_values(s)) {
                d.set_item(*k, v.unwrap_or(f64::NAN))?;
            }
            d.set_item("error", py.None())?;
        }
        Err(e) => {
            for k in METRIC_COLUMNS {
                d.set_item(*k, f64::NAN)?;
            }
            d.set_item("error", e)?;
        }
    }
    Ok(d)
}

/// The columns of `envelope.csv` for a sweep of `param`: `index`, the
/// parameter, every metric, `error`.
#[pyfunction]
pub fn _sweep_columns(param: &str) -> PyResult<Vec<String>> {
    Ok(envelope_header(&parse_param(param)?, false))
}

/// Runs the sweep in-process on `jobs` threads (None: every core) without
/// the GIL; rows in parameter order.
#[pyfunction]
#[pyo3(signature = (scenario, param, values, jobs = None))]
pub fn _sweep<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    param: &str,
    values: Vec<f64>,
    jobs: Option<usize>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let p = parse_param(param)?;
    let base = scenario.borrow().inner().clone();
    let rows = {
        let p = p.clone();
        py.detach(move || run_sweep(&base, &p, &values, jobs, &|_| {}))
    };
    rows.iter().map(|r| row_dict(py, &p, r)).collect()
}

/// One sweep point: the scenario text (read relative to `base_dir`) with
/// `param = value`, run to its row (without the GIL).
#[pyfunction]
#[pyo3(signature = (scenario_toml_text, base_dir, param, value, origin = "<scenario>".to_string()))]
pub fn _sweep_point<'py>(
    py: Python<'py>,
    scenario_toml_text: &str,
    base_dir: PathBuf,
    param: &str,
    value: f64,
    origin: String,
) -> PyResult<Bound<'py, PyDict>> {
    let p = parse_param(param)?;
    let base = PyScenario::from_text(scenario_toml_text, &origin, base_dir)?;
    let base = base.inner().clone();
    let row = {
        let p = p.clone();
        py.detach(move || SweepRow {
            index: 0,
            value,
            result: run_point(&base, &p, value, &|_| {}),
        })
    };
    row_dict(py, &p, &row)
}
