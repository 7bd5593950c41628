//! `tether._tether._atmosphere`: the U.S. Standard Atmosphere 1976 over an
//! array of altitudes (the public, shape-preserving `tether.atmosphere`
//! wraps it).

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use tether_app::AppError;
use tether_core::atmosphere::us1976;

use crate::errors;

type Arr<'py> = Bound<'py, PyArrayDyn<f64>>;

/// Density (kg/m³), pressure (Pa), temperature (K) and speed of sound (m/s)
/// at each geometric altitude (m) of `altitude_m`, arrays of its shape.
///
/// Raises `ScenarioError` (the `tether atmosphere` message) for the first
/// altitude outside [-5 km, 86 km] or NaN.
#[pyfunction]
pub fn _atmosphere<'py>(
    py: Python<'py>,
    altitude_m: PyReadonlyArrayDyn<'py, f64>,
) -> PyResult<(Arr<'py>, Arr<'py>, Arr<'py>, Arr<'py>)> {
    let shape = altitude_m.as_array().shape().to_vec();
    let h: Vec<f64> = altitude_m.as_array().iter().copied().collect();
    drop(altitude_m);
    let n = h.len();
    let columns = py.detach(move || {
        let mut c = [
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        ];
        for &x in &h {
            let s = us1976(x).map_err(|e| AppError::Settings(e.to_string()))?;
            c[0].push(s.density_kg_m3);
            c[1].push(s.pressure_pa);
            c[2].push(s.temperature_k);
            c[3].push(s.speed_of_sound_m_s);
        }
        Ok::<_, AppError>(c)
    });
    let [d, p, t, a] = columns.map_err(errors::from_app)?;
    let arr = |v: Vec<f64>| -> PyResult<Arr<'py>> {
        let a = ArrayD::from_shape_vec(IxDyn(&shape), v)
            .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    };
    Ok((arr(d)?, arr(p)?, arr(t)?, arr(a)?))
}
