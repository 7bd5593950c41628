//! `tether.Scenario`: a scenario file, read and validated by the loader the
//! command line uses ([`tether_app::scenario::Scenario`]).

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyList, PyString, PyTuple};
use tether_app::scenario::{apply_sets, Scenario};

use crate::convert::{json_to_py, py_to_toml};
use crate::errors;

/// A scenario: the TOML document of a run, in its units (``si`` or ``us``),
/// converted to SI and validated.
#[pyclass(name = "Scenario", module = "tether")]
#[derive(Clone)]
pub struct PyScenario {
    inner: Scenario,
    origin: String,
    base_dir: PathBuf,
    /// The file it was read from (kept through pickling, which goes
    /// through the text).
    path: Option<PathBuf>,
}

impl PyScenario {
    /// The loaded scenario.
    pub fn inner(&self) -> &Scenario {
        &self.inner
    }

    /// Where relative table files are read from.
    pub fn base_dir(&self) -> &Path {
        &self.base_dir
    }

    /// Reads a scenario from text (the Rust side of `Scenario.from_str`).
    pub fn from_text(text: &str, origin: &str, base_dir: PathBuf) -> PyResult<Self> {
        let inner = Scenario::from_str(text, origin, &base_dir).map_err(errors::from_scenario)?;
        Ok(PyScenario {
            inner,
            origin: origin.to_string(),
            base_dir,
            path: None,
        })
    }
}

fn default_base_dir(base_dir: Option<PathBuf>) -> PathBuf {
    base_dir.unwrap_or_else(|| PathBuf::from("."))
}

#[pymethods]
impl PyScenario {
    /// Reads a scenario file (CSV tables it names are read relative to it).
    #[staticmethod]
    fn from_toml(path: PathBuf) -> PyResult<Self> {
        let inner = Scenario::from_path(&path).map_err(errors::from_scenario)?;
        let base_dir = path.parent().map_or_else(PathBuf::new, Path::to_path_buf);
        Ok(PyScenario {
            path: inner.path().map(Path::to_path_buf),
            inner,
            origin: path.display().to_string(),
            base_dir,
        })
    }

    /// Reads a scenario from TOML text. ``origin`` names it in messages (its
    /// stem is the default name); CSV tables are read relative to
    /// ``base_dir`` (default: the current directory).
    #[staticmethod]
    #[pyo3(signature = (text, origin = "<string>", base_dir = None))]
    fn from_str(text: &str, origin: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        Self::from_text(text, origin, default_base_dir(base_dir))
    }

    /// Reads a scenario from a dict shaped like the TOML document (nested
    /// dicts for tables, lists for arrays).
    #[staticmethod]
    #[pyo3(signature = (d, origin = "<dict>", base_dir = None))]
    fn from_dict(d: &Bound<'_, PyDict>, origin: &str, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let text = dict_to_toml(d)?;
        Self::from_text(&text, origin, default_base_dir(base_dir))
    }

    /// Sets the value at a key path, in the scenario's units (the same keys
    /// and units as ``tether run --set``), e.g. ``set("tether.stiffness",
    /// 1.0e4)`` or ``set("deployment.method", "all-out")``. The scenario is
    /// re-validated; on error it is unchanged.
    fn set(slf: &Bound<'_, Self>, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        // Converted before the scenario is borrowed: the conversion may run
        // Python code (a ``tolist`` or ``items`` method), during which
        // another thread may use the scenario.
        let a = assignment(key, value)?;
        apply(slf, &[a])
    }

    /// Sets several values at once, in order, then validates once (as
    /// several ``--set`` do), so that keys that need each other can be
    /// given together: ``update({"reel.law": "line-out", "reel.r1": 20,
    /// "reel.r2": 50})``. Takes a mapping or an iterable of (key, value)
    /// pairs. On error the scenario is unchanged.
    fn update(slf: &Bound<'_, Self>, values: &Bound<'_, PyAny>) -> PyResult<()> {
        let items = if values.hasattr("items")? {
            values.call_method0("items")?
        } else {
            values.clone()
        };
        let mut sets = Vec::new();
        for kv in items.try_iter()? {
            let (k, v): (String, Bound<'_, PyAny>) = kv?.extract()?;
            sets.push(assignment(&k, &v)?);
        }
        apply(slf, &sets)
    }

    /// The value at a key path (the keys of ``set``), in the scenario's
    /// units: the document's value (a number as a float, a string, a bool,
    /// an array as a list, an inline table as a dict), else the key's
    /// default when it is a number or a vector of numbers, else None (a
    /// valid key that is unset and has no numeric default). A key path
    /// ``set`` would reject raises ``ScenarioError`` with its message: an
    /// unknown key, an index into a single value, an index past the end
    /// of an array, a table.
    fn get<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        match self.inner.get_value(key).map_err(errors::from_scenario)? {
            None => Ok(None),
            Some(v) => toml_edit_to_py(py, &v).map(Some),
        }
    }

    /// The resolved document (with the ``set`` values) as TOML text.
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The resolved document as a dict shaped like the TOML document.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.inner.to_json())
    }

    /// A copy (``set`` on it leaves this one unchanged).
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Pickles as its resolved TOML text, origin, base directory and path.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let s = slf.borrow();
        let ctor = py.get_type::<PyScenario>().getattr("_unpickle")?;
        let args = PyTuple::new(
            py,
            [
                s.inner.to_toml().into_pyobject(py)?.into_any(),
                s.origin.clone().into_pyobject(py)?.into_any(),
                s.base_dir.clone().into_pyobject(py)?.into_any(),
                s.path.clone().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((ctor, args))
    }

    /// The scenario of ``__reduce__``'s arguments.
    #[staticmethod]
    #[pyo3(signature = (text, origin, base_dir, path = None))]
    fn _unpickle(
        text: &str,
        origin: &str,
        base_dir: PathBuf,
        path: Option<PathBuf>,
    ) -> PyResult<Self> {
        let mut s = Self::from_text(text, origin, base_dir)?;
        s.path = path;
        Ok(s)
    }

    /// The ``name`` key, or the file stem.
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// The ``description`` key, if any.
    #[getter]
    fn description(&self) -> Option<&str> {
        self.inner.description()
    }

    /// The unit system of the document's values: ``"si"`` or ``"us"``.
    #[getter]
    fn units(&self) -> &'static str {
        self.inner.units().as_str()
    }

    /// ``simulation.output_rate``, Hz.
    #[getter]
    fn output_rate(&self) -> f64 {
        self.inner.output_rate_hz()
    }

    /// The file it was read from, if any.
    #[getter]
    fn path(&self) -> Option<PathBuf> {
        self.path.clone()
    }

    /// The directory relative table file names are read from.
    #[getter(base_dir)]
    fn base_dir_py(&self) -> PathBuf {
        self.base_dir.clone()
    }

    /// The name used in messages (the file name, ``<string>``, ``<dict>``).
    #[getter]
    fn origin(&self) -> &str {
        &self.origin
    }

    /// Keys that were given but have no effect, one sentence each.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings().to_vec()
    }

    fn __repr__(&self) -> String {
        format!(
            "<tether.Scenario {:?} ({} units) from {}>",
            self.inner.name(),
            self.inner.units().as_str(),
            self.origin
        )
    }
}

/// The scenario, borrowed to read; a scenario another thread is changing
/// (borrowed across a release of the GIL) is a `TetherError`.
pub fn read<'py>(slf: &Bound<'py, PyScenario>) -> PyResult<PyRef<'py, PyScenario>> {
    slf.try_borrow().map_err(|_| {
        errors::tether_error(
            "cannot read this Scenario: another thread is changing it; \
             give each thread its own copy (scenario.copy())",
        )
    })
}

/// Applies `sets` (`--set` assignments) to the scenario, validated
/// together; a scenario in use by another thread (borrowed across a
/// release of the GIL) is a `TetherError`, not a `RuntimeError`.
fn apply(slf: &Bound<'_, PyScenario>, sets: &[String]) -> PyResult<()> {
    let mut s = slf.try_borrow_mut().map_err(|_| {
        errors::tether_error(
            "cannot change this Scenario: another thread is using it; \
             change a copy (scenario.copy()) or wait for the other thread",
        )
    })?;
    apply_sets(&mut s.inner, sets).map_err(errors::from_scenario)
}

/// A TOML value as a Python object: numbers as float, strings, bools,
/// arrays as lists, inline tables as dicts, dates as their text.
fn toml_edit_to_py<'py>(py: Python<'py>, v: &toml_edit::Value) -> PyResult<Bound<'py, PyAny>> {
    use toml_edit::Value as V;
    Ok(match v {
        V::Float(f) => PyFloat::new(py, *f.value()).into_any(),
        V::Integer(i) => PyFloat::new(py, *i.value() as f64).into_any(),
        V::Boolean(b) => PyBool::new(py, *b.value()).to_owned().into_any(),
        V::String(s) => PyString::new(py, s.value()).into_any(),
        V::Datetime(d) => PyString::new(py, &d.value().to_string()).into_any(),
        V::Array(a) => {
            let items = a
                .iter()
                .map(|x| toml_edit_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        V::InlineTable(t) => {
            let d = PyDict::new(py);
            for (k, x) in t.iter() {
                d.set_item(k, toml_edit_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// The `--set` assignment `key=value` of a Python value (TOML syntax).
fn assignment(key: &str, value: &Bound<'_, PyAny>) -> PyResult<String> {
    let v = py_to_toml(value, key)?;
    Ok(format!("{key}={v}"))
}

/// A dict shaped like a scenario document as TOML text.
pub fn dict_to_toml(d: &Bound<'_, PyDict>) -> PyResult<String> {
    match py_to_toml(d.as_any(), "")? {
        toml::Value::Table(t) => toml::to_string(&t)
            .map_err(|e| errors::scenario_error(format!("<dict>: cannot write TOML: {e}"))),
        _ => unreachable!("a dict converts to a table"),
    }
}

/// Registers the class.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()
}
