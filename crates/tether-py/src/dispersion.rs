//! Dispersion studies as `tether dispersion` runs them
//! ([`tether_app::dispersion`]): the whole study in-process on a rayon pool
//! (GIL released), or one batch of consecutive runs at a time for the Dask
//! path (`tether._dask.run_dispersion_batch`). Every run's sample depends
//! only on the seed and its index, so both paths give the same table bit
//! for bit; the columns are those of `dispersion.csv`
//! ([`tether_app::dispersion::table::header`]).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use tether_app::dispersion::table::{block_name, header, IMPACT_COLUMNS};
use tether_app::dispersion::{table_metrics, Method, RunRow, Spec, Study};
use tether_app::scenario::Scenario;
use tether_app::sweep::{metric_values, METRIC_COLUMNS, UNITS_COLUMN};
use tether_app::AppError;

use crate::errors;
use crate::interrupt::interruptible;
use crate::scenario::PyScenario;

fn study_of(base: Scenario, spec_text: &str, spec_origin: &str, samples: usize) -> PyResult<Study> {
    let spec = Spec::from_str(spec_text, spec_origin, &base).map_err(errors::from_scenario)?;
    Study::new(base, spec, samples).map_err(errors::from_app)
}

/// The rows as columns: a dict of lists named by [`header`].
fn columns<'py>(py: Python<'py>, study: &Study, rows: &[RunRow]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let names = study.input_names();
    d.set_item("index", rows.iter().map(|r| r.index).collect::<Vec<_>>())?;
    if study.spec().method == Method::Saltelli {
        d.set_item(
            "block",
            rows.iter().map(|r| block_name(r.block)).collect::<Vec<_>>(),
        )?;
    }
    for (i, n) in names.iter().enumerate() {
        d.set_item(n, rows.iter().map(|r| r.inputs[i]).collect::<Vec<f64>>())?;
    }
    d.set_item(
        UNITS_COLUMN,
        vec![study.base().units().as_str(); rows.len()],
    )?;
    let metrics: Vec<Vec<Option<f64>>> = rows
        .iter()
        .map(|r| match &r.result {
            Ok(s) => metric_values(s),
            Err(_) => vec![None; METRIC_COLUMNS.len()],
        })
        .collect();
    for m in table_metrics() {
        let at = METRIC_COLUMNS
            .iter()
            .position(|c| *c == m)
            .expect("a metric");
        d.set_item(
            m,
            metrics
                .iter()
                .map(|v| v[at].unwrap_or(f64::NAN))
                .collect::<Vec<f64>>(),
        )?;
    }
    for (k, name) in IMPACT_COLUMNS.iter().enumerate() {
        d.set_item(
            *name,
            rows.iter()
                .map(|r| r.impacts[k / 2].map_or(f64::NAN, |p| p[k % 2]))
                .collect::<Vec<f64>>(),
        )?;
    }
    d.set_item(
        "error",
        rows.iter()
            .map(|r| r.result.as_ref().err().cloned())
            .collect::<Vec<Option<String>>>(),
    )?;
    Ok(d)
}

/// The study's columns and its number of runs (checks the spec).
#[pyfunction]
pub fn _dispersion_plan(
    scenario: &Bound<'_, PyScenario>,
    spec_text: &str,
    spec_origin: &str,
    samples: usize,
) -> PyResult<(Vec<String>, usize)> {
    let base = crate::scenario::read(scenario)?.inner().clone();
    let study = study_of(base, spec_text, spec_origin, samples)?;
    Ok((header(&study), study.runs()))
}

fn run_rows(
    py: Python<'_>,
    study: &Study,
    start: usize,
    count: usize,
    jobs: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<RunRow>> {
    let end = start
        .checked_add(count)
        .filter(|e| *e <= study.runs())
        .ok_or_else(|| {
            errors::from_app(AppError::Settings(format!(
                "runs {start}..{start}+{count}: the study has {} runs",
                study.runs()
            )))
        })?;
    let stop = AtomicBool::new(false);
    let r = interruptible(py, &stop, progress, |ctl| {
        let mut rows = Vec::with_capacity(count);
        study
            .run_range(start..end, jobs, ctl, &mut |row| {
                rows.push(row);
                Ok(())
            })
            .map(|_| rows)
    })?;
    r.map_err(errors::from_app)
}

/// Runs the whole study in-process on `jobs` threads (None: every core)
/// without the GIL; returns its columns. `progress(done, total)` is called
/// on this thread; Ctrl-C stops it and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, spec_text, spec_origin, samples, jobs = None, progress = None))]
pub fn _dispersion<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    spec_text: &str,
    spec_origin: &str,
    samples: usize,
    jobs: Option<usize>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let base = crate::scenario::read(scenario)?.inner().clone();
    let study = study_of(base, spec_text, spec_origin, samples)?;
    let rows = run_rows(py, &study, 0, study.runs(), jobs, progress)?;
    columns(py, &study, &rows)
}

/// Runs `count` runs from run `start` of the study of the scenario text
/// (tables read relative to `base_dir`) on `jobs` threads; returns their
/// columns (the Dask task).
#[pyfunction]
#[pyo3(signature = (scenario_toml_text, base_dir, origin, spec_text, spec_origin, samples, start, count, jobs = None))]
#[allow(clippy::too_many_arguments)]
pub fn _dispersion_batch<'py>(
    py: Python<'py>,
    scenario_toml_text: &str,
    base_dir: PathBuf,
    origin: &str,
    spec_text: &str,
    spec_origin: &str,
    samples: usize,
    start: usize,
    count: usize,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let base = PyScenario::from_text(scenario_toml_text, origin, base_dir)?;
    let study = study_of(base.inner().clone(), spec_text, spec_origin, samples)?;
    let rows = run_rows(py, &study, start, count, jobs, None)?;
    columns(py, &study, &rows)
}
