//! Progress reports and stop requests of long computations (sweeps, the
//! reel optimiser, convergence studies), so that a front end can draw a
//! progress bar and stop the work on Ctrl-C without this crate printing or
//! handling signals itself.
//!
//! A [`Control`] carries both, borrowed from the caller:
//!
//! - a *stop flag* (`&AtomicBool`): once the caller sets it, every run in
//!   progress stops after its current integrator step (through
//!   [`Observer::should_stop`]) and no new run starts; the computation then
//!   returns early with results that say it was stopped
//!   ([`STOPPED`] as a point's error, [`crate::optimize::OptimizeError::Stopped`]);
//! - a *progress callback* `Fn(done, total)`, called from worker threads as
//!   units of work finish, with `done` rising from 1 to `total` (the unit
//!   is given by each computation: one run of a sweep or a convergence
//!   study, one Nelder–Mead iteration of the optimiser).
//!
//! ```
//! use std::sync::atomic::{AtomicBool, Ordering};
//! use tether_app::control::Control;
//! let stop = AtomicBool::new(false);
//! let report = |done: usize, total: usize| eprintln!("{done}/{total}");
//! let ctl = Control::new().with_stop(&stop).with_progress(&report);
//! assert!(!ctl.stopped());
//! stop.store(true, Ordering::Relaxed);
//! assert!(ctl.stopped());
//! ```

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use tether_core::output::{Event, RunInfo, Sample};
use tether_core::Observer;

/// The error text of a sweep point or run that was stopped by the
/// [`Control`]'s stop flag (before or while it ran).
pub const STOPPED: &str = "stopped";

/// A progress callback: `(done, total)`, `1 <= done <= total`, called from
/// worker threads (so `Sync`).
pub type ProgressFn<'a> = dyn Fn(usize, usize) + Sync + 'a;

/// The stop flag and progress callback of a computation (both optional;
/// [`Control::default`] has neither).
#[derive(Clone, Copy, Default)]
pub struct Control<'a> {
    stop: Option<&'a AtomicBool>,
    progress: Option<&'a ProgressFn<'a>>,
}

impl std::fmt::Debug for Control<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Control")
            .field("stop", &self.stop)
            .field("progress", &self.progress.map(|_| "Fn(done, total)"))
            .finish()
    }
}

impl<'a> Control<'a> {
    /// Neither a stop flag nor a progress callback.
    pub fn new() -> Self {
        Control::default()
    }

    /// With the stop flag `flag` (the work stops once it is true).
    pub fn with_stop(self, flag: &'a AtomicBool) -> Self {
        Control {
            stop: Some(flag),
            ..self
        }
    }

    /// With the progress callback `f(done, total)`.
    pub fn with_progress(self, f: &'a ProgressFn<'a>) -> Self {
        Control {
            progress: Some(f),
            ..self
        }
    }

    /// Whether the stop flag is set.
    pub fn stopped(&self) -> bool {
        self.stop.is_some_and(|f| f.load(Ordering::Relaxed))
    }

    /// Reports `done` of `total` units to the progress callback, if any.
    pub fn report(&self, done: usize, total: usize) {
        if let Some(f) = self.progress {
            f(done, total);
        }
    }

    /// `inner` as an observer that also asks its run to stop once the stop
    /// flag is set.
    pub fn observer<O: Observer>(&self, inner: O) -> Stoppable<'a, O> {
        Stoppable {
            inner,
            stop: self.stop,
        }
    }

    /// A counter of finished units out of `total` that reports each one.
    pub fn counter(&self, total: usize) -> Counter<'a> {
        Counter {
            ctl: *self,
            done: AtomicUsize::new(0),
            total,
        }
    }
}

/// Counts finished units and reports each to a [`Control`]'s progress
/// callback ([`Control::counter`]).
#[derive(Debug)]
pub struct Counter<'a> {
    ctl: Control<'a>,
    done: AtomicUsize,
    total: usize,
}

impl Counter<'_> {
    /// Adds `n` finished units and reports the new count (capped at the
    /// total).
    pub fn add(&self, n: usize) {
        if n == 0 {
            return;
        }
        let done = self.done.fetch_add(n, Ordering::Relaxed) + n;
        self.ctl.report(done.min(self.total), self.total);
    }
}

/// An observer forwarding to `inner` that asks the run to stop once a stop
/// flag is set ([`Control::observer`]).
#[derive(Debug)]
pub struct Stoppable<'a, O> {
    /// The wrapped observer.
    pub inner: O,
    stop: Option<&'a AtomicBool>,
}

impl<O: Observer> Observer for Stoppable<'_, O> {
    fn on_start(&mut self, info: &RunInfo) {
        self.inner.on_start(info)
    }
    fn on_sample(&mut self, sample: &Sample) {
        self.inner.on_sample(sample)
    }
    fn on_event(&mut self, event: &Event) {
        self.inner.on_event(event)
    }
    fn on_step(&mut self, t0_s: f64, t1_s: f64) {
        self.inner.on_step(t0_s, t1_s)
    }
    fn should_stop(&mut self) -> bool {
        self.stop.is_some_and(|f| f.load(Ordering::Relaxed)) || self.inner.should_stop()
    }
    fn wants_node_states(&self) -> bool {
        self.inner.wants_node_states()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Mutex;
    use tether_core::{RunOptions, Simulation, SystemConfig};

    #[test]
    fn a_set_flag_stops_a_run_after_one_step() {
        let mut c = SystemConfig::frost1999_nominal();
        c.tether.beads = 5;
        c.solver.end_time_s = 5.0;
        let sim = Simulation::new(&c).unwrap();
        let stop = AtomicBool::new(true);
        let ctl = Control::new().with_stop(&stop);
        let mut obs = ctl.observer(tether_core::Recorder::default());
        let e = sim.run(&RunOptions::default(), &mut obs).unwrap_err();
        assert!(
            matches!(
                e,
                tether_core::SimError::Run(tether_core::sim::RunError::Stopped { .. })
            ),
            "{e}"
        );
        assert_eq!(obs.inner.step_times_s.len(), 1);
    }

    /// Asks to stop after `at` steps, once.
    struct StopAt {
        steps: usize,
        at: usize,
    }

    impl Observer for StopAt {
        fn on_step(&mut self, _t0: f64, _t1: f64) {
            self.steps += 1;
        }
        fn should_stop(&mut self) -> bool {
            self.steps == self.at
        }
    }

    #[test]
    fn a_stopped_run_goes_on_to_the_uninterrupted_runs_summary() {
        // The contract of RunError::Stopped: the run is left whole at a
        // step boundary, and step_to continues it as if never stopped.
        let mut c = SystemConfig::frost1999_nominal();
        c.tether.beads = 5;
        c.solver.end_time_s = 3.0;
        let sim = Simulation::new(&c).unwrap();
        let opts = RunOptions::default();
        let mut whole = sim.run_summary().unwrap();
        let mut run = sim.start(&opts, StopAt { steps: 0, at: 40 }).unwrap();
        let e = run.step_to(3.0).unwrap_err();
        let tether_core::SimError::Run(tether_core::sim::RunError::Stopped { time_s }) = e else {
            panic!("{e}");
        };
        assert!(time_s > 0.0 && time_s < 3.0 && run.time_s() == time_s);
        assert_eq!(run.observer().steps, 40);
        let mut resumed = run.complete().unwrap();
        whole.wall_time_s = 0.0;
        resumed.wall_time_s = 0.0;
        assert_eq!(resumed, whole);
    }

    #[test]
    fn a_set_flag_stops_sweeps_studies_and_the_optimiser() {
        use crate::optimize::{optimize_config_controlled, Law, Limits, OptimizeError};
        use crate::sweep::{run_sweep_controlled, SweepParam};
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/quickstart.toml"
        );
        let base = crate::scenario::Scenario::from_path(std::path::Path::new(path)).unwrap();
        let stop = AtomicBool::new(true);
        let seen = Mutex::new(Vec::new());
        let report = |d: usize, t: usize| seen.lock().unwrap().push((d, t));
        let ctl = Control::new().with_stop(&stop).with_progress(&report);
        let rows = run_sweep_controlled(
            &base,
            &SweepParam::Stiffness,
            &[1e4, 2e4, 3e4],
            Some(2),
            &|_| {},
            &|_| {},
            &ctl,
        );
        assert!(rows
            .iter()
            .all(|r| r.result.as_ref().unwrap_err() == STOPPED));
        let mut s = seen.lock().unwrap().clone();
        s.sort();
        assert_eq!(s, vec![(1, 3), (2, 3), (3, 3)]);
        let r = optimize_config_controlled(
            base.config(),
            Law::LineOut,
            &Limits::maximum(Law::LineOut),
            [1.0; 4],
            2,
            Some(2),
            &Default::default(),
            &ctl,
        );
        assert!(matches!(r, Err(OptimizeError::Stopped)), "{r:?}");
        let study = crate::converge::run_convergence_controlled(
            base.config(),
            &crate::converge::ConvergeOptions {
                beads: vec![5, 10],
                ..Default::default()
            },
            &ctl,
        );
        assert!(study
            .runs
            .iter()
            .all(|r| r.row.error.as_deref() == Some(STOPPED)));
    }

    #[test]
    fn the_counter_reports_every_unit_up_to_the_total() {
        let seen = Mutex::new(Vec::new());
        let f = |d: usize, t: usize| seen.lock().unwrap().push((d, t));
        let ctl = Control::new().with_progress(&f);
        let c = ctl.counter(3);
        c.add(1);
        c.add(0);
        c.add(2);
        c.add(5);
        assert_eq!(*seen.lock().unwrap(), vec![(1, 3), (3, 3), (3, 3)]);
    }
}
