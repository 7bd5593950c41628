//! The driver: a [`Simulation`] is the immutable, shareable description of a
//! run (validated parameters); [`Simulation::run`] creates the per-run state,
//! advances it event by event and reports to an [`Observer`].

mod space;

use std::time::Instant;

use nalgebra::Vector3;

use crate::config::{EndMotion, SystemConfig};
use crate::deployment::{initial_state, release_bead, to_vec3};
use crate::error::{ConfigError, SimError};
use crate::integrator::{Dopri5, OdeSystem, StepOutcome, Stepper};
use crate::model::{node_name, pos, vel, EventKind, Method, Params, TetherOde};
use crate::output::{Event, EventName, NoOutput, Observer, Recorder, RunInfo, Sample};
use crate::reel::ReelMode;
use crate::reference::{fly_to_ground, FreeBody};
use crate::summary::{Summary, Tracker};

/// Options of one run that do not change the physics.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Output sample rate, Hz (`None`: no samples, summary only).
    pub output_rate_hz: Option<f64>,
    /// Whether to fly the untethered reference lead for the impact deviation
    /// (default true).
    pub reference_lead: bool,
}

impl Default for RunOptions {
    fn default() -> Self {
        RunOptions {
            output_rate_hz: None,
            reference_lead: true,
        }
    }
}

impl RunOptions {
    /// Options with samples at `rate_hz`.
    pub fn with_output_rate(rate_hz: f64) -> Result<Self, ConfigError> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(ConfigError::new(
                "simulation.output_rate",
                format!("{rate_hz} Hz"),
                "a finite sample rate > 0",
            ));
        }
        Ok(RunOptions {
            output_rate_hz: Some(rate_hz),
            ..Default::default()
        })
    }
}

/// A validated system, ready to run any number of times (it is `Send + Sync`;
/// runs share it).
///
/// ```
/// use tether_core::{Simulation, SystemConfig};
/// let mut c = SystemConfig::frost1999_nominal();
/// c.tether.beads = 5;
/// c.solver.end_time_s = 2.0;
/// let sim = Simulation::new(&c).unwrap();
/// let summary = sim.run_summary().unwrap();
/// assert!(summary.steps_accepted > 0);
/// assert!(summary.max_line_out_rate_m_s > 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct Simulation {
    params: Params,
    method: Dopri5,
}

impl Simulation {
    /// Validates `config` and derives what the runs share.
    pub fn new(config: &SystemConfig) -> Result<Self, ConfigError> {
        let params = Params::new(config)?;
        let s = &config.solver;
        let map = |e: crate::integrator::IntegrationError| {
            ConfigError::new("simulation", e.to_string(), "valid integrator settings")
        };
        let mut method = Dopri5::new(s.rtol, s.atol)
            .map_err(map)?
            .with_max_steps(s.max_steps)
            .map_err(map)?;
        if let Some(h) = s.max_step_s {
            method = method.with_h_max(h).map_err(map)?;
        }
        // Check the initial geometry now, so a bad direction is a config error.
        initial_state(&params)?;
        Ok(Simulation { params, method })
    }

    /// The configuration.
    pub fn config(&self) -> &SystemConfig {
        &self.params.config
    }

    /// The derived parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The initial state vector.
    pub fn initial_state(&self) -> Vec<f64> {
        initial_state(&self.params).expect("checked in Simulation::new")
    }

    /// Runs without output; returns the summary.
    pub fn run_summary(&self) -> Result<Summary, SimError> {
        self.run(&RunOptions::default(), &mut NoOutput)
    }

    /// Runs with samples at `rate_hz` and records everything.
    pub fn run_recorded(&self, rate_hz: f64) -> Result<(Summary, Recorder), SimError> {
        let mut rec = Recorder::default();
        let s = self.run(&RunOptions::with_output_rate(rate_hz)?, &mut rec)?;
        Ok((s, rec))
    }

    /// Runs the simulation, reporting samples, events and steps to `observer`.
    pub fn run(&self, opts: &RunOptions, observer: &mut dyn Observer) -> Result<Summary, SimError> {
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
        if p.space.active {
            ode.mode.space = crate::model::space::SpaceMode::new(p, Some(&y0));
            ode.rebuild_events();
        }
        if !ode.mode.joined && ode.mode.reel == ReelMode::Running {
            ode.mode.reel = reel_mode_at_rest(&ode, &y0);
            ode.rebuild_events();
        }
        let mut stepper = Stepper::new(&self.method, &mut ode, 0.0, &y0, t_end)?;
        let mut run = RunState {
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
        if p.space.active {
            // Space events due at the start (a time of 0).
            let sp = &p.space;
            while ode.mode.space.next_mark < sp.marks.len()
                && sp.marks[ode.mode.space.next_mark] <= 0.0
            {
                ode.mode.space.next_mark += 1;
            }
            let mut due = Vec::new();
            if sp.retrieval.is_some_and(|r| r.start_time_s <= 0.0) {
                due.push(EventKind::RetrievalStart);
            }
            if sp
                .severance
                .is_some_and(|s| s.time_s.is_some_and(|t| t <= 0.0))
            {
                due.push(EventKind::SeverTime);
            }
            if !due.is_empty() {
                for kind in due {
                    run.apply_space_event(&mut ode, kind, 0.0, observer);
                }
                ode.rebuild_events();
                stepper.restart(&mut ode, 0.0, &run.ybuf)?;
            }
        }
        run.emit_samples(&mut ode, &stepper, observer, true);
        run.observe_point(&mut ode, 0.0, &y0, None);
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
        let mut t_final = t_end;
        loop {
            let outcome = stepper.step(&mut ode)?;
            let t = stepper.t();
            observer.on_step(stepper.t_prev(), t);
            let accepted_point = matches!(outcome, StepOutcome::Accepted | StepOutcome::Finished);
            if !ode.mode.space.contacts.is_empty() {
                run.tracker.s.time_in_contact_s += t - run.last_point_s;
            }
            run.ybuf.copy_from_slice(stepper.y());
            if p.space.active && !p.space.quads.is_empty() {
                run.check_through_panel(&ode, t, observer);
            }
            run.last_point_s = t;
            let y = std::mem::take(&mut run.ybuf);
            run.observe_point(&mut ode, t, &y, accepted_point.then(|| stepper.dydt()));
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
            run.emit_samples(&mut ode, &stepper, observer, false);
            if p.space.active && ode.any_resting() && matches!(outcome, StepOutcome::Accepted) {
                let mut y = std::mem::take(&mut run.ybuf);
                // Judge lift-off on the forces at the step's end (the last
                // evaluation may have been for an output sample).
                ode.rhs(t, &y, &mut run.dbuf);
                let lifted = ode.lift_resting(&y);
                let settled = ode.settle_resting(&mut y);
                run.ybuf = y;
                if !lifted.is_empty() || settled {
                    ode.rebuild_events();
                    stepper.restart(&mut ode, t, &run.ybuf)?;
                    continue;
                }
            }
            if p.space.active && !ode.mode.space.contacts.is_empty() {
                // Commit the contacts' solved state; those pulled off their
                // edges are released here.
                let y = std::mem::take(&mut run.ybuf);
                let off = ode.commit_contacts(&y);
                run.ybuf = y;
                if !off.is_empty() {
                    run.release_contacts(&mut ode, &off, t, space::SLID_OFF, observer);
                    ode.rebuild_events();
                    if !matches!(outcome, StepOutcome::Event { .. }) {
                        if matches!(outcome, StepOutcome::Finished) {
                            break;
                        }
                        stepper.restart(&mut ode, t, &run.ybuf)?;
                        continue;
                    }
                }
            }
            if p.space.active
                && !ode.mode.space.deferred.is_empty()
                && !matches!(outcome, StepOutcome::Event { .. })
                && run.resolve_deferred(&mut ode, t, observer)
            {
                ode.rebuild_events();
                if matches!(outcome, StepOutcome::Finished) {
                    break;
                }
                stepper.restart(&mut ode, t, &run.ybuf)?;
                continue;
            }
            match outcome {
                StepOutcome::Accepted => {}
                StepOutcome::Finished => break,
                StepOutcome::Event { index, t } => {
                    let kind = ode.active_events()[index];
                    stepper.dense_eval(stepper.t_prev(), &mut run.pbuf);
                    let done = run.apply_event(&mut ode, kind, t, observer);
                    ode.rebuild_events();
                    if p.space.active && !done {
                        run.rescan_space_events(&mut ode, kind, stepper.t_prev(), t, observer);
                    }
                    if done {
                        t_final = t;
                        break;
                    }
                    stepper.restart(&mut ode, t, &run.ybuf)?;
                }
            }
        }
        let stats = stepper.stats();
        let y = stepper.y();
        let mut tracker = run.tracker;
        tracker.finish();
        let mut s = tracker.s;
        let release = Vector3::from(p.config.initial.lead_position_m);
        let horizontal =
            |v: Vector3<f64>| ((v.x - release.x).powi(2) + (v.y - release.y).powi(2)).sqrt();
        let lead_end = run.impacts[0].map(|(_, p)| p).unwrap_or_else(|| pos(y, 0));
        let follower_end = run.impacts[1].map(|(_, p)| p).unwrap_or_else(|| pos(y, n));
        s.lead_impact_time_s = run.impacts[0].map(|(t, _)| t);
        s.follower_impact_time_s = run.impacts[1].map(|(t, _)| t);
        s.lead_range_m = horizontal(lead_end);
        s.follower_range_m = horizontal(follower_end);
        s.beads_released = ode.mode.released;
        s.end_time_s = t_final;
        s.steps_accepted = stats.accepted;
        s.steps_rejected = stats.rejected;
        s.rhs_evals = stats.rhs_evals;
        if opts.reference_lead {
            let (ref_range, deviation) =
                self.reference_deviation(run.impacts[0].map(|(_, p)| p))?;
            s.untethered_lead_range_m = ref_range;
            s.lead_impact_deviation_m = deviation;
        }
        s.wall_time_s = wall.elapsed().as_secs_f64();
        Ok(s)
    }

    /// Range of the untethered lead, and the tethered lead's along-heading
    /// impact deviation from it.
    fn reference_deviation(
        &self,
        impact: Option<Vector3<f64>>,
    ) -> Result<(Option<f64>, Option<f64>), SimError> {
        let p = &self.params;
        let c = &p.config;
        if !c.environment.ground || !matches!(c.lead.motion, EndMotion::Free) {
            return Ok((None, None));
        }
        let mut body = FreeBody {
            env: &p.env,
            drag: &p.lead_drag,
            area_m2: c.lead.reference_area_m2,
            mass_kg: c.lead.mass_kg,
            ground: true,
        };
        let p0 = c.initial.lead_position_m;
        let v0 = c.initial.lead_velocity_m_s;
        let y0 = [p0[0], p0[1], p0[2], v0[0], v0[1], v0[2]];
        // Fly long enough to land: the reference is not limited by the run's end.
        let (_, ref_end, landed) = fly_to_ground(
            &mut body,
            &self.method,
            &y0,
            10.0 * c.solver.end_time_s + 600.0,
        )?;
        if !landed {
            return Ok((None, None));
        }
        let release = Vector3::from(p0);
        let ref_range = ((ref_end.x - release.x).powi(2) + (ref_end.y - release.y).powi(2)).sqrt();
        let heading = {
            let h = Vector3::new(v0[0], v0[1], 0.0);
            if h.norm() > 0.0 {
                h.normalize()
            } else {
                Vector3::x()
            }
        };
        let dev = impact.map(|ip| (ip - ref_end).dot(&heading));
        Ok((Some(ref_range), dev))
    }
}

/// Largest number of output samples a run may produce.
pub const MAX_SAMPLES: f64 = 1e8;

/// Whether a reel at rest (s' = 0) starts turning: only if the exit tension
/// exceeds the resistance (a brake cannot drive the reel backwards).
fn reel_mode_at_rest(ode: &TetherOde<'_>, y: &[f64]) -> ReelMode {
    let r = ode.p.reel_index();
    let resist = ode.p.reel.resistance_n(y[r], 0.0);
    if resist == 0.0 || ode.exit_tension(y) > resist {
        ReelMode::Running
    } else {
        ReelMode::Stalled
    }
}

/// Per-run bookkeeping of the driver.
struct RunState {
    tracker: Tracker,
    sample: Sample,
    /// The state at the current point (events are applied to it).
    ybuf: Vec<f64>,
    /// The state at an output time (dense output), kept apart from `ybuf`.
    sbuf: Vec<f64>,
    dbuf: Vec<f64>,
    next_sample: u64,
    dt_out: Option<f64>,
    /// Impact time and point of the lead and the follower.
    impacts: [Option<(f64, Vector3<f64>)>; 2],
    /// The state at the start of the step that ended in an event.
    pbuf: Vec<f64>,
    /// Time of the last point observed, s.
    last_point_s: f64,
    /// Whether a piece of the line passed through a panel at the last point.
    through_panel: bool,
}

impl RunState {
    /// Checks the state just reached (`self.ybuf`, at `t`) for a piece of
    /// the line passing through a panel: adds the step to the time through
    /// one and reports when it starts.
    fn check_through_panel(&mut self, ode: &TetherOde<'_>, t: f64, obs: &mut dyn Observer) {
        let found = ode.line_through_panel(&self.ybuf);
        let was_through = std::mem::replace(&mut self.through_panel, found.is_some());
        let Some(pen) = found else {
            return;
        };
        let s = &mut self.tracker.s;
        s.time_through_panel_s += t - self.last_point_s;
        s.first_through_panel_time_s.get_or_insert(t);
        s.max_through_panel_depth_m = Some(
            s.max_through_panel_depth_m
                .map_or(pen.depth_m, |d| d.max(pen.depth_m)),
        );
        if !was_through {
            obs.on_event(&Event {
                time_s: t,
                kind: EventName::LineThroughPanel,
                detail: format!(
                    "element {} passes through {} {:.6} m inside its edges",
                    pen.element + 1,
                    ode.p.space.quad_name(pen.quad),
                    pen.depth_m
                ),
            });
        }
    }

    /// Updates the extremes at an accepted point.
    ///
    /// `dydt` is f(t, y) when the caller has it and the model's scratch holds
    /// the tensions of that same evaluation (after an accepted step, the
    /// integrator's last stage is exactly there); otherwise the right-hand
    /// side is evaluated again.
    fn observe_point(&mut self, ode: &mut TetherOde<'_>, t: f64, y: &[f64], dydt: Option<&[f64]>) {
        let n = ode.p.chain.elements;
        let d: &[f64] = match dydt {
            Some(d) if ode.last_rhs_time() == t => d,
            _ => {
                ode.rhs(t, y, &mut self.dbuf);
                &self.dbuf
            }
        };
        let r = ode.p.reel_index();
        let af = Vector3::new(d[6 * n + 3], d[6 * n + 4], d[6 * n + 5]).norm();
        let rate = if ode.p.method == Method::FullyDeployed {
            0.0
        } else {
            y[r + 1]
        };
        let rel = (vel(y, n).norm() - vel(y, 0).norm()).abs();
        self.tracker.observe(t, ode.tensions(), af, rate, rel);
        for (_, tr) in ode.contact_trials() {
            let f = tr.load_n.norm();
            let m = &mut self.tracker.s.max_contact_force_n;
            if m.is_none_or(|x| f > x) {
                *m = Some(f);
            }
        }
    }

    /// Emits every sample due in the last step (or the one at t = 0).
    fn emit_samples(
        &mut self,
        ode: &mut TetherOde<'_>,
        st: &Stepper,
        obs: &mut dyn Observer,
        initial: bool,
    ) {
        let Some(dt) = self.dt_out else { return };
        loop {
            let ts = self.next_sample as f64 * dt;
            let due = if initial {
                self.next_sample == 0
            } else {
                ts <= st.t()
            };
            if !due || ts > ode.p.config.solver.end_time_s + 1e-9 * dt {
                return;
            }
            if initial {
                self.sbuf.copy_from_slice(st.y());
            } else {
                st.dense_eval(ts.max(st.t_prev()), &mut self.sbuf);
            }
            let y = std::mem::take(&mut self.sbuf);
            self.fill_sample(ode, ts, &y);
            self.sbuf = y;
            obs.on_sample(&self.sample);
            self.next_sample += 1;
        }
    }

    fn fill_sample(&mut self, ode: &mut TetherOde<'_>, t: f64, y: &[f64]) {
        let p = ode.p;
        let n = p.chain.elements;
        ode.rhs(t, y, &mut self.dbuf);
        let body = |i: usize, d: &[f64]| crate::output::BodyState {
            position_m: to_vec3(&pos(y, i)),
            velocity_m_s: to_vec3(&vel(y, i)),
            acceleration_m_s2: [d[6 * i + 3], d[6 * i + 4], d[6 * i + 5]],
        };
        let s = &mut self.sample;
        s.time_s = t;
        s.lead = body(0, &self.dbuf);
        s.follower = body(n, &self.dbuf);
        let r = p.reel_index();
        let (lo, rate) = match p.method {
            Method::FullyDeployed => (p.config.tether.length_m, 0.0),
            _ => (y[r], y[r + 1]),
        };
        s.line_out_m = lo;
        s.line_out_rate_m_s = rate;
        s.reel_resistance_n = if ode.mode.reel == ReelMode::Running {
            p.reel.resistance_n(lo, rate)
        } else {
            0.0
        };
        s.tension_n.copy_from_slice(ode.tensions());
        for e in 1..ode.first_airborne().min(n) {
            s.tension_n[e] = 0.0;
        }
        for j in 1..n {
            s.bead_velocity_m_s[j - 1] = if ode.is_released(j) {
                to_vec3(&vel(y, j))
            } else {
                [f64::NAN; 3]
            };
            s.bead_position_m[j - 1] = if ode.is_released(j) {
                to_vec3(&pos(y, j))
            } else {
                [f64::NAN; 3]
            };
        }
        let (mut tmax, mut imax) = (0.0, 0);
        for (i, &tt) in s.tension_n.iter().enumerate() {
            if tt > tmax {
                tmax = tt;
                imax = i;
            }
        }
        s.max_tension_n = tmax;
        s.max_tension_element = imax;
        s.tension_lead_end_n = s.tension_n[0];
        s.tension_follower_end_n = if ode.first_airborne() == n {
            s.tension_n[0]
        } else {
            s.tension_n[n - 1]
        };
        s.contacts.clear();
        s.contact_force_n = 0.0;
        for (c, tr) in ode.contact_trials() {
            s.contact_force_n += tr.load_n.norm();
            let x = p.space.quads[c.quad].edges[c.edge].point(tr.p_m);
            s.contacts.push(crate::output::ContactSample {
                id: c.id,
                quad: c.quad,
                edge: c.edge,
                element: c.element + 1,
                point_m: to_vec3(&x),
                force_n: to_vec3(&tr.load_n),
                sliding: tr.sliding,
            });
        }
    }

    /// Applies an event to the state in `ybuf` and the mode; returns true if
    /// the run is over.
    fn apply_event(
        &mut self,
        ode: &mut TetherOde<'_>,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) -> bool {
        let p = ode.p;
        let n = p.chain.elements;
        let r = p.reel_index();
        let mut emit = |name: EventName, detail: String| {
            obs.on_event(&Event {
                time_s: t,
                kind: name,
                detail,
            })
        };
        match kind {
            EventKind::Separation => {
                ode.mode.joined = false;
                if p.method != Method::FullyDeployed {
                    ode.mode.reel = reel_mode_at_rest(ode, &self.ybuf);
                }
                emit(EventName::Separation, String::new());
            }
            EventKind::Release(j) => {
                release_bead(p, &mut self.ybuf, j);
                ode.mode.released += 1;
                if !ode.mode.space.contacts.is_empty() {
                    ode.split_exit_contacts(j);
                }
                emit(EventName::BeadRelease, node_name(j, n));
            }
            EventKind::LineFullyOut => {
                self.ybuf[r] = p.config.tether.length_m;
                self.ybuf[r + 1] = 0.0;
                ode.mode.reel = ReelMode::Locked;
                ode.mode.snatch_pending = true;
                self.tracker.line_locked(t);
                emit(EventName::LineFullyOut, String::new());
            }
            EventKind::ReelStall => {
                self.ybuf[r + 1] = 0.0;
                ode.mode.reel = ReelMode::Stalled;
                emit(EventName::ReelStall, String::new());
            }
            EventKind::ReelRestart => {
                ode.mode.reel = ReelMode::Running;
                emit(EventName::ReelRestart, String::new());
            }
            EventKind::Snatch => {
                ode.mode.snatch_pending = false;
                self.tracker.s.snatch_time_s = Some(t);
                emit(EventName::Snatch, String::new());
            }
            EventKind::Ground(i) => {
                ode.mode.down[i] = true;
                self.ybuf[6 * i + 2] = 0.0;
                self.ybuf[6 * i + 3..6 * i + 6].fill(0.0);
                let point = pos(&self.ybuf, i);
                if i == 0 {
                    self.impacts[0] = Some((t, point));
                    self.tracker.close_window();
                } else if i == n {
                    self.impacts[1] = Some((t, point));
                    self.tracker.close_window();
                }
                emit(EventName::GroundImpact, node_name(i, n));
            }
            _ => self.apply_space_event(ode, kind, t, obs),
        }
        // The run ends when every free end body is down.
        let free: Vec<usize> = [0, n]
            .into_iter()
            .filter(|&i| matches!(p.motion(i), EndMotion::Free))
            .collect();
        !free.is_empty() && free.iter().all(|&i| ode.mode.down[i])
    }
}
