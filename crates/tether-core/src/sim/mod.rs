//! The driver: a [`Simulation`] is the immutable, shareable description of a
//! run (validated parameters); [`Simulation::run`] creates the per-run state,
//! advances it event by event and reports to an [`Observer`].

pub mod checkpoint;
pub mod run;

pub use crate::error::{CheckpointError, RunError};
pub use checkpoint::Checkpoint;
pub use run::{ReelState, Run};

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::config::{EndMotion, SystemConfig};
use crate::deployment::{initial_state, to_vec3};
use crate::error::{ConfigError, SimError};
use crate::integrator::{AnyMethod, OdeSystem, Stepper};
use crate::model::features::RunState;
use crate::model::{pos, vel, EventKind, Method, Params, TetherOde};
use crate::output::{NoOutput, Observer, Recorder};
use crate::reel::ReelMode;
use crate::reference::{fly_to_ground, FreeBody};
use crate::summary::Summary;

/// Options of one run that do not change the physics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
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
    method: AnyMethod,
}

impl Simulation {
    /// Validates `config` and derives what the runs share.
    pub fn new(config: &SystemConfig) -> Result<Self, ConfigError> {
        let params = Params::new(config)?;
        let method = config.solver.build_method()?;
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

    /// Runs the simulation, reporting samples, events and steps to `observer`
    /// (the same as [`Simulation::start`] then [`Run::finish`]).
    pub fn run(&self, opts: &RunOptions, observer: &mut dyn Observer) -> Result<Summary, SimError> {
        let (summary, _) = self.start(opts, observer)?.finish()?;
        Ok(summary)
    }

    /// Range of the untethered lead at its landing (flown to the ground
    /// however long it takes, up to 10 × the end time + 600 s, so the range
    /// does not depend on the run's end time), the tethered lead's
    /// along-heading impact deviation from it, and the untethered lead's
    /// landing time.
    #[allow(clippy::type_complexity)]
    fn reference_deviation(
        &self,
        impact: Option<Vector3<f64>>,
    ) -> Result<(Option<f64>, Option<f64>, Option<f64>), SimError> {
        let p = &self.params;
        let c = &p.config;
        if !c.environment.ground || !matches!(c.lead.motion, EndMotion::Free) {
            return Ok((None, None, None));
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
        // A lone body is not stiff: a Rosenbrock run flies it with DOPRI5 at
        // the same tolerances (automatic switching does so by itself).
        let reference_method = match &self.method {
            AnyMethod::Rosenbrock(m) => AnyMethod::Dopri5(
                crate::integrator::Dopri5::from_tolerances(crate::integrator::Method::tolerances(
                    m,
                ))
                .and_then(|d| d.with_max_steps(m.max_steps()))
                .map_err(crate::error::SimError::from)?,
            ),
            other => other.clone(),
        };
        let (ref_time, ref_end, landed) = fly_to_ground(
            &mut body,
            &reference_method,
            &y0,
            10.0 * c.solver.end_time_s + 600.0,
        )?;
        if !landed {
            return Ok((None, None, None));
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
        Ok((Some(ref_range), dev, Some(ref_time)))
    }
}

/// Largest number of output samples a run may produce.
pub const MAX_SAMPLES: f64 = 1e8;

impl RunState {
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
        if ode.p.rigid.iter().any(Option::is_some) {
            let rb = self
                .tracker
                .s
                .rigid_bodies
                .get_or_insert_with(Default::default);
            for (i, slot) in [(0, &mut rb.lead), (n, &mut rb.follower)] {
                if let Some(r) = crate::rigid::rotation_sample(ode.p, i, y) {
                    slot.get_or_insert_with(Default::default)
                        .observe(t, &r, ode.mode.down[i]);
                }
            }
        }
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
        s.lead_rotation = crate::rigid::rotation_sample(p, 0, y);
        s.follower_rotation = crate::rigid::rotation_sample(p, n, y);
        let r = p.reel_index();
        let (lo, rate) = match p.method {
            Method::FullyDeployed => (p.config.tether.length_m, 0.0),
            _ => (y[r], y[r + 1]),
        };
        s.line_out_m = lo;
        s.line_out_rate_m_s = rate;
        s.reel_resistance_n = if ode.mode.reel == ReelMode::Running {
            ode.reel_resistance_n(lo, rate)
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

    /// Applies an event to the state in `ybuf` and the mode (through the
    /// feature that owns it); returns true if the run is over.
    fn apply_event(
        &mut self,
        ode: &mut TetherOde<'_>,
        kind: EventKind,
        t: f64,
        obs: &mut dyn Observer,
    ) -> bool {
        let features = &ode.p.features;
        features.apply(ode, self, kind, t, obs)
    }

    /// After an event at `t` (the step began at `t_prev`, state
    /// `self.pbuf`): applies every other event of a feature whose events
    /// may coincide ([`crate::model::features::Feature::coincident`]) that crossed
    /// at the same time. The integrator returns simultaneous events one by
    /// one, but the restart after the first would forget the others (e.g.
    /// all the collinear elements of a straight line crossing an edge's line
    /// at once, one of them within the edge).
    fn apply_coincident(
        &mut self,
        ode: &mut TetherOde<'_>,
        first: EventKind,
        t_prev: f64,
        t: f64,
        obs: &mut dyn Observer,
    ) {
        let features = &ode.p.features;
        let mut done = vec![first];
        for _ in 0..10_000 {
            let mut fired = None;
            for (i, &k) in ode.active_events().iter().enumerate() {
                let owner = ode.event_owner(i);
                let f = features.get(owner);
                if !f.coincident() || done.contains(&k) {
                    continue;
                }
                let g0 = f.value(ode, k, t_prev, &self.pbuf);
                let g1 = f.value(ode, k, t, &self.ybuf);
                if f.direction(k).crossed(g0, g1) {
                    fired = Some((k, owner));
                    break;
                }
            }
            let Some((k, owner)) = fired else { return };
            done.push(k);
            features.get(owner).apply(ode, self, k, t, obs);
            ode.rebuild_events();
        }
    }
}
