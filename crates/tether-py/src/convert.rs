//! Conversions between JSON / TOML values and Python objects.

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::Value;

use crate::errors;

/// A JSON value as plain Python objects (`None`, `bool`, `int`, `float`,
/// `str`, `list`, `dict`; object keys keep their order).
pub fn json_to_py<'py>(py: Python<'py>, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => {
            if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else {
                PyFloat::new(py, n.as_f64().unwrap_or(f64::NAN)).into_any()
            }
        }
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any()
        }
    })
}

/// Where a value sits in the dict, for error messages (`tether.beads`,
/// `lead.drag.mach[2]`).
fn child(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The deepest nesting of lists and dicts a Python value may have (a value
/// may sit inside at most this many of them) to be put into a scenario (`Scenario.set`, `Scenario.from_dict`, `update`,
/// optimiser limits): a scenario document is at most a few levels deep;
/// anything deeper (or a list or dict that contains itself) is a
/// `ScenarioError` rather than a stack overflow.
pub const MAX_DEPTH: usize = 64;

/// A Python object as a TOML value: `bool`, `int`, `float`, `str`, a
/// sequence (`list`, `tuple`, 1-D numpy array) and a mapping with `str`
/// keys (nested, at most [`MAX_DEPTH`] levels, no container inside
/// itself: else a `ScenarioError`). Numpy scalars convert like the Python
/// numbers.
pub fn py_to_toml(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    py_to_toml_in(obj, path, &mut Vec::new())
}

/// [`py_to_toml`] of `obj` inside the containers `enclosing` (their
/// addresses, outermost first).
fn py_to_toml_in(
    obj: &Bound<'_, PyAny>,
    path: &str,
    enclosing: &mut Vec<usize>,
) -> PyResult<toml::Value> {
    let at = || {
        if path.is_empty() {
            "the scenario".to_string()
        } else {
            format!("'{path}'")
        }
    };
    let address = obj.as_ptr() as usize;
    if enclosing.contains(&address) {
        return Err(errors::scenario_error(format!(
            "{}: a {} that contains itself cannot be put into a TOML document",
            at(),
            obj.get_type().name()?
        )));
    }
    if enclosing.len() > MAX_DEPTH {
        return Err(errors::scenario_error(format!(
            "{}: nested more than {MAX_DEPTH} levels deep (lists and dicts inside each other): \
             a scenario value is at most a few levels deep",
            at()
        )));
    }
    enclosing.push(address);
    let r = py_to_toml_at(obj, path, enclosing);
    enclosing.pop();
    r
}

fn py_to_toml_at(
    obj: &Bound<'_, PyAny>,
    path: &str,
    enclosing: &mut Vec<usize>,
) -> PyResult<toml::Value> {
    let type_error = |what: &str| {
        let at = if path.is_empty() {
            "the scenario".to_string()
        } else {
            format!("'{path}'")
        };
        PyTypeError::new_err(format!("{at}: cannot put {what} into a TOML document"))
    };
    if obj.is_none() {
        return Err(type_error("None"));
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract::<bool>()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| type_error("an integer outside the 64-bit range"));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract::<f64>()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, v) in d.iter() {
            let Ok(key) = k.cast::<PyString>() else {
                return Err(type_error("a key that is not a str"));
            };
            let key = key.extract::<String>()?;
            let value = py_to_toml_in(&v, &child(path, &key), enclosing)?;
            t.insert(key, value);
        }
        return Ok(toml::Value::Table(t));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let mut a = Vec::new();
        for (i, v) in obj.try_iter()?.enumerate() {
            a.push(py_to_toml_in(&v?, &format!("{path}[{i}]"), enclosing)?);
        }
        return Ok(toml::Value::Array(a));
    }
    // numpy scalars and arrays, and other number-like or mapping-like objects.
    let type_name = obj.get_type().name()?.to_string();
    if obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return py_to_toml_in(&plain, path, enclosing);
        }
    }
    if obj.hasattr("items")? {
        let d = PyDict::new(obj.py());
        for kv in obj.call_method0("items")?.try_iter()? {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = kv?.extract()?;
            d.set_item(k, v)?;
        }
        return py_to_toml_in(d.as_any(), path, enclosing);
    }
    Err(type_error(&format!("a value of type {type_name}")))
}
