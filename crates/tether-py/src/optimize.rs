//! The reel optimisation: the command line's [`optimize`], GIL released,
//! returned as plain Python data (`tether.optimize` wraps it).

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use tether_cli::exit::CliError;
use tether_cli::optimize::limits::limits_from_toml;
use tether_cli::optimize::{limits_from_arg, optimize, Law, Limits, OptimizeError};

use crate::convert::{json_to_py, py_to_toml};
use crate::errors;
use crate::scenario::PyScenario;

fn usage(message: String) -> PyErr {
    errors::from_cli(CliError::Usage(message))
}

/// Limits from a set name (`maximum`, `conservative`), a limits TOML file,
/// or a mapping with the keys of a limits file.
fn limits_of(limits: &Bound<'_, PyAny>, law: Law) -> PyResult<Limits> {
    if let Ok(s) = limits.cast::<PyString>() {
        let s: String = s.extract()?;
        return limits_from_arg(&s, law).map_err(|e| usage(e.to_string()));
    }
    if limits.hasattr("__fspath__")? {
        let p: std::path::PathBuf = limits.extract()?;
        return limits_from_arg(&p.to_string_lossy(), law).map_err(|e| usage(e.to_string()));
    }
    let text = match py_to_toml(limits, "limits")? {
        toml::Value::Table(t) => toml::to_string(&t).map_err(|e| usage(format!("limits: {e}")))?,
        _ => return Err(usage("limits: expected a set name, a file or a mapping".into())),
    };
    limits_from_toml(&text).map_err(|m| usage(format!("limits: {m}")))
}

fn to_py<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let v = serde_json::to_value(v).map_err(|e| errors::tether_error(e.to_string()))?;
    json_to_py(py, &v)
}

/// Optimises R1, R2 of `law` for the scenario; returns a dict of plain
/// data (R1, R2 in SI).
#[pyfunction]
#[pyo3(signature = (scenario, law, limits, weights = None, starts = 1, jobs = None))]
pub fn _optimize<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    law: &str,
    limits: &Bound<'py, PyAny>,
    weights: Option<[f64; 4]>,
    starts: usize,
    jobs: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let law: Law = law.parse().map_err(usage)?;
    let limits = limits_of(limits, law)?;
    let weights = weights.unwrap_or([1.0; 4]);
    let base = scenario.borrow().inner().clone();
    let units = base.units();
    let outcome = py.detach(move || optimize(&base, law, &limits, weights, starts, jobs));
    let r = outcome.map_err(|e| match e {
        OptimizeError::Settings(m) => usage(m),
        other => errors::simulation_error(format!("optimisation failed: {other}")),
    })?;
    let d = PyDict::new(py);
    d.set_item("law", law.name())?;
    d.set_item("r1", r.r1)?;
    d.set_item("r2", r.r2)?;
    let (r1u, r2u) = law.to_units(r.r1, r.r2, units);
    d.set_item("r1_scenario_units", r1u)?;
    d.set_item("r2_scenario_units", r2u)?;
    let (u1, u2) = law.units(units);
    let (s1, s2) = law.units(tether_cli::scenario::Units::Si);
    d.set_item("units", (s1, s2))?;
    d.set_item("scenario_units", (u1, u2))?;
    d.set_item("cost", r.cost)?;
    d.set_item("feasible", r.feasible())?;
    d.set_item("summary", to_py(py, &r.summary)?)?;
    d.set_item("quantities", to_py(py, &r.quantities)?)?;
    d.set_item("limits", to_py(py, &r.limits)?)?;
    d.set_item("weights", r.weights.to_vec())?;
    d.set_item("history", to_py(py, &r.history)?)?;
    d.set_item("starts", to_py(py, &r.starts)?)?;
    d.set_item("deviation_offset_m", r.deviation_offset_m)?;
    Ok(d)
}
