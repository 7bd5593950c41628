//! A run you can step: [`Simulation::start`] gives a [`Run`] that a host
//! advances with [`Run::step_to`], reads between steps (time, every node's
//! position and velocity, element tensions, the reel), drives (an external
//! force on any node, a prescribed end's velocity, the reel's resistance),
//! saves with [`Run::checkpoint`] and resumes with [`Run::resume`], and ends
//! with [`Run::finish`] — the coupling loop of a host simulator or a
//! closed-loop winch controller.
//!
//! # Stepping does not change the answer
//!
//! `step_to(t)` never shortens a step to land on `t`: it takes the
//! integrator's own steps until one reaches past `t`, keeps that step
//! *pending* (taken, not yet reported to the summary or the observer), and
//! reads the state at `t` from the step's dense output. A run stepped to any
//! times, or checkpointed and resumed anywhere, therefore takes exactly the
//! steps of a run that goes straight through, and gives bit for bit the same
//! summary and samples.
//!
//! Changing an input is different: it changes the physics from the run's
//! time on. The pending step is then cut at the run's time (as an event cuts
//! a step, [`Stepper::truncate`]), the point is reported, the input changes
//! and the integrator restarts there.

use std::time::Instant;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::checkpoint::{Checkpoint, RunSnapshot};
use super::{RunOptions, RunState, Simulation, MAX_SAMPLES};
use crate::config::EndMotion;
use crate::deployment::initial_state;
use crate::error::{CheckpointError, ConfigError, RunError, SimError};
use crate::integrator::{OdeSystem, StepOutcome, Stepper};
use crate::model::{node_name, pos, vel, Method, TetherOde};
use crate::output::{Event, EventName, Observer, RunInfo, Sample};
use crate::reel::ReelMode;
use crate::summary::{Summary, Tracker};

/// The reel at the run's time.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReelState {
    /// Line out s, m (the full length for a fully deployed line).
    pub line_out_m: f64,
    /// Line-out rate s', m/s (negative while retrieving).
    pub rate_m_s: f64,
    /// Running, stalled, locked or retrieving.
    pub mode: ReelMode,
    /// The resistance acting, N (0 unless running).
    pub resistance_n: f64,
}

/// One run in progress (see the [module documentation](self)).
///
/// It borrows the [`Simulation`] it runs and owns its observer `O`, which
/// receives the samples, events and steps as they are reported.
///
/// ```
/// use tether_core::{Simulation, SystemConfig, RunOptions};
/// use tether_core::output::NoOutput;
/// let mut c = SystemConfig::frost1999_nominal();
/// c.tether.beads = 5;
/// c.solver.end_time_s = 2.0;
/// let sim = Simulation::new(&c)?;
/// let mut run = sim.start(&RunOptions::default(), NoOutput)?;
/// run.step_to(0.5)?;
/// assert_eq!(run.time_s(), 0.5);
/// let lead_z = run.positions_m()[0][2];
/// let bytes = run.checkpoint().to_bytes();
/// let (a, _) = run.finish()?;
/// let ck = tether_core::sim::Checkpoint::from_bytes(&bytes)?;
/// let (b, _) = tether_core::sim::Run::resume(&sim, &ck, NoOutput)?.finish()?;
/// assert_eq!(a.max_tension_n, b.max_tension_n);
/// assert!(lead_z < c.initial.lead_position_m[2]);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Run<'s, O: Observer> {
    sim: &'s Simulation,
    opts: RunOptions,
    ode: TetherOde<'s>,
    stepper: Stepper,
    st: RunState,
    /// A step taken but not yet processed: it ends past the run's time.
    pending: Option<StepOutcome>,
    time_s: f64,
    t_final: f64,
    finished: bool,
    observer: O,
    wall_s: f64,
}

impl<O> std::fmt::Debug for Run<'_, O>
where
    O: Observer,
{
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Run")
            .field("time_s", &self.time_s)
            .field("finished", &self.finished)
            .field("pending", &self.pending)
            .finish_non_exhaustive()
    }
}

impl Simulation {
    /// Starts a run: the initial state, the events due at t = 0 and the
    /// first sample (reported to `observer`).
    pub fn start<O: Observer>(
        &self,
        opts: &RunOptions,
        mut observer: O,
    ) -> Result<Run<'_, O>, SimError> {
        let wall = Instant::now();
        let p = &self.params;
        let n = p.chain.elements;
        let t_end = p.config.solver.end_time_s;
        let dt_out = match opts.output_rate_hz {
            Some(r) => {
                RunOptions::with_output_rate(r)?;
                Some(1.0 / r)
            }
            None => None,
        };
        if let Some(dt) = dt_out {
            if t_end / dt > MAX_SAMPLES {
                return Err(ConfigError::new(
                    "simulation.output_rate",
                    format!("{} Hz", 1.0 / dt),
                    format!("at most {MAX_SAMPLES:e} samples over the run ({t_end} s)"),
                )
                .into());
            }
        }
        let mut ode = TetherOde::new(p);
        let y0 = initial_state(p)?;
        // Each feature's part of the initial discrete state.
        for f in p.features.iter() {
            f.start(&mut ode, &y0);
        }
        ode.rebuild_events();
        let mut stepper = Stepper::new(&self.method, &mut ode, 0.0, &y0, t_end)?;
        let mut st = RunState {
            tracker: Tracker::new(p.config.steady_state.relative_speed_band_m_s),
            sample: Sample {
                tension_n: vec![0.0; n],
                bead_position_m: vec![[f64::NAN; 3]; n - 1],
                bead_velocity_m_s: vec![[f64::NAN; 3]; n - 1],
                ..Default::default()
            },
            ybuf: y0.clone(),
            sbuf: y0.clone(),
            dbuf: vec![0.0; y0.len()],
            next_sample: 0,
            dt_out,
            impacts: [None, None],
            pbuf: y0.clone(),
            last_point_s: 0.0,
            through_panel: false,
        };
        observer.on_start(&RunInfo {
            beads: n - 1,
            elements: n,
            end_time_s: t_end,
        });
        // Events due at the start (a time of 0).
        let mut due = Vec::new();
        for f in p.features.iter() {
            f.due_at_start(&mut ode, &mut due);
        }
        if !due.is_empty() {
            for kind in due {
                p.features
                    .apply(&mut ode, &mut st, kind, 0.0, &mut observer);
            }
            ode.rebuild_events();
            stepper.restart(&mut ode, 0.0, &st.ybuf)?;
        }
        st.emit_samples(&mut ode, &stepper, &mut observer, true);
        st.observe_point(&mut ode, 0.0, &y0, None);
        if p.config.initial.separation_time_s == 0.0
            && p.method != Method::FullyDeployed
            && !p.retrieve_from_full
        {
            observer.on_event(&Event {
                time_s: 0.0,
                kind: EventName::Separation,
                detail: String::new(),
            });
        }
        Ok(Run {
            sim: self,
            opts: opts.clone(),
            ode,
            stepper,
            st,
            pending: None,
            time_s: 0.0,
            t_final: t_end,
            finished: false,
            observer,
            wall_s: wall.elapsed().as_secs_f64(),
        })
    }
}

impl<'s, O: Observer> Run<'s, O> {
    /// The system and its current state (tests of the engine's internals).
    #[cfg(test)]
    pub(crate) fn ode_and_state(&mut self) -> (&mut TetherOde<'s>, f64, Vec<f64>) {
        let y = self.stepper.y().to_vec();
        (&mut self.ode, self.stepper.t(), y)
    }

    /// The simulation this run belongs to.
    pub fn simulation(&self) -> &'s Simulation {
        self.sim
    }

    /// The run's time, s: where the last [`Run::step_to`] brought it (the
    /// time the run ended, if it ended earlier).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Whether the run is over (the end time reached, or every free end
    /// body down).
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// The observer.
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// The observer, to change.
    pub fn observer_mut(&mut self) -> &mut O {
        &mut self.observer
    }

    /// Ends the run where it is and gives back the observer (e.g. after a
    /// checkpoint, to resume later with the observer's records so far).
    pub fn into_observer(self) -> O {
        self.observer
    }

    /// Advances the run to time `t_s` (from the run's time to the end time),
    /// reporting the samples, events and steps up to it to the observer.
    /// Stops earlier if the run ends earlier (every free end body down):
    /// then [`Run::time_s`] is that end and [`Run::is_finished`] is true.
    ///
    /// The integrator's steps are not shortened to land on `t_s` (see the
    /// [module documentation](self)): the results are those of an
    /// uninterrupted run.
    pub fn step_to(&mut self, t_s: f64) -> Result<(), SimError> {
        let wall = Instant::now();
        let end = self.sim.params.config.solver.end_time_s;
        if !(t_s.is_finite() && t_s >= self.time_s && t_s <= end) {
            return Err(RunError::TimeOutOfRange {
                requested_s: t_s,
                now_s: self.time_s,
                end_s: end,
            }
            .into());
        }
        let r = self.advance(t_s);
        self.wall_s += wall.elapsed().as_secs_f64();
        r
    }

    fn advance(&mut self, t_s: f64) -> Result<(), SimError> {
        while !self.finished {
            let outcome = match self.pending.take() {
                Some(o) => o,
                None => self.stepper.step(&mut self.ode)?,
            };
            if self.stepper.t() > t_s {
                self.pending = Some(outcome);
                break;
            }
            self.process(outcome, false)?;
            if !self.finished && self.observer.should_stop() {
                // Between two steps: the run is whole and can go on.
                self.time_s = self.stepper.t();
                return Err(RunError::Stopped {
                    time_s: self.time_s,
                }
                .into());
            }
        }
        self.time_s = if self.finished { self.t_final } else { t_s };
        Ok(())
    }

    /// Runs to the end and gives the summary and the observer.
    pub fn finish(mut self) -> Result<(Summary, O), SimError> {
        let s = self.complete()?;
        Ok((s, self.observer))
    }

    /// Runs to the end and gives the summary, keeping the run (and its
    /// observer) to read; [`Run::finish`] without giving the run up.
    pub fn complete(&mut self) -> Result<Summary, SimError> {
        let end = self.sim.params.config.solver.end_time_s;
        if !self.finished {
            self.step_to(end)?;
        }
        let wall = Instant::now();
        let mut s = self.summary()?;
        s.wall_time_s = self.wall_s + wall.elapsed().as_secs_f64();
        Ok(s)
    }

    /// The state vector at the run's time (dense output inside a pending
    /// step).
    fn current_state(&self) -> Vec<f64> {
        match self.pending {
            Some(_) => {
                let mut y = vec![0.0; self.st.ybuf.len()];
                self.stepper.dense_eval(self.time_s, &mut y);
                y
            }
            None => self.st.ybuf.clone(),
        }
    }

    /// Every node's position at the run's time, m (world frame; 0 = lead,
    /// n = follower). Beads not yet released (still on the reel) are NaN.
    pub fn positions_m(&self) -> Vec<[f64; 3]> {
        let y = self.current_state();
        (0..self.sim.params.nodes())
            .map(|i| self.node_value(&y, i, pos))
            .collect()
    }

    /// Every node's velocity at the run's time, m/s (NaN for beads not yet
    /// released).
    pub fn velocities_m_s(&self) -> Vec<[f64; 3]> {
        let y = self.current_state();
        (0..self.sim.params.nodes())
            .map(|i| self.node_value(&y, i, vel))
            .collect()
    }

    fn node_value(&self, y: &[f64], i: usize, f: fn(&[f64], usize) -> Vector3<f64>) -> [f64; 3] {
        let n = self.sim.params.chain.elements;
        if i == 0 || i == n || self.ode.is_released(i) {
            let v = f(y, i);
            [v.x, v.y, v.z]
        } else {
            [f64::NAN; 3]
        }
    }

    /// Every element's tension at the run's time, N (element 0 at the lead;
    /// 0 for elements not in the air).
    pub fn tensions_n(&mut self) -> Vec<f64> {
        let y = self.current_state();
        let mut d = vec![0.0; y.len()];
        self.ode.rhs(self.time_s, &y, &mut d);
        let n = self.sim.params.chain.elements;
        let mut t = self.ode.tensions().to_vec();
        for e in t.iter_mut().take(self.ode.first_airborne().min(n)).skip(1) {
            *e = 0.0;
        }
        t
    }

    /// The reel at the run's time.
    pub fn reel(&self) -> ReelState {
        let p = &self.sim.params;
        let y = self.current_state();
        let (line_out_m, rate_m_s) = match p.method {
            Method::FullyDeployed => (p.config.tether.length_m, 0.0),
            _ => (y[p.reel_index()], y[p.reel_index() + 1]),
        };
        let mode = self.ode.mode.reel;
        ReelState {
            line_out_m,
            rate_m_s,
            mode,
            resistance_n: if mode == ReelMode::Running {
                self.ode
                    .reel_resistance_n(self.time_s, line_out_m, rate_m_s)
            } else {
                0.0
            },
        }
    }

    /// The external force on node `node` (0 = lead, n = follower), N.
    pub fn external_force_n(&self, node: usize) -> Result<[f64; 3], SimError> {
        self.check_node(node)?;
        Ok(self
            .ode
            .inputs
            .external_force_n
            .get(node)
            .copied()
            .unwrap_or([0.0; 3]))
    }

    /// Sets an external force on node `node` (0 = lead, n = follower), N in
    /// the world frame, acting from the run's time on (until changed): a
    /// host simulator's coupling force. A bead still on the reel feels it
    /// once released.
    pub fn set_external_force(&mut self, node: usize, force_n: [f64; 3]) -> Result<(), SimError> {
        self.check_node(node)?;
        if force_n.iter().any(|f| !f.is_finite()) {
            return Err(RunError::InvalidInput {
                what: format!("external force on {}", node_name(node, self.last_node())),
                value: format!("{force_n:?} N"),
                expected: "three finite components".into(),
            }
            .into());
        }
        let nodes = self.sim.params.nodes();
        self.change_inputs(|ode, _| {
            ode.inputs.set_external_force(nodes, node, force_n);
            Ok(())
        })
    }

    /// Changes the velocity of an end body whose motion is prescribed
    /// (`motion = "prescribed-velocity"`), m/s, from the run's time on.
    pub fn set_end_velocity(
        &mut self,
        node: usize,
        velocity_m_s: [f64; 3],
    ) -> Result<(), SimError> {
        self.check_node(node)?;
        let n = self.last_node();
        if !matches!(
            self.sim.params.motion(node),
            EndMotion::PrescribedVelocity { .. }
        ) || (node != 0 && node != n)
        {
            return Err(RunError::InvalidInput {
                what: format!("velocity of {}", node_name(node, n)),
                value: format!("{velocity_m_s:?} m/s"),
                expected: "an end body whose motion is prescribed-velocity".into(),
            }
            .into());
        }
        if velocity_m_s.iter().any(|v| !v.is_finite()) {
            return Err(RunError::InvalidInput {
                what: format!("velocity of {}", node_name(node, n)),
                value: format!("{velocity_m_s:?} m/s"),
                expected: "three finite components".into(),
            }
            .into());
        }
        self.change_inputs(|_, y| {
            y[6 * node + 3..6 * node + 6].copy_from_slice(&velocity_m_s);
            Ok(())
        })
    }

    /// Replaces the reel's resistance law by a resistance force, N (finite
    /// and at least 0), from the run's time on; `None` goes back to the
    /// configured law. A stalled reel whose exit tension now exceeds the resistance
    /// starts turning (event `reel-restart`).
    pub fn set_reel_resistance(&mut self, resistance_n: Option<f64>) -> Result<(), SimError> {
        if let Some(f) = resistance_n {
            if !(f.is_finite() && f >= 0.0) {
                return Err(RunError::InvalidInput {
                    what: "reel resistance".into(),
                    value: format!("{f} N"),
                    expected: "a finite force >= 0 N".into(),
                }
                .into());
            }
        }
        let t = self.time_s;
        let mut restarted = false;
        self.change_inputs(|ode, y| {
            ode.inputs.reel_resistance_override_n = resistance_n;
            if ode.mode.reel == ReelMode::Stalled
                && crate::model::features::reel::mode_at_rest(ode, t, y) == ReelMode::Running
            {
                ode.mode.reel = ReelMode::Running;
                restarted = true;
            }
            Ok(())
        })?;
        if restarted {
            self.observer.on_event(&Event {
                time_s: t,
                kind: EventName::ReelRestart,
                detail: String::new(),
            });
        }
        Ok(())
    }

    fn last_node(&self) -> usize {
        self.sim.params.chain.elements
    }

    fn check_node(&self, node: usize) -> Result<(), SimError> {
        let last = self.last_node();
        if node > last {
            return Err(RunError::NoSuchNode { node, last }.into());
        }
        Ok(())
    }

    /// Brings the integrator to the run's time (cutting a pending step
    /// there), applies `change` to the system and the state, and restarts.
    fn change_inputs(
        &mut self,
        change: impl FnOnce(&mut TetherOde<'s>, &mut [f64]) -> Result<(), SimError>,
    ) -> Result<(), SimError> {
        if self.finished {
            return Err(RunError::Finished {
                time_s: self.t_final,
            }
            .into());
        }
        let wall = Instant::now();
        if self.pending.take().is_some() {
            self.stepper.truncate(self.time_s)?;
            self.process(StepOutcome::Accepted, true)?;
        }
        let t = self.time_s;
        change(&mut self.ode, &mut self.st.ybuf)?;
        self.ode.rebuild_events();
        if !self.finished {
            self.stepper.restart(&mut self.ode, t, &self.st.ybuf)?;
        }
        self.wall_s += wall.elapsed().as_secs_f64();
        Ok(())
    }

    /// Processes one step's outcome: reports the point reached, handles the
    /// discrete changes at it and restarts the integrator where needed.
    /// `cut`: the point is a step cut short by [`Run::change_inputs`] (its
    /// `dydt` is not an evaluation of the right-hand side).
    fn process(&mut self, outcome: StepOutcome, cut: bool) -> Result<(), SimError> {
        let p = self.ode.p;
        let (ode, stepper, run, observer) = (
            &mut self.ode,
            &mut self.stepper,
            &mut self.st,
            &mut self.observer,
        );
        let t = stepper.t();
        observer.on_step(stepper.t_prev(), t);
        let accepted_point =
            !cut && matches!(outcome, StepOutcome::Accepted | StepOutcome::Finished);
        run.ybuf.copy_from_slice(stepper.y());
        // Maxima between the step's ends, on its dense output.
        run.search_between(ode, stepper, accepted_point.then(|| stepper.dydt()));
        // The features' measurements at the point reached.
        for f in p.features.iter() {
            f.at_point(ode, run, t, observer);
        }
        run.last_point_s = t;
        let y = std::mem::take(&mut run.ybuf);
        run.observe_point(ode, t, &y, accepted_point.then(|| stepper.dydt()));
        run.ybuf = y;
        // The strain limit on the tensions of the point just observed
        // (before any sample), every run.
        if let Some((e, tt)) = p.forces.tension.strain_limit(ode.tensions()) {
            return Err(SimError::StrainLimit {
                time_s: t,
                element: e + 1,
                tension_n: tt,
                ea_n: p.forces.tension.axial_stiffness_n,
            });
        }
        run.emit_samples(ode, stepper, observer, false);
        // The features' discrete changes after the point: the first that
        // changes anything restarts the integrator here (an event that ended
        // the step is applied first).
        for f in p.features.after_point_order() {
            if f.after_point(ode, run, outcome, t, observer) {
                ode.rebuild_events();
                match outcome {
                    StepOutcome::Event { .. } => break,
                    StepOutcome::Finished => {
                        self.finished = true;
                        return Ok(());
                    }
                    StepOutcome::Accepted => {
                        stepper.restart(ode, t, &run.ybuf)?;
                        return Ok(());
                    }
                }
            }
        }
        match outcome {
            StepOutcome::Accepted => {}
            StepOutcome::Finished => self.finished = true,
            StepOutcome::Event { index, t } => {
                let kind = ode.active_events()[index];
                stepper.dense_eval(stepper.t_prev(), &mut run.pbuf);
                let done = run.apply_event(ode, kind, t, observer);
                ode.rebuild_events();
                if !done && p.features.any_coincident() {
                    run.apply_coincident(ode, kind, stepper.t_prev(), t, observer);
                }
                if done {
                    self.t_final = t;
                    self.finished = true;
                    return Ok(());
                }
                stepper.restart(ode, t, &run.ybuf)?;
            }
        }
        Ok(())
    }

    /// The summary of the finished run.
    fn summary(&self) -> Result<Summary, SimError> {
        let p = &self.sim.params;
        let n = p.chain.elements;
        let stats = self.stepper.stats();
        let y = self.stepper.y();
        let run = &self.st;
        let mut tracker = run.tracker.clone();
        tracker.finish();
        let mut s = tracker.s;
        let release = Vector3::from(p.config.initial.lead_position_m);
        let horizontal =
            |v: Vector3<f64>| ((v.x - release.x).powi(2) + (v.y - release.y).powi(2)).sqrt();
        let lead_end = run.impacts[0].map(|(_, p)| p).unwrap_or_else(|| pos(y, 0));
        let follower_end = run.impacts[1].map(|(_, p)| p).unwrap_or_else(|| pos(y, n));
        s.lead_impact_time_s = run.impacts[0].map(|(t, _)| t);
        s.follower_impact_time_s = run.impacts[1].map(|(t, _)| t);
        crate::model::rigid_samples::impact_attitudes(
            &mut s,
            p,
            y,
            self.stepper.t(),
            [0, 1].map(|k| run.impacts[k].is_some()),
        );
        s.lead_range_m = horizontal(lead_end);
        s.follower_range_m = horizontal(follower_end);
        s.beads_released = self.ode.mode.released;
        s.end_time_s = self.t_final;
        s.steps_accepted = stats.accepted;
        s.steps_rejected = stats.rejected;
        s.rhs_evals = stats.rhs_evals;
        s.integrator = self.integrator_report();
        if self.opts.reference_lead {
            let (ref_range, deviation, ref_time) = self
                .sim
                .reference_deviation(run.impacts[0].map(|(_, p)| p))?;
            s.untethered_lead_range_m = ref_range;
            s.untethered_lead_impact_time_s = ref_time;
            s.lead_impact_deviation_m = deviation;
        }
        Ok(s)
    }

    /// The integrator's work so far, by method.
    fn integrator_report(&self) -> crate::summary::IntegratorReport {
        use crate::integrator::{MethodStepper, Stepper};
        use crate::summary::{IntegratorReport, MethodReport};
        let span = self.stepper.t();
        let mut r = IntegratorReport {
            method: self.stepper.kind().as_str().to_string(),
            maxima_rhs_evals: self.st.tracker.extremes_evals,
            ..Default::default()
        };
        match &self.stepper {
            Stepper::Dopri5(d) => r.dopri5 = MethodReport::from_stats(&d.stats(), span),
            Stepper::Rosenbrock(m) => r.rosenbrock = MethodReport::from_stats(&m.stats(), span),
            Stepper::Auto(a) => {
                let (d, m) = a.stats_by_method();
                let (td, tm) = a.time_by_method_s();
                r.dopri5 = MethodReport::from_stats(&d, td);
                r.rosenbrock = MethodReport::from_stats(&m, tm);
                r.switches = a.switches();
            }
        }
        r
    }

    /// The complete state of the run, to save and resume later
    /// ([`Run::resume`]); the observer's state is not part of it.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint::new(
            self.sim.config().clone(),
            RunSnapshot {
                opts: self.opts.clone(),
                ode: self.ode.snapshot(),
                stepper: self.stepper.clone(),
                st: self.st.clone(),
                pending: self.pending,
                time_s: self.time_s,
                t_final: self.t_final,
                finished: self.finished,
            },
        )
    }

    /// Resumes a run saved by [`Run::checkpoint`], on the simulation of the
    /// same configuration (build it with
    /// `Simulation::new(checkpoint.config())`), reporting to `observer` from
    /// here on. Stepping on gives bit for bit the results of the run that
    /// was saved.
    pub fn resume(
        sim: &'s Simulation,
        checkpoint: &Checkpoint,
        observer: O,
    ) -> Result<Self, SimError> {
        if checkpoint.config() != sim.config() {
            return Err(CheckpointError::OtherConfiguration.into());
        }
        let s = checkpoint.snapshot().clone();
        let dim = sim.params.dim();
        if s.st.ybuf.len() != dim {
            return Err(CheckpointError::Corrupt(format!(
                "a state of {} components for a system of {dim}",
                s.st.ybuf.len()
            ))
            .into());
        }
        Ok(Run {
            sim,
            opts: s.opts,
            ode: TetherOde::from_snapshot(&sim.params, s.ode),
            stepper: s.stepper,
            st: s.st,
            pending: s.pending,
            time_s: s.time_s,
            t_final: s.t_final,
            finished: s.finished,
            observer,
            wall_s: 0.0,
        })
    }
}
