//! The reel optimisation as `tether optimize` runs it (GIL released): the
//! `optimum.json` document and the `history.csv` rows, as plain Python data
//! (`tether.optimize` wraps them).

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use tether_app::optimize::limits::limits_from_toml;
use tether_app::optimize::optimum_document;
use tether_app::optimize::weights_of;
use tether_app::optimize::{
    default_search_tolerance, limits_from_arg, optimize_config_controlled, DeviationReference, Law,
    Limits, NelderMeadOptions, OptimizeOptions,
};
use tether_app::AppError;

use crate::convert::{json_to_py, py_to_toml};
use std::sync::atomic::AtomicBool;

use crate::errors;
use crate::interrupt::interruptible;
use crate::scenario::PyScenario;

fn usage(message: String) -> PyErr {
    errors::from_app(AppError::Settings(message))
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
        _ => {
            return Err(usage(
                "limits: expected a set name, a file or a mapping".into(),
            ))
        }
    };
    limits_from_toml(&text).map_err(|m| usage(format!("limits: {m}")))
}

/// Optimises R1, R2 of `law` for the scenario. Returns a dict with the
/// keys of `optimum.json` (R1, R2 in the scenario's units, plus `r1_si`,
/// `r2_si`) and `history`: the rows of `history.csv` (R1, R2 in the
/// scenario's units).
#[pyfunction]
#[pyo3(signature = (scenario, law, limits = None, weights = None, starts = 1, jobs = None, max_iters = 60, deviation_from = "no-resistance", progress = None, search_tol = "auto"))]
#[allow(clippy::too_many_arguments)]
pub fn _optimize<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyScenario>,
    law: &str,
    limits: Option<&Bound<'py, PyAny>>,
    weights: Option<Vec<f64>>,
    starts: usize,
    jobs: Option<usize>,
    max_iters: u64,
    deviation_from: &str,
    progress: Option<&Bound<'py, PyAny>>,
    search_tol: &str,
) -> PyResult<Bound<'py, PyDict>> {
    let law: Law = law.parse().map_err(usage)?;
    let limits = match limits {
        Some(l) => limits_of(l, law)?,
        None => limits_from_arg("maximum", law).map_err(|e| usage(e.to_string()))?,
    };
    let weights = weights_of(&weights.unwrap_or_else(|| vec![1.0; 4])).map_err(errors::from_app)?;
    if starts == 0 {
        return Err(usage("--starts must be at least 1".into()));
    }
    let deviation = match deviation_from {
        "no-resistance" => DeviationReference::NoResistance,
        "untethered" => DeviationReference::Untethered,
        other => {
            return Err(usage(format!(
            "invalid value '{other}' for '--deviation-from': expected no-resistance or untethered"
        )))
        }
    };
    let opts = OptimizeOptions {
        nelder_mead: NelderMeadOptions {
            max_iters,
            ..Default::default()
        },
        deviation,
        search_tolerance: None,
    };
    let (config, units, name) = {
        let s = crate::scenario::read(scenario)?;
        let s = s.inner();
        (s.config().clone(), s.units(), s.name().to_string())
    };
    // As `tether optimize --search-tol`: `auto` (ten times the scenario's
    // tolerance, at most 1e-5), `same`, or a number > 0.
    let search_tolerance = match search_tol {
        "auto" => default_search_tolerance(config.solver.rtol, config.solver.atol),
        "same" => None,
        x => match x.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Some(v),
            _ => {
                return Err(usage(format!(
                    "search_tol: expected \"auto\", \"same\" or a number > 0, got {x:?}"
                )))
            }
        },
    };
    let opts = OptimizeOptions {
        search_tolerance,
        ..opts
    };
    let stop = AtomicBool::new(false);
    let outcome = interruptible(py, &stop, progress, move |ctl| {
        optimize_config_controlled(&config, law, &limits, weights, starts, jobs, &opts, ctl)
    })?;
    // The command line reports every optimisation error as a usage error;
    // here a failed reference run or solver is a SimulationError (same text).
    let r = outcome.map_err(|e| match e {
        tether_app::optimize::OptimizeError::Settings(m) => usage(m),
        other => errors::simulation_error(other.to_string()),
    })?;
    let doc = optimum_document(&r, units, &name);
    let d = json_to_py(py, &doc)?.cast_into::<PyDict>()?;
    let history: Vec<Bound<'py, PyDict>> = r
        .history
        .iter()
        .map(|h| {
            let (r1, r2) = r.law.to_units(h.r1, h.r2, units);
            let row = PyDict::new(py);
            row.set_item("start", h.start)?;
            row.set_item("iteration", h.iteration)?;
            row.set_item("r1", r1)?;
            row.set_item("r2", r2)?;
            row.set_item("cost", h.cost)?;
            row.set_item("best_cost", h.best_cost)?;
            Ok(row)
        })
        .collect::<PyResult<_>>()?;
    d.set_item("history", history)?;
    Ok(d)
}
