//! `tether.run` and its result: the summary (the `summary.json` document),
//! every recorded sample as numpy arrays and, for a scenario with a
//! structure, the contact table (the `contacts.csv` of `tether run`).

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use tether_app::output::summary_json::summary_document;
use tether_app::output::timeseries_csv::{columns, CONTACTS_COLUMNS};
use tether_core::output::BodyState;
use tether_core::{Recorder, RunOptions, Simulation, Summary};

use std::sync::atomic::AtomicBool;

use crate::convert::json_to_py;
use crate::errors;
use crate::interrupt::interruptible;
use crate::scenario::PyScenario;

/// Position, velocity and acceleration of an end body at every sample.
#[pyclass(name = "Body", module = "tether", frozen)]
pub struct PyBody {
    /// Position, m, world frame (x forward, y to the side, z up), shape (T, 3).
    #[pyo3(get)]
    position: Py<PyArray2<f64>>,
    /// Velocity, m/s, shape (T, 3).
    #[pyo3(get)]
    velocity: Py<PyArray2<f64>>,
    /// Acceleration, m/s², shape (T, 3).
    #[pyo3(get)]
    acceleration: Py<PyArray2<f64>>,
}

#[pymethods]
impl PyBody {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "<tether.Body: {} samples>",
            self.position.bind(py).len().unwrap_or(0)
        )
    }
}

/// The reel at every sample.
#[pyclass(name = "Reel", module = "tether", frozen)]
pub struct PyReel {
    /// Line out s, m, shape (T,).
    #[pyo3(get)]
    line_out: Py<PyArray1<f64>>,
    /// Line-out rate s', m/s, shape (T,).
    #[pyo3(get)]
    rate: Py<PyArray1<f64>>,
    /// Reel resistance acting, N, shape (T,) (0 when locked or stalled).
    #[pyo3(get)]
    resistance: Py<PyArray1<f64>>,
}

#[pymethods]
impl PyReel {
    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "<tether.Reel: {} samples>",
            self.line_out.bind(py).len().unwrap_or(0)
        )
    }
}

/// The result of `tether.run`.
#[pyclass(name = "Result", module = "tether", frozen)]
pub struct PyRunResult {
    /// The `summary.json` document: every metric (SI), program, version,
    /// scenario name, resolved scenario and events.
    summary: Py<PyDict>,
    /// Sample times, s, shape (T,).
    #[pyo3(get)]
    time: Py<PyArray1<f64>>,
    /// The lead body.
    #[pyo3(get)]
    lead: Py<PyBody>,
    /// The follower body.
    #[pyo3(get)]
    follower: Py<PyBody>,
    /// Bead positions, m, shape (T, N, 3), NaN before release.
    #[pyo3(get)]
    beads: Py<PyArray3<f64>>,
    /// Element tensions, N, shape (T, E); element 0 at the lead.
    #[pyo3(get)]
    tension: Py<PyArray2<f64>>,
    /// Bead velocities, m/s, shape (T, N, 3), NaN before release.
    #[pyo3(get)]
    bead_velocity: Py<PyArray3<f64>>,
    /// Bead accelerations, m/s², shape (T, N, 3), NaN before release; None
    /// unless run with `nodes=True`.
    #[pyo3(get)]
    bead_acceleration: Option<Py<PyArray3<f64>>>,
    /// Air drag on every node, N, shape (T, N + 2, 3): node 0 the lead,
    /// node j bead j, node N + 1 the follower (line drag, plus body drag at
    /// the ends); NaN for a bead on the reel; None unless `nodes=True`.
    #[pyo3(get)]
    node_drag: Option<Py<PyArray3<f64>>>,
    /// Element strain (d − l)/l, shape (T, E), NaN for an element not in
    /// the air; None unless `nodes=True`.
    #[pyo3(get)]
    strain: Option<Py<PyArray2<f64>>>,
    /// Element strain rate, 1/s, shape (T, E); None unless `nodes=True`.
    #[pyo3(get)]
    strain_rate: Option<Py<PyArray2<f64>>>,
    /// Whether the node states were recorded (`tether.run(…, nodes=True)`).
    #[pyo3(get)]
    has_nodes: bool,
    /// The reel.
    #[pyo3(get)]
    reel: Py<PyReel>,
    /// Tension of the element attached to the lead (the exit element), N,
    /// shape (T,).
    #[pyo3(get)]
    tension_lead_end: Py<PyArray1<f64>>,
    /// Tension of the element attached to the follower, N, shape (T,) (the
    /// exit element while no bead is released).
    #[pyo3(get)]
    tension_follower_end: Py<PyArray1<f64>>,
    /// Largest element tension, N, shape (T,).
    #[pyo3(get)]
    max_tension: Py<PyArray1<f64>>,
    /// Index of the element carrying it, shape (T,), int64.
    #[pyo3(get)]
    max_tension_element: Py<PyArray1<i64>>,
    /// Sum of the contact-force magnitudes, N, shape (T,) (0 without contact
    /// or structure).
    #[pyo3(get)]
    contact_force: Py<PyArray1<f64>>,
    /// Number of active edge contacts, shape (T,), int64.
    #[pyo3(get)]
    active_contacts: Py<PyArray1<i64>>,
    /// Whether the scenario has a structure (quads).
    #[pyo3(get)]
    has_structure: bool,
    /// Events: (time s, kind, detail) tuples in time order.
    events: Py<PyList>,
    /// The `timeseries.csv` columns, in order.
    columns: Vec<(&'static str, Py<PyAny>)>,
    /// The `contacts.csv` columns, in order.
    contact_columns: Vec<(&'static str, Py<PyAny>)>,
    name: String,
    /// The rigid ends' rotation per sample (lead, follower; empty for a
    /// point mass).
    rotation: [Vec<tether_core::output::RotationSample>; 2],
}

#[pymethods]
impl PyRunResult {
    /// The rotation of a rigid end body, `body` = "lead" or "follower": a
    /// dict of arrays over the samples — `attitude` (T, 4) quaternion
    /// (w, x, y, z) body → world, `yaw_pitch_roll` (T, 3) rad,
    /// `angular_velocity` (T, 3) rad/s body axes, `centre_of_mass` (T, 3) m,
    /// `alpha`, `beta`, `total_alpha` (T,) rad, `aero_moment` (T, 3) N·m
    /// body axes; None for a point-mass body. ValueError for another name.
    fn rotation<'py>(&self, py: Python<'py>, body: &str) -> PyResult<Option<Bound<'py, PyDict>>> {
        let rows = match body {
            "lead" => &self.rotation[0],
            "follower" => &self.rotation[1],
            other => {
                return Err(pyo3::exceptions::PyValueError::new_err(format!(
                    "body: expected \"lead\" or \"follower\", got {other:?}"
                )))
            }
        };
        if rows.is_empty() {
            return Ok(None);
        }
        let d = PyDict::new(py);
        let t = rows.len();
        let mat = |k: usize, f: &dyn Fn(&tether_core::output::RotationSample) -> Vec<f64>| {
            let flat: Vec<f64> = rows.iter().flat_map(f).collect();
            Array2::from_shape_vec((t, k), flat).map(|a| a.into_pyarray(py).frozen().into_any())
        };
        let err = |e: numpy::ndarray::ShapeError| {
            pyo3::exceptions::PyRuntimeError::new_err(e.to_string())
        };
        d.set_item("attitude", mat(4, &|r| r.attitude.to_vec()).map_err(err)?)?;
        d.set_item(
            "yaw_pitch_roll",
            mat(3, &|r| r.yaw_pitch_roll_rad.to_vec()).map_err(err)?,
        )?;
        d.set_item(
            "angular_velocity",
            mat(3, &|r| r.angular_velocity_rad_s.to_vec()).map_err(err)?,
        )?;
        d.set_item(
            "centre_of_mass",
            mat(3, &|r| r.centre_of_mass_m.to_vec()).map_err(err)?,
        )?;
        d.set_item(
            "aero_moment",
            mat(3, &|r| r.aero_moment_n_m.to_vec()).map_err(err)?,
        )?;
        let col = |f: &dyn Fn(&tether_core::output::RotationSample) -> f64| {
            Array1::from(rows.iter().map(f).collect::<Vec<_>>())
                .into_pyarray(py)
                .frozen()
        };
        d.set_item("alpha", col(&|r| r.alpha_rad))?;
        d.set_item("beta", col(&|r| r.beta_rad))?;
        d.set_item("total_alpha", col(&|r| r.total_alpha_rad))?;
        Ok(Some(d))
    }

    /// The summary metrics: the same dict as `summary.json` (a fresh copy).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let copy = py.import("copy")?.getattr("deepcopy")?;
        Ok(copy
            .call1((self.summary.bind(py),))?
            .cast_into::<PyDict>()?)
    }

    /// Events as (time s, kind, detail) tuples (a fresh list).
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        PyList::new(py, self.events.bind(py).iter())
    }

    /// The contact table: one entry per active contact per sample, a dict of
    /// numpy arrays with the columns of `contacts.csv` (a fresh dict of
    /// fresh arrays; every array empty without contact).
    #[getter]
    fn contacts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        copies(py, &self.contact_columns)
    }

    /// A pandas DataFrame with the columns of `timeseries.csv`, in order
    /// (with `contact_force_n` and `active_contacts` for a scenario with a
    /// structure).
    fn to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let data = copies(py, &self.columns)?;
        py.import("pandas")?.getattr("DataFrame")?.call1((data,))
    }

    /// A pandas DataFrame with the columns of `contacts.csv`, in order.
    fn contacts_to_pandas<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let data = copies(py, &self.contact_columns)?;
        py.import("pandas")?.getattr("DataFrame")?.call1((data,))
    }

    /// The run as an `xarray.Dataset` with dimensions `time` × `node`
    /// (0 = the lead, 1…N the beads, N + 1 the follower), `element`
    /// (0…E − 1 from the lead) and `component` (x, y, z); units in each
    /// variable's `units` attribute. Needs xarray (ImportError otherwise).
    fn to_xarray<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        py.import("tether._xarray")?
            .getattr("to_dataset")?
            .call1((slf,))
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.time.bind(py).len().unwrap_or(0)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let b = self.beads.bind(py);
        let shape = numpy::PyUntypedArrayMethods::shape(b);
        format!(
            "<tether.Result {:?}: {} samples, {} beads, {} events>",
            self.name,
            shape[0],
            shape[1],
            self.events.bind(py).len()
        )
    }
}

/// A dict of copies of the named arrays, in order.
fn copies<'py>(
    py: Python<'py>,
    cols: &[(&'static str, Py<PyAny>)],
) -> PyResult<Bound<'py, PyDict>> {
    let data = PyDict::new(py);
    for (name, col) in cols {
        data.set_item(*name, col.bind(py).call_method0("copy")?)?;
    }
    Ok(data)
}

fn vec3(v: impl Iterator<Item = [f64; 3]>, t: usize) -> Array2<f64> {
    let flat: Vec<f64> = v.flat_map(|x| x.into_iter()).collect();
    Array2::from_shape_vec((t, 3), flat).expect("T x 3 values")
}

fn body(py: Python<'_>, states: &[BodyState]) -> PyResult<Py<PyBody>> {
    let t = states.len();
    Py::new(
        py,
        PyBody {
            position: vec3(states.iter().map(|s| s.position_m), t)
                .into_pyarray(py)
                .frozen()
                .unbind(),
            velocity: vec3(states.iter().map(|s| s.velocity_m_s), t)
                .into_pyarray(py)
                .frozen()
                .unbind(),
            acceleration: vec3(states.iter().map(|s| s.acceleration_m_s2), t)
                .into_pyarray(py)
                .frozen()
                .unbind(),
        },
    )
}

/// Read-only numpy arrays: a result's arrays are shared by every access
/// (`result.time is result.time`), so none may be written to (a writable
/// copy: `np.array(result.time)` or `result.to_pandas()`).
trait Frozen {
    /// The array, made read-only (numpy's `writeable` flag cleared).
    fn frozen(self) -> Self;
}

impl<T, D> Frozen for Bound<'_, numpy::PyArray<T, D>> {
    fn frozen(self) -> Self {
        // Clearing the flag of an array that owns its data cannot fail.
        let _ = self.call_method1("setflags", (false,));
        self
    }
}

/// Speed, as `timeseries.csv` computes it.
fn speed(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Builds the Python result of a finished run; `structure`: the scenario
/// has quads.
pub(crate) fn build(
    py: Python<'_>,
    name: String,
    summary_doc: &serde_json::Value,
    rec: Recorder,
    structure: bool,
) -> PyResult<PyRunResult> {
    let t = rec.time_s.len();
    let e = rec.elements;
    let n = rec.beads;
    let summary = json_to_py(py, summary_doc)?.cast_into::<PyDict>()?.unbind();
    let arr1 =
        |v: Vec<f64>| -> Py<PyArray1<f64>> { Array1::from(v).into_pyarray(py).frozen().unbind() };
    let tension = Array2::from_shape_vec((t, e), rec.tension_n.clone())
        .map_err(|x| errors::tether_error(format!("tension array: {x}")))?;
    let beads_flat: Vec<f64> = rec
        .bead_position_m
        .iter()
        .flat_map(|x| x.iter().copied())
        .collect();
    let beads = Array3::from_shape_vec((t, n, 3), beads_flat)
        .map_err(|x| errors::tether_error(format!("bead array: {x}")))?;
    let array3 = |v: &[[f64; 3]], width: usize, what: &str| -> PyResult<Py<PyArray3<f64>>> {
        let flat: Vec<f64> = v.iter().flat_map(|x| x.iter().copied()).collect();
        Ok(Array3::from_shape_vec((t, width, 3), flat)
            .map_err(|x| errors::tether_error(format!("{what} array: {x}")))?
            .into_pyarray(py)
            .frozen()
            .unbind())
    };
    let array2 = |v: &[f64], what: &str| -> PyResult<Py<PyArray2<f64>>> {
        Ok(Array2::from_shape_vec((t, e), v.to_vec())
            .map_err(|x| errors::tether_error(format!("{what} array: {x}")))?
            .into_pyarray(py)
            .frozen()
            .unbind())
    };
    let bead_velocity = array3(&rec.bead_velocity_m_s, n, "bead velocity")?;
    let has_nodes = rec.node_states;
    let (bead_acceleration, node_drag, strain, strain_rate) = if has_nodes {
        (
            Some(array3(&rec.bead_acceleration_m_s2, n, "bead acceleration")?),
            Some(array3(&rec.node_drag_n, n + 2, "node drag")?),
            Some(array2(&rec.strain, "strain")?),
            Some(array2(&rec.strain_rate_1_s, "strain rate")?),
        )
    } else {
        (None, None, None, None)
    };
    let events = PyList::empty(py);
    for ev in &rec.events {
        events.append(PyTuple::new(
            py,
            [
                ev.time_s.into_pyobject(py)?.into_any(),
                ev.kind.as_str().into_pyobject(py)?.into_any(),
                ev.detail.as_str().into_pyobject(py)?.into_any(),
            ],
        )?)?;
    }

    // timeseries.csv columns.
    let col = |v: Vec<f64>| -> Py<PyAny> {
        Array1::from(v)
            .into_pyarray(py)
            .frozen()
            .into_any()
            .unbind()
    };
    let pick = |states: &[BodyState], f: &dyn Fn(&BodyState) -> f64| -> Py<PyAny> {
        col(states.iter().map(f).collect())
    };
    let element: Vec<i64> = rec.max_tension_element.iter().map(|&i| i as i64).collect();
    let element = Array1::from(element).into_pyarray(py).frozen().unbind();
    let lead_end = arr1(rec.tension_lead_end_n.clone());
    let follower_end = arr1(rec.tension_follower_end_n.clone());
    let max_tension = arr1(rec.max_tension_n.clone());
    let contact_force = arr1(rec.contact_force_n.clone());
    let mut active = vec![0i64; t];
    for (i, _) in &rec.contacts {
        if let Some(n) = active.get_mut(*i) {
            *n += 1;
        }
    }
    let active_contacts = Array1::from(active).into_pyarray(py).frozen().unbind();
    let mut values: Vec<Py<PyAny>> = vec![
        col(rec.time_s.clone()),
        pick(&rec.lead, &|s| s.position_m[0]),
        pick(&rec.lead, &|s| s.position_m[1]),
        pick(&rec.lead, &|s| s.position_m[2]),
        pick(&rec.lead, &|s| speed(&s.velocity_m_s)),
        pick(&rec.follower, &|s| s.position_m[0]),
        pick(&rec.follower, &|s| s.position_m[1]),
        pick(&rec.follower, &|s| s.position_m[2]),
        pick(&rec.follower, &|s| speed(&s.velocity_m_s)),
        col(rec.line_out_m.clone()),
        col(rec.line_out_rate_m_s.clone()),
        col(rec.reel_resistance_n.clone()),
        lead_end.clone_ref(py).into_any(),
        follower_end.clone_ref(py).into_any(),
        max_tension.clone_ref(py).into_any(),
        element.clone_ref(py).into_any(),
    ];
    if structure {
        values.push(contact_force.clone_ref(py).into_any());
        values.push(active_contacts.clone_ref(py).into_any());
    }
    let names = columns(structure);
    debug_assert_eq!(names.len(), values.len());
    let columns: Vec<(&'static str, Py<PyAny>)> = names.into_iter().zip(values).collect();

    // contacts.csv columns.
    let cs = &rec.contacts;
    let time_of = |i: usize| rec.time_s.get(i).copied().unwrap_or(f64::NAN);
    let int = |f: &dyn Fn(&tether_core::output::ContactSample) -> usize| -> Py<PyAny> {
        let v: Vec<i64> = cs.iter().map(|(_, c)| f(c) as i64).collect();
        Array1::from(v)
            .into_pyarray(py)
            .frozen()
            .into_any()
            .unbind()
    };
    let real = |f: &dyn Fn(&tether_core::output::ContactSample) -> f64| -> Py<PyAny> {
        col(cs.iter().map(|(_, c)| f(c)).collect())
    };
    let sliding: Vec<bool> = cs.iter().map(|(_, c)| c.sliding).collect();
    let contact_values: [Py<PyAny>; 12] = [
        col(cs.iter().map(|(i, _)| time_of(*i)).collect()),
        int(&|c| c.id),
        int(&|c| c.quad),
        int(&|c| c.edge),
        int(&|c| c.element),
        real(&|c| c.point_m[0]),
        real(&|c| c.point_m[1]),
        real(&|c| c.point_m[2]),
        real(&|c| c.force_n[0]),
        real(&|c| c.force_n[1]),
        real(&|c| c.force_n[2]),
        Array1::from(sliding)
            .into_pyarray(py)
            .frozen()
            .into_any()
            .unbind(),
    ];
    let contact_columns: Vec<(&'static str, Py<PyAny>)> = CONTACTS_COLUMNS
        .iter()
        .copied()
        .zip(contact_values)
        .collect();

    Ok(PyRunResult {
        summary,
        time: arr1(rec.time_s.clone()),
        lead: body(py, &rec.lead)?,
        follower: body(py, &rec.follower)?,
        beads: beads.into_pyarray(py).frozen().unbind(),
        tension: tension.into_pyarray(py).frozen().unbind(),
        bead_velocity,
        bead_acceleration,
        node_drag,
        strain,
        strain_rate,
        has_nodes,
        reel: Py::new(
            py,
            PyReel {
                line_out: arr1(rec.line_out_m.clone()),
                rate: arr1(rec.line_out_rate_m_s.clone()),
                resistance: arr1(rec.reel_resistance_n.clone()),
            },
        )?,
        tension_lead_end: lead_end,
        tension_follower_end: follower_end,
        max_tension,
        max_tension_element: element,
        contact_force,
        active_contacts,
        has_structure: structure,
        events: events.unbind(),
        columns,
        contact_columns,
        name,
        rotation: [rec.lead_rotation, rec.follower_rotation],
    })
}

/// What a run of a scenario needs from it: the configuration, the name,
/// the resolved document, whether it has a structure, and the run options
/// (samples at `output_rate` Hz, default the scenario's).
pub(crate) struct RunSetup {
    pub config: tether_core::SystemConfig,
    pub name: String,
    pub scenario_json: serde_json::Value,
    pub structure: bool,
    pub opts: RunOptions,
}

/// The [`RunSetup`] of `scenario`.
pub(crate) fn run_setup(
    scenario: &Bound<'_, PyScenario>,
    output_rate: Option<f64>,
) -> PyResult<RunSetup> {
    run_setup_with(scenario, output_rate, false)
}

/// [`run_setup`]; with `nodes` the output bound counts the node states.
pub(crate) fn run_setup_with(
    scenario: &Bound<'_, PyScenario>,
    output_rate: Option<f64>,
    nodes: bool,
) -> PyResult<RunSetup> {
    let (config, name, scenario_json, rate) = {
        let s = crate::scenario::read(scenario)?;
        let s = s.inner();
        (
            s.config().clone(),
            s.name().to_string(),
            s.to_json(),
            output_rate.unwrap_or_else(|| s.output_rate_hz()),
        )
    };
    let structure = !config.space.quads.is_empty();
    // An output rate given here overrides the scenario's: the same memory
    // bound as the scenario's own (a ScenarioError naming output_rate).
    let (end, beads) = (config.solver.end_time_s, config.tether.beads);
    if nodes {
        tether_app::scenario::check_output_size_with_nodes(end, rate, beads)
    } else {
        tether_app::scenario::check_output_size(end, rate, beads)
    }
    .map_err(errors::from_config)?;
    let opts = RunOptions {
        reference_lead: true,
        ..RunOptions::with_output_rate(rate).map_err(errors::from_config)?
    };
    Ok(RunSetup {
        config,
        name,
        scenario_json,
        structure,
        opts,
    })
}

/// Runs a scenario and records it.
///
/// `output_rate` is the sample rate in Hz (None: the scenario's
/// `simulation.output_rate`). `nodes=True` also records every node's and
/// element's state (`bead_acceleration`, `node_drag`, `strain`,
/// `strain_rate`; the files of `tether run --nodes`). The simulation runs
/// without the GIL; Ctrl-C (on the main thread) stops it within a few
/// milliseconds and raises `KeyboardInterrupt`.
#[pyfunction]
#[pyo3(signature = (scenario, output_rate = None, nodes = false))]
pub fn run(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    output_rate: Option<f64>,
    nodes: bool,
) -> PyResult<PyRunResult> {
    let RunSetup {
        config,
        name,
        scenario_json,
        structure,
        opts,
    } = run_setup_with(scenario, output_rate, nodes)?;
    let stop = AtomicBool::new(false);
    let outcome = interruptible(
        py,
        &stop,
        None,
        move |ctl| -> Result<(Summary, Recorder), tether_core::SimError> {
            let sim = Simulation::new(&config)?;
            let mut rec = Recorder {
                node_states: nodes,
                ..Default::default()
            };
            let summary = sim.run(&opts, &mut ctl.observer(&mut rec))?;
            Ok((summary, rec))
        },
    )?;
    let (summary, rec) = outcome.map_err(errors::from_sim)?;
    let doc = summary_document(&name, scenario_json, &summary, &rec.events);
    build(py, name, &doc, rec, structure)
}
