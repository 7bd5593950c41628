//! Sweeps as `tether envelope` runs them: each point is the command line's
//! [`run_point_transient`] (the run's summary and its transient line load),
//! in-process on a rayon pool ([`run_indexed`], GIL released) or one point
//! at a time for the Dask path (`tether._dask`). Both give rows built by
//! [`row_dict`], so the two paths give identical tables, with the columns
//! of `envelope.csv` ([`envelope_header_transient`]).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use tether_app::sweep::{
    envelope_header_transient, metric_values, run_indexed, run_point_transient_controlled,
    SweepParam, METRIC_COLUMNS, TRANSIENT_COLUMN, UNITS_COLUMN,
};
use tether_app::AppError;
use tether_core::Summary;

use crate::errors;
use crate::interrupt::interruptible;
use crate::scenario::PyScenario;

/// The outcome of one sweep point: the summary and the transient line load,
/// or why the value or the run failed.
type Point = Result<(Summary, f64), String>;

fn parse_param(param: &str) -> PyResult<SweepParam> {
    param
        .parse::<SweepParam>()
        .map_err(|e| errors::from_app(AppError::Settings(e.to_string())))
}

/// One row as a dict: the parameter (by its name) = `value`, every metric
/// of `METRIC_COLUMNS` and the transient line load (NaN when it did not
/// occur or the run failed) and `error` (None for a successful run). The
/// `index` column is added by the caller.
fn row_dict<'py>(
    py: Python<'py>,
    p: &SweepParam,
    units: &str,
    value: f64,
    point: &Point,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item(p.name(), value)?;
    d.set_item(UNITS_COLUMN, units)?;
    match point {
        Ok((s, transient)) => {
            for (k, v) in METRIC_COLUMNS.iter().zip(metric_values(s)) {
                d.set_item(*k, v.unwrap_or(f64::NAN))?;
            }
            d.set_item(TRANSIENT_COLUMN, *transient)?;
            d.set_item("error", py.None())?;
        }
        Err(e) => {
            for k in METRIC_COLUMNS {
                d.set_item(*k, f64::NAN)?;
            }
            d.set_item(TRANSIENT_COLUMN, f64::NAN)?;
            d.set_item("error", e)?;
        }
    }
    Ok(d)
}

/// The columns of `envelope.csv` for a sweep of `param`: `index`, the
/// parameter, every metric, the transient line load, `error`.
#[pyfunction]
pub fn _sweep_columns(param: &str) -> PyResult<Vec<String>> {
    Ok(envelope_header_transient(&parse_param(param)?, false))
}

/// Runs the sweep in-process on `jobs` threads (None: every core) without
/// the GIL; rows in parameter order. `progress(done, total)` is called on
/// this thread after each run; Ctrl-C stops every run and raises
/// `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, param, values, jobs = None, progress = None))]
pub fn _sweep<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    param: &str,
    values: Vec<f64>,
    jobs: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    let p = parse_param(param)?;
    let base = crate::scenario::read(scenario)?.inner().clone();
    let units = base.units().as_str();
    let stop = AtomicBool::new(false);
    let points = {
        let (p, values) = (p.clone(), values.clone());
        interruptible(py, &stop, progress, move |ctl| {
            let counter = ctl.counter(values.len());
            run_indexed(
                values.len(),
                jobs,
                |i| run_point_transient_controlled(&base, &p, values[i], &|_| {}, ctl),
                |_, _| counter.add(1),
            )
        })?
    };
    values
        .iter()
        .zip(&points)
        .map(|(v, r)| row_dict(py, &p, units, *v, r))
        .collect()
}

/// One sweep point: the scenario text (read relative to `base_dir`) with
/// `param = value`, run to its row (without the GIL).
#[pyfunction]
#[pyo3(signature = (scenario_toml_text, base_dir, param, value, origin = "<scenario>"))]
pub fn _sweep_point<'py>(
    py: Python<'py>,
    scenario_toml_text: &str,
    base_dir: PathBuf,
    param: &str,
    value: f64,
    origin: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let p = parse_param(param)?;
    let base = PyScenario::from_text(scenario_toml_text, origin, base_dir)?;
    let base = base.inner().clone();
    let units = base.units().as_str();
    let stop = AtomicBool::new(false);
    let point = {
        let p = p.clone();
        interruptible(py, &stop, None, move |ctl| {
            run_point_transient_controlled(&base, &p, value, &|_| {}, ctl)
        })?
    };
    row_dict(py, &p, units, value, &point)
}
