//! `tether.Scenario`: a scenario file, read and validated by the loader the
//! command line uses ([`tether_app::scenario::Scenario`]).

use std::path::{Path, PathBuf};

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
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
    fn set(&mut self, key: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let a = assignment(key, value)?;
        apply_sets(&mut self.inner, &[a]).map_err(errors::from_scenario)
    }

    /// Sets several values at once, in order, then validates once (as
    /// several ``--set`` do), so that keys that need each other can be
    /// given together: ``update({"reel.law": "line-out", "reel.r1": 20,
    /// "reel.r2": 50})``. Takes a mapping or an iterable of (key, value)
    /// pairs. On error the scenario is unchanged.
    fn update(&mut self, values: &Bound<'_, PyAny>) -> PyResult<()> {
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
        apply_sets(&mut self.inner, &sets).map_err(errors::from_scenario)
    }

    /// The number at a key path in the scenario's units (the document's
    /// value or the key's default), or None for a key that holds no number.
    fn get(&self, key: &str) -> Option<f64> {
        self.inner.get_f64(key)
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

    /// Pickles as its resolved TOML text, origin and base directory.
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let s = slf.borrow();
        let ctor = py.get_type::<PyScenario>().getattr("from_str")?;
        let args = PyTuple::new(
            py,
            [
                s.inner.to_toml().into_pyobject(py)?.into_any(),
                s.origin.clone().into_pyobject(py)?.into_any(),
                s.base_dir.clone().into_pyobject(py)?.into_any(),
            ],
        )?;
        Ok((ctor, args))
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
        self.inner.path().map(Path::to_path_buf)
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
