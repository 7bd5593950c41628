//! `tether.start(scenario)` and `tether.restore(data)`: a run stepped from
//! Python (`step_to`, the state between steps, inputs, checkpoints) and
//! finished into the same `Result` as `tether.run`.

use numpy::ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyIndexError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use serde::{Deserialize, Serialize};
use tether_app::output::summary_json::summary_document;
use tether_core::output::{Event, RunInfo, Sample};
use tether_core::sim::{Checkpoint, Run, RunError};
use tether_core::{Observer, Recorder, SimError, Simulation};

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use crate::errors;
use crate::interrupt::interruptible;
use crate::run::{build, run_setup, PyRunResult, RunSetup};
use crate::scenario::PyScenario;

type RecordedRun<'a> = Run<'a, Stoppable>;

/// The recorder of a stepped run, with the stop flag Ctrl-C sets
/// ([`interruptible`]).
#[derive(Default)]
struct Stoppable {
    rec: Recorder,
    stop: Arc<AtomicBool>,
}

impl Stoppable {
    fn new(rec: Recorder) -> Self {
        Stoppable {
            rec,
            stop: Arc::default(),
        }
    }
}

impl Observer for Stoppable {
    fn on_start(&mut self, info: &RunInfo) {
        self.rec.on_start(info)
    }
    fn on_sample(&mut self, sample: &Sample) {
        self.rec.on_sample(sample)
    }
    fn on_event(&mut self, event: &Event) {
        self.rec.on_event(event)
    }
    fn on_step(&mut self, t0_s: f64, t1_s: f64) {
        self.rec.on_step(t0_s, t1_s)
    }
    fn should_stop(&mut self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
    fn wants_node_states(&self) -> bool {
        self.rec.wants_node_states()
    }
}

self_cell::self_cell!(
    /// A simulation and the run that borrows it.
    struct LiveRun {
        owner: Box<Simulation>,
        #[covariant]
        dependent: RecordedRun,
    }
);

/// What a Python checkpoint holds besides the engine's: the samples and
/// events recorded so far and what the final `Result` needs.
#[derive(Serialize, Deserialize)]
struct PyCheckpoint {
    engine: Vec<u8>,
    recorder: Recorder,
    name: String,
    scenario_json: String,
    structure: bool,
}

const MAGIC: &[u8; 8] = b"TETHERPY";
const VERSION: u32 = 1;

/// A run in progress (`tether.start`).
#[pyclass(name = "Run", module = "tether")]
pub struct PyRun {
    live: Option<LiveRun>,
    name: String,
    scenario_json: String,
    structure: bool,
}

fn run_error(e: SimError) -> PyErr {
    match e {
        SimError::Run(RunError::NoSuchNode { .. }) => PyIndexError::new_err(e.to_string()),
        SimError::Run(RunError::Finished { .. }) => PyRuntimeError::new_err(e.to_string()),
        SimError::Run(_) | SimError::Checkpoint(_) => PyValueError::new_err(e.to_string()),
        other => errors::from_sim(other),
    }
}

fn finished_error() -> PyErr {
    PyRuntimeError::new_err("this run has been finished: start a new one, or restore a checkpoint")
}

fn nodes_array<'py>(py: Python<'py>, v: Vec<[f64; 3]>) -> Bound<'py, PyArray2<f64>> {
    let n = v.len();
    let flat: Vec<f64> = v.into_iter().flatten().collect();
    Array2::from_shape_vec((n, 3), flat)
        .expect("N x 3 values")
        .into_pyarray(py)
}

impl PyRun {
    fn live(&self) -> PyResult<&LiveRun> {
        self.live.as_ref().ok_or_else(finished_error)
    }

    fn live_mut(&mut self) -> PyResult<&mut LiveRun> {
        self.live.as_mut().ok_or_else(finished_error)
    }

    /// Applies an input change (instant: no helper thread, no GIL release).
    fn change(
        &mut self,
        f: impl FnOnce(&mut RecordedRun<'_>) -> Result<(), SimError>,
    ) -> PyResult<()> {
        self.live_mut()?
            .with_dependent_mut(|_, run| f(run))
            .map_err(run_error)
    }

    /// Runs `f` (stepping) without the GIL, stopped by Ctrl-C.
    fn step(
        &mut self,
        py: Python<'_>,
        f: impl FnOnce(&mut RecordedRun<'_>) -> Result<(), SimError> + Send,
    ) -> PyResult<()> {
        let live = self.live_mut()?;
        let stop = live.with_dependent_mut(|_, run| {
            let stop = run.observer().stop.clone();
            stop.store(false, Ordering::Relaxed);
            stop
        });
        interruptible(py, &stop, None, |_| {
            live.with_dependent_mut(|_, run| f(run))
        })?
        .map_err(run_error)
    }
}

#[pymethods]
impl PyRun {
    /// The run's time, s.
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.live()?.borrow_dependent().time_s())
    }

    /// Whether the run has reached its end (the end time, or every free end
    /// body on the ground).
    #[getter]
    fn finished(&self) -> PyResult<bool> {
        Ok(self.live()?.borrow_dependent().is_finished())
    }

    /// Every node's position at the run's time, m, shape (N+1, 3): row 0 the
    /// lead, row N the follower; beads still on the reel are NaN.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(nodes_array(
            py,
            self.live()?.borrow_dependent().positions_m(),
        ))
    }

    /// Every node's velocity at the run's time, m/s, shape (N+1, 3).
    #[getter]
    fn velocities<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        Ok(nodes_array(
            py,
            self.live()?.borrow_dependent().velocities_m_s(),
        ))
    }

    /// Every element's tension at the run's time, N, shape (N,) (element 0
    /// at the lead; 0 for elements not yet in the air).
    #[getter]
    fn tensions<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = self
            .live_mut()?
            .with_dependent_mut(|_, run| run.tensions_n());
        Ok(Array1::from(t).into_pyarray(py))
    }

    /// The reel at the run's time: a dict with `line_out` (m), `rate`
    /// (m/s), `mode` ("running", "stalled", "locked", "retrieving") and
    /// `resistance` (N).
    #[getter]
    fn reel<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let r = self.live()?.borrow_dependent().reel();
        let d = PyDict::new(py);
        d.set_item("line_out", r.line_out_m)?;
        d.set_item("rate", r.rate_m_s)?;
        let mode = serde_json::to_value(r.mode)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        d.set_item("mode", mode)?;
        d.set_item("resistance", r.resistance_n)?;
        Ok(d)
    }

    /// Advances the run to time `t` (s), without the GIL. The integrator's
    /// steps are those of an uninterrupted run. Ctrl-C stops it after the
    /// current step and raises `KeyboardInterrupt`; the run is then at that
    /// step (``time``) and can go on.
    fn step_to(&mut self, py: Python<'_>, t: f64) -> PyResult<()> {
        self.step(py, move |run| run.step_to(t))
    }

    /// Sets the external force on node `node` (0 = lead, N = follower), N,
    /// world frame, from the run's time on.
    fn set_force(&mut self, node: usize, force: [f64; 3]) -> PyResult<()> {
        self.change(move |run| run.set_external_force(node, force))
    }

    /// Changes the velocity of an end body with a prescribed velocity
    /// (node 0 or N), m/s, from the run's time on.
    fn set_end_velocity(&mut self, node: usize, velocity: [f64; 3]) -> PyResult<()> {
        self.change(move |run| run.set_end_velocity(node, velocity))
    }

    /// Replaces the reel's resistance law by a force, N (>= 0), from the
    /// run's time on; None restores the scenario's law.
    #[pyo3(signature = (resistance))]
    fn set_reel_resistance(&mut self, resistance: Option<f64>) -> PyResult<()> {
        self.change(move |run| run.set_reel_resistance(resistance))
    }

    /// The complete state of the run as bytes (the engine's checkpoint and
    /// the samples recorded so far); `tether.restore(data)` resumes it, bit
    /// for bit.
    fn checkpoint<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let run = self.live()?.borrow_dependent();
        let ck = PyCheckpoint {
            engine: run.checkpoint().to_bytes(),
            recorder: run.observer().rec.clone(),
            name: self.name.clone(),
            scenario_json: self.scenario_json.clone(),
            structure: self.structure,
        };
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        postcard::to_io(&ck, &mut out)
            .map_err(|e| errors::tether_error(format!("checkpoint: {e}")))?;
        Ok(PyBytes::new(py, &out))
    }

    /// Runs to the end (without the GIL) and gives the same `Result` as
    /// `tether.run`. The run cannot be used afterwards.
    fn finish(&mut self, py: Python<'_>) -> PyResult<PyRunResult> {
        let live = self.live_mut()?;
        let stop = live.with_dependent_mut(|_, run| {
            let stop = run.observer().stop.clone();
            stop.store(false, Ordering::Relaxed);
            stop
        });
        // Interrupted, the run stays usable (at the step it reached).
        let summary = interruptible(py, &stop, None, |_| {
            live.with_dependent_mut(|_, run| run.complete())
        })?
        .map_err(run_error)?;
        let mut live = self.live.take().ok_or_else(finished_error)?;
        let rec = live.with_dependent_mut(|_, run| std::mem::take(&mut run.observer_mut().rec));
        let scenario: serde_json::Value =
            serde_json::from_str(&self.scenario_json).unwrap_or(serde_json::Value::Null);
        let doc = summary_document(&self.name, scenario, &summary, &rec.events);
        build(py, self.name.clone(), &doc, rec, self.structure)
    }

    fn __repr__(&self) -> String {
        match &self.live {
            Some(l) => format!(
                "<tether.Run {:?} at {} s{}>",
                self.name,
                l.borrow_dependent().time_s(),
                if l.borrow_dependent().is_finished() {
                    ", finished"
                } else {
                    ""
                }
            ),
            None => format!("<tether.Run {:?}: finished>", self.name),
        }
    }
}

/// Starts a run of `scenario` (samples at `output_rate` Hz, default the
/// scenario's `simulation.output_rate`).
#[pyfunction]
#[pyo3(signature = (scenario, output_rate = None))]
pub fn start(
    py: Python<'_>,
    scenario: &Bound<'_, PyScenario>,
    output_rate: Option<f64>,
) -> PyResult<PyRun> {
    let RunSetup {
        config,
        name,
        scenario_json,
        structure,
        opts,
    } = run_setup(scenario, output_rate)?;
    let sim = Simulation::new(&config).map_err(errors::from_config)?;
    let live = py
        .detach(move || {
            LiveRun::try_new(Box::new(sim), |sim| {
                sim.start(&opts, Stoppable::new(Recorder::default()))
            })
        })
        .map_err(run_error)?;
    Ok(PyRun {
        live: Some(live),
        name,
        scenario_json: scenario_json.to_string(),
        structure,
    })
}

/// Resumes a run from `run.checkpoint()`'s bytes.
#[pyfunction]
pub fn restore(py: Python<'_>, data: &[u8]) -> PyResult<PyRun> {
    let bad = |why: String| PyValueError::new_err(format!("not a tether.Run checkpoint: {why}"));
    if data.len() < 12 || &data[..8] != MAGIC {
        return Err(bad("expected the bytes of run.checkpoint()".into()));
    }
    let version = u32::from_le_bytes(data[8..12].try_into().expect("4 bytes"));
    if version != VERSION {
        return Err(bad(format!(
            "format version {version}, this tether reads version {VERSION}"
        )));
    }
    let (ck, rest): (PyCheckpoint, &[u8]) =
        postcard::take_from_bytes(&data[12..]).map_err(|e| bad(e.to_string()))?;
    if !rest.is_empty() {
        return Err(bad(format!("{} bytes after its end", rest.len())));
    }
    let engine = Checkpoint::from_bytes(&ck.engine).map_err(|e| bad(e.to_string()))?;
    let sim = Simulation::new(engine.config()).map_err(errors::from_config)?;
    let recorder = ck.recorder;
    let live = py
        .detach(move || {
            LiveRun::try_new(Box::new(sim), |sim| {
                Run::resume(sim, &engine, Stoppable::new(recorder))
            })
        })
        .map_err(run_error)?;
    Ok(PyRun {
        live: Some(live),
        name: ck.name,
        scenario_json: ck.scenario_json,
        structure: ck.structure,
    })
}
