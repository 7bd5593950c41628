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

/// The follower's acceleration magnitude in `f(t, y)`, m/s².
fn follower_accel(d: &[f64], n: usize) -> f64 {
    Vector3::new(d[6 * n + 3], d[6 * n + 4], d[6 * n + 5]).norm()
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
        let af = follower_accel(d, n);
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
                if let Some(r) = crate::model::rigid_samples::rotation_sample(ode.p, i, y, t) {
                    slot.get_or_insert_with(Default::default)
                        .observe(t, &r, ode.mode.down[i]);
                }
            }
        }
        if let Some(c) = ode.circuit_state() {
            let tr = &mut self.tracker;
            tr.s.electrodynamic
                .get_or_insert_with(Default::default)
                .observe(
                    &mut tr.circuit_last,
                    t,
                    c.emf_v,
                    c.current_a,
                    [c.drag_power_w, c.ohmic_power_w, c.contact_power_w],
                );
        }
        for (_, tr) in ode.contact_trials() {
            let f = tr.load_n.norm();
            let m = &mut self.tracker.s.max_contact_force_n;
            if m.is_none_or(|x| f > x) {
                *m = Some(f);
            }
        }
    }

    /// Searches the dense output of the step just taken, `(t_prev, t)`,
    /// for maxima of the tension and the follower's acceleration between
    /// its ends (see the [`summary`](crate::summary) module): called
    /// before the point at `t` is observed. `end` is `f(t, y(t))` when
    /// the integrator has it with the model's scratch at that evaluation.
    /// Leaves the model's scratch at `(t, y(t))`.
    pub(crate) fn search_between(
        &mut self,
        ode: &mut TetherOde<'_>,
        st: &Stepper,
        end: Option<&[f64]>,
    ) {
        const MARGIN: f64 = 0.8;
        let (t0, t1) = (st.t_prev(), st.t());
        if t1 <= t0 || t0 < self.last_point_s {
            return;
        }
        let n = ode.p.chain.elements;
        let (end_t, end_a) = match end {
            Some(d) if ode.last_rhs_time() == t1 => (
                crate::summary::max_element(ode.tensions()).0,
                follower_accel(d, n),
            ),
            _ => {
                // (Not counted: the point's own evaluation, which a run read
                // between steps may have displaced from the scratch.)
                ode.rhs(t1, st.y(), &mut self.dbuf);
                (
                    crate::summary::max_element(ode.tensions()).0,
                    follower_accel(&self.dbuf, n),
                )
            }
        };
        let (start_t, start_a) = self.tracker.last_extremes;
        let (slope_t, slope_a) = self.tracker.last_slopes;
        // A smooth quantity can peak inside the step above both its ends only
        // if the step ends falling after a rise (the points turned down) or
        // its rise slowed down by more than half.
        let h = t1 - t0;
        let may_peak = |a: f64, b: f64, before: f64| {
            let now = (b - a) / h;
            (now < 0.0 && before > 0.0) || (now >= 0.0 && now < 0.5 * before)
        };
        let tension_due = start_t.max(end_t) > 0.0
            && start_t.max(end_t) >= MARGIN * self.tracker.tension_reference()
            && may_peak(start_t, end_t, slope_t);
        let accel_due = start_a.max(end_a) >= MARGIN * self.tracker.accel_reference()
            && may_peak(start_a, end_a, slope_a);
        if !(tension_due || accel_due) {
            return;
        }
        // The midpoint, then the vertex of the parabola through the ends and
        // the midpoint of whichever quantity peaks there.
        let mid = 0.5 * (t0 + t1);
        let (mid_t, mid_a) = self.eval_between(ode, st, mid);
        let vertex = |a: f64, m: f64, b: f64| -> Option<f64> {
            let curv = a - 2.0 * m + b;
            (m > a.max(b) && curv < 0.0).then(|| {
                let s = 0.5 * (a - b) / curv; // in half-steps from the midpoint
                mid + s.clamp(-1.0, 1.0) * 0.5 * (t1 - t0)
            })
        };
        let mut probes = [None, None];
        if tension_due {
            probes[0] = vertex(start_t, mid_t, end_t);
        }
        if accel_due {
            probes[1] = vertex(start_a, mid_a, end_a);
        }
        if let (Some(a), Some(b)) = (probes[0], probes[1]) {
            if a == b {
                probes[1] = None;
            }
        }
        for tv in probes.into_iter().flatten() {
            if tv > t0 && tv < t1 {
                self.eval_between(ode, st, tv);
            }
        }
        // Leave the model's scratch at the step's end, as the features and
        // the observation of the point expect.
        ode.rhs(t1, st.y(), &mut self.dbuf);
        self.tracker.extremes_evals += 1;
    }

    /// Evaluates the dense output at `t` and records its tension and
    /// follower acceleration as a point between points.
    fn eval_between(&mut self, ode: &mut TetherOde<'_>, st: &Stepper, t: f64) -> (f64, f64) {
        let n = ode.p.chain.elements;
        st.dense_eval(t, &mut self.sbuf);
        let y = std::mem::take(&mut self.sbuf);
        ode.rhs(t, &y, &mut self.dbuf);
        self.sbuf = y;
        self.tracker.extremes_evals += 1;
        let a = follower_accel(&self.dbuf, n);
        self.tracker.observe_between(t, ode.tensions(), a);
        (crate::summary::max_element(ode.tensions()).0, a)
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
            self.fill_sample(ode, ts, &y, obs.wants_node_states());
            self.sbuf = y;
            obs.on_sample(&self.sample);
            self.next_sample += 1;
        }
    }

    /// The sample at time `t` (s), state `y`; with the node states when
    /// `nodes` (else their vectors are left empty).
    fn fill_sample(&mut self, ode: &mut TetherOde<'_>, t: f64, y: &[f64], nodes: bool) {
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
        s.electrodynamic = ode.circuit_state().map(|c| crate::output::CircuitSample {
            emf_v: c.emf_v,
            current_a: c.current_a,
            ohmic_power_w: c.ohmic_power_w,
            contact_power_w: c.contact_power_w,
            drag_power_w: c.drag_power_w,
        });
        s.lead_rotation = crate::model::rigid_samples::rotation_sample(p, 0, y, t);
        s.follower_rotation = crate::model::rigid_samples::rotation_sample(p, n, y, t);
        let r = p.reel_index();
        let (lo, rate) = match p.method {
            Method::FullyDeployed => (p.config.tether.length_m, 0.0),
            _ => (y[r], y[r + 1]),
        };
        s.line_out_m = lo;
        s.line_out_rate_m_s = rate;
        s.reel_resistance_n = if ode.mode.reel == ReelMode::Running {
            ode.reel_resistance_n(t, lo, rate)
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
        if nodes {
            let d = &self.dbuf;
            s.bead_acceleration_m_s2.resize(n - 1, [f64::NAN; 3]);
            for j in 1..n {
                s.bead_acceleration_m_s2[j - 1] = if ode.is_released(j) {
                    [d[6 * j + 3], d[6 * j + 4], d[6 * j + 5]]
                } else {
                    [f64::NAN; 3]
                };
            }
            ode.node_states(
                t,
                y,
                crate::model::NodeStates {
                    strain: &mut s.strain,
                    strain_rate_1_s: &mut s.strain_rate_1_s,
                    node_drag_n: &mut s.node_drag_n,
                },
            );
        } else {
            s.bead_acceleration_m_s2.clear();
            s.node_drag_n.clear();
            s.strain.clear();
            s.strain_rate_1_s.clear();
        }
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
