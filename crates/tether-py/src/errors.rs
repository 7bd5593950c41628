//! The exception classes of the package and the mapping of the Rust errors
//! onto them.
//!
//! ```text
//! TetherError(Exception)
//! ├── ScenarioError(TetherError, ValueError)      bad scenario, --set, parameter, input
//! └── SimulationError(TetherError, RuntimeError)  the integration failed
//! ```
//!
//! Messages are the command line's (`tether run` prints `error: <message>`),
//! built by [`AppError`]'s `Display`.

use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};
use tether_app::scenario::ScenarioError;
use tether_app::AppError;
use tether_core::{ConfigError, SimError};

static TETHER_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static SCENARIO_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static SIMULATION_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

const TETHER_DOC: &str = "Base class of every error raised by tether.";
const SCENARIO_DOC: &str = "An invalid scenario: unreadable or malformed file, unknown key, value \
out of range, bad ``set`` assignment or input out of range. Also a ValueError.\n\n\
Attributes ``file``, ``line``, ``column`` (1-based) and ``key`` locate the mistake when known \
(else None); ``file`` is ``--set`` for a ``set`` assignment.";
const SIMULATION_DOC: &str =
    "The simulation failed (integrator step-size underflow, too many steps, ...). Also a RuntimeError.";

/// Creates `name(bases...)` with `type()`, in module `tether`.
fn new_class<'py>(
    py: Python<'py>,
    name: &str,
    doc: &str,
    bases: &[Bound<'py, PyAny>],
) -> PyResult<Py<PyType>> {
    let ns = PyDict::new(py);
    ns.set_item("__module__", "tether")?;
    ns.set_item("__doc__", doc)?;
    let bases = PyTuple::new(py, bases)?;
    let ty = py.get_type::<PyType>().call1((name, bases, ns))?;
    Ok(ty.cast_into::<PyType>()?.unbind())
}

fn get<'py>(
    py: Python<'py>,
    cell: &'static PyOnceLock<Py<PyType>>,
) -> PyResult<Bound<'py, PyType>> {
    init(py)?;
    Ok(cell
        .get(py)
        .expect("exception classes initialised")
        .bind(py)
        .clone())
}

/// Creates the three classes (once).
pub fn init(py: Python<'_>) -> PyResult<()> {
    let base = TETHER_ERROR.get_or_try_init(py, || {
        new_class(
            py,
            "TetherError",
            TETHER_DOC,
            &[py.get_type::<PyException>().into_any()],
        )
    })?;
    let base = base.bind(py).clone().into_any();
    SCENARIO_ERROR.get_or_try_init(py, || {
        let ty = new_class(
            py,
            "ScenarioError",
            SCENARIO_DOC,
            &[base.clone(), py.get_type::<PyValueError>().into_any()],
        )?;
        for attr in ["file", "line", "column", "key"] {
            ty.bind(py).setattr(attr, py.None())?;
        }
        Ok::<_, PyErr>(ty)
    })?;
    SIMULATION_ERROR.get_or_try_init(py, || {
        new_class(
            py,
            "SimulationError",
            SIMULATION_DOC,
            &[base.clone(), py.get_type::<PyRuntimeError>().into_any()],
        )
    })?;
    Ok(())
}

/// Adds the classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TetherError", get(py, &TETHER_ERROR)?)?;
    m.add("ScenarioError", get(py, &SCENARIO_ERROR)?)?;
    m.add("SimulationError", get(py, &SIMULATION_ERROR)?)?;
    Ok(())
}

fn raise(cell: &'static PyOnceLock<Py<PyType>>, message: String) -> PyErr {
    Python::attach(|py| match get(py, cell) {
        Ok(ty) => PyErr::from_type(ty, message),
        Err(e) => e,
    })
}

/// A `ScenarioError` with `message`.
pub fn scenario_error(message: impl Into<String>) -> PyErr {
    raise(&SCENARIO_ERROR, message.into())
}

/// A `SimulationError` with `message`.
pub fn simulation_error(message: impl Into<String>) -> PyErr {
    raise(&SIMULATION_ERROR, message.into())
}

/// A plain `TetherError` with `message`.
pub fn tether_error(message: impl Into<String>) -> PyErr {
    raise(&TETHER_ERROR, message.into())
}

/// Where a scenario mistake is: file, line, column (1-based) and key.
type Location = (Option<String>, Option<usize>, Option<usize>, Option<String>);

/// A `ScenarioError` with `message` and its location attributes.
fn located(message: String, (file, line, column, key): Location) -> PyErr {
    let err = scenario_error(message);
    Python::attach(|py| {
        let v = err.value(py);
        // Setting attributes on a fresh exception instance cannot fail in
        // practice; the message is what matters if it did.
        let _ = v.setattr("file", file);
        let _ = v.setattr("line", line);
        let _ = v.setattr("column", column);
        let _ = v.setattr("key", key);
    });
    err
}

/// The Python exception of a command-line error, with the same message.
/// A `ScenarioError` also carries `file`, `line`, `column` and `key` (None
/// where unknown).
pub fn from_app(e: AppError) -> PyErr {
    let message = e.to_string();
    match e {
        AppError::Scenario(s) => located(message, (Some(s.file), s.line, s.column, s.key)),
        AppError::Config(c) => located(message, (None, None, None, Some(c.key))),
        AppError::Settings(_) => scenario_error(message),
        AppError::Simulation(_) => simulation_error(message),
        AppError::Output { .. } => tether_error(message),
    }
}

/// `ScenarioError` of a scenario mistake.
pub fn from_scenario(e: ScenarioError) -> PyErr {
    from_app(AppError::from(e))
}

/// `ScenarioError` of an invalid parameter.
pub fn from_config(e: ConfigError) -> PyErr {
    from_app(AppError::from(e))
}

/// `ScenarioError` (a parameter found invalid while running) or
/// `SimulationError`.
pub fn from_sim(e: SimError) -> PyErr {
    from_app(AppError::from(e))
}
