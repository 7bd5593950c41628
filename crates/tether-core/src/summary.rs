//! The summary of a run: every metric in SI units, `None` where the thing
//! measured did not happen (the line never fully out, no impact, …).
//!
//! Extremes are taken at every accepted integration step and event point,
//! not at output samples, so the summary does not depend on the output
//! rate; the tension maxima (`max_tension_n`, `snatch_load_n`,
//! `deployment_max_tension_n`) and `max_follower_accel_g` also between
//! them, on the integrator's dense output. A smooth quantity can peak
//! inside a step above both its ends only where the points turn down (the
//! step falls after a rising one) or its rise slows by more than half; on
//! such a step, when either end is at least 80 % of the running maximum it
//! could raise (the open snatch window's peak, the deployment load before
//! the lock, else the run's maximum; the follower's acceleration
//! likewise), the right-hand side is evaluated on the dense output at the
//! step's midpoint and, if that is the step's largest value, at the vertex
//! of the parabola through the three values. A peak inside a long step is
//! so found rather than clipped (peaks between accepted points are a few
//! per cent above them at the documented tolerances; the 80 % margin
//! covers 25 %). The line-out rate is taken at the points only.
//!
//! **Time to steady state** is defined as follows. From the time the line is
//! fully out until the first ground impact of the lead or follower (or the end
//! of the run), track the speed difference `| |v_follower| − |v_lead| |` —
//! the thesis' steady state is "where the lead and follower projectiles fall
//! at the same speed". (The velocity *vectors* keep differing by the slow
//! rotation of the towed line as the flight path bends, so their difference is
//! not used.) The time to steady state is the last time in that window at
//! which the speed difference is above the band of
//! [`crate::config::SteadyStateConfig`] (or the full-out time if it never
//! is). If it is still above the band at the end of the window, steady state
//! was not reached and the metric is `None`.
//!
//! # The snatch load
//!
//! The **snatch transient** is the first stretch–recoil cycle of the line
//! after full deployment: it opens when the reel locks (the line fully out)
//! and closes at the first *minimum* of the lead–follower distance after the
//! snatch (the first distance maximum after full deployment,
//! `snatch_time_s`), when the bodies have sprung back together — or
//! earlier, when an end body reaches the ground or the line is cut. The
//! **snatch load** `snatch_load_n` is the largest element tension in that
//! window, taken as `max_tension_n` is (every accepted step and event point,
//! and the dense output between them), with its time and element; `max_tension_n` stays the
//! largest tension of the whole run (e.g. the tow at the lead's impact, or a
//! later re-snatch). The window is bounded by the motion of the bodies, not
//! by a time or a tension threshold, so it fits a stiff line (a short cycle)
//! and a soft one (a long cycle, thesis §3.4) alike, and it contains the
//! peak even where the line's tension wave makes it come after the distance
//! maximum. A run whose line never snatches (no distance maximum after full
//! deployment before the end) has no snatch load.
//!
//! A **re-snatch** is a later snatch after the line went slack: once the
//! first transient is over, a point where no element carries tension arms
//! it; the first point taut again opens its window, its distance maximum
//! (located between accepted steps by linear interpolation of the distance
//! rate, without touching the integration) is a `snatch` event, and its
//! window closes at the next distance minimum, as for the first. At the
//! close of every snatch window the run reports a `snatch-load` event with
//! that snatch's load, its time and element, and `snatches` counts them.
//!
//! The **deployment load** `deployment_max_tension_n` is the largest
//! tension before the line is fully out; the optimiser's transient line
//! load Tt is the larger of it and the snatch load (the loads a reel design
//! changes), see `tether_app::sweep::transient_max_tension`.

use serde::{Deserialize, Serialize};

use crate::units::STANDARD_GRAVITY_M_S2;

/// Every summary metric of a run (SI units; `None` when it did not occur).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Summary {
    /// Time the line is fully out (the reel locks), s.
    pub line_fully_out_time_s: Option<f64>,
    /// Snatch time: first maximum of the lead–follower distance after the line
    /// is fully out, s.
    pub snatch_time_s: Option<f64>,
    /// The snatch load: largest element tension of the snatch transient,
    /// from full deployment to the first minimum of the lead–follower
    /// distance after the snatch (see the module documentation), N.
    pub snatch_load_n: Option<f64>,
    /// When the snatch load occurred, s.
    pub snatch_load_time_s: Option<f64>,
    /// Which element carried the snatch load (0 = at the lead).
    pub snatch_load_element: Option<usize>,
    /// Number of snatches: the first and every re-snatch after the line
    /// went slack (each has its `snatch` and `snatch-load` events).
    pub snatches: usize,
    /// The deployment load: largest element tension before the line is
    /// fully out, N (`None` if it never is).
    pub deployment_max_tension_n: Option<f64>,
    /// Largest element tension over the run, N.
    pub max_tension_n: f64,
    /// When it occurred, s.
    pub max_tension_time_s: f64,
    /// Which element carried it (0 = at the lead).
    pub max_tension_element: usize,
    /// Largest follower acceleration magnitude, in units of standard gravity.
    pub max_follower_accel_g: f64,
    /// Largest line-out rate, m/s.
    pub max_line_out_rate_m_s: f64,
    /// Time to steady state, s (definition in the module documentation).
    pub time_to_steady_state_s: Option<f64>,
    /// Lead ground-impact time, s.
    pub lead_impact_time_s: Option<f64>,
    /// Follower ground-impact time, s.
    pub follower_impact_time_s: Option<f64>,
    /// Horizontal distance of the lead from the release point at impact (or
    /// at the end of the run), m.
    pub lead_range_m: f64,
    /// Horizontal distance of the follower from the release point at impact
    /// (or at the end of the run), m.
    pub follower_range_m: f64,
    /// Range of the same lead body dropped without a tether, at its landing,
    /// m: it is flown to the ground however long that takes (up to 10 × the
    /// end time + 600 s), even past the run's end time, so it can stand
    /// beside a tethered lead still airborne at the end (compare
    /// `lead_impact_time_s` and `untethered_lead_impact_time_s`). `None`
    /// without a ground, for a lead that is not free, or if it does not land
    /// by then.
    pub untethered_lead_range_m: Option<f64>,
    /// When the untethered lead lands, s (`None` as for
    /// `untethered_lead_range_m`).
    pub untethered_lead_impact_time_s: Option<f64>,
    /// Lead impact-point deviation from the untethered lead's, along the
    /// initial heading, m (negative: short).
    pub lead_impact_deviation_m: Option<f64>,
    /// Number of beads released (pop-out) or in the air.
    pub beads_released: usize,
    /// Number of distinct edge contacts made (a contact sliding past a bead
    /// counts once).
    pub contacts: usize,
    /// Time of the first edge contact, s.
    pub first_contact_time_s: Option<f64>,
    /// Largest contact force (magnitude of one contact's load on its edge),
    /// N, at accepted steps; `None` without contact.
    pub max_contact_force_n: Option<f64>,
    /// Total time with at least one edge contact, s.
    pub time_in_contact_s: f64,
    /// Number of face impacts.
    pub face_impacts: usize,
    /// Total time with a piece of the line passing through a panel (meeting
    /// its plane more than its thickness inside its edges) at the ends of
    /// the steps, s. It should be 0: anything else is a crossing of an edge
    /// the contact model missed, and the results after it are suspect.
    pub time_through_panel_s: f64,
    /// When a piece of the line was first found passing through a panel, s.
    pub first_through_panel_time_s: Option<f64>,
    /// The deepest such piece: how far inside the quad's edges it met the
    /// plane, m (`None` if none did).
    pub max_through_panel_depth_m: Option<f64>,
    /// Largest wrap of the line around one structure edge, rad: the
    /// absolute value of the signed wrap angle (the sum of the line's turns
    /// at its contacts on that edge, `docs/space.md`, *Entanglement*), at
    /// the points the run reached; `None` without contact.
    #[serde(default)]
    pub max_wrap_rad: Option<f64>,
    /// When the line first became entangled with the structure, s: it wraps
    /// one edge by `structure.entangled_wrap_turns` (default a quarter turn)
    /// or touches two edges that share no corner at once; `None` if it
    /// never did.
    #[serde(default)]
    pub entangled_time_s: Option<f64>,
    /// Time the tether was cut, s.
    pub severance_time_s: Option<f64>,
    /// Beads absorbed by the reel during retrieval.
    pub beads_absorbed: usize,
    /// Simulated end time, s.
    pub end_time_s: f64,
    /// Accepted integration steps.
    pub steps_accepted: u64,
    /// Rejected integration steps.
    pub steps_rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evals: u64,
    /// The integrator's work, by method.
    #[serde(default)]
    pub integrator: IntegratorReport,
    /// Wall-clock time of the run, s (the only field that is not
    /// deterministic).
    pub wall_time_s: f64,
    /// The rigid end bodies' extremes (`None` when both ends are point
    /// masses; `summary.json` then leaves the key out).
    #[serde(default)]
    pub rigid_bodies: Option<RigidBodiesSummary>,
    /// The electrodynamic tether's circuit over the run (`None` without
    /// `[electrodynamic]`; `summary.json` then leaves the key out).
    #[serde(default)]
    pub electrodynamic: Option<ElectrodynamicSummary>,
}

/// The electrodynamic tether's circuit over a run (`electrodynamic` in
/// `summary.json`): extremes and energies at the accepted steps and event
/// points, the energies by the trapezoidal rule between them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct ElectrodynamicSummary {
    /// Largest |current|, A.
    pub max_current_a: f64,
    /// Largest |EMF|, V.
    pub max_emf_v: f64,
    /// Largest drag power I · EMF, W.
    pub max_drag_power_w: f64,
    /// The current at the end, A.
    pub final_current_a: f64,
    /// The EMF at the end, V.
    pub final_emf_v: f64,
    /// Energy dissipated in the circuit resistance, ∫ I² R dt, J.
    pub ohmic_energy_j: f64,
    /// Energy into the plasma contacts, ∫ (I² R_c + |I| V_c) dt, J.
    pub contact_energy_j: f64,
    /// Work of the drag, ∫ I · EMF dt = −∫ Σ F·v_rel dt, J.
    pub drag_energy_j: f64,
}

impl ElectrodynamicSummary {
    /// Adds the point at `t_s` with EMF `emf_v`, current `current_a` and
    /// drag, ohmic and contact powers (W); `last` holds the time and powers
    /// of the previous point (for the trapezoidal rule).
    pub fn observe(
        &mut self,
        last: &mut Option<[f64; 4]>,
        t_s: f64,
        emf_v: f64,
        current_a: f64,
        powers_w: [f64; 3],
    ) {
        let [drag, ohmic, contact] = powers_w;
        self.max_current_a = self.max_current_a.max(current_a.abs());
        self.max_emf_v = self.max_emf_v.max(emf_v.abs());
        self.max_drag_power_w = self.max_drag_power_w.max(drag);
        self.final_current_a = current_a;
        self.final_emf_v = emf_v;
        if let Some([t0, d0, o0, c0]) = *last {
            let h = 0.5 * (t_s - t0);
            self.drag_energy_j += h * (d0 + drag);
            self.ohmic_energy_j += h * (o0 + ohmic);
            self.contact_energy_j += h * (c0 + contact);
        }
        *last = Some([t_s, drag, ohmic, contact]);
    }
}

/// Extremes of the rigid end bodies (`rigid_bodies` in `summary.json`),
/// over the accepted steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct RigidBodiesSummary {
    /// The lead's, when it is rigid.
    pub lead: Option<RigidBodySummary>,
    /// The follower's, when it is rigid.
    pub follower: Option<RigidBodySummary>,
}

/// Extremes of one rigid end body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct RigidBodySummary {
    /// Largest total angle of attack, rad.
    pub max_total_alpha_rad: f64,
    /// When, s.
    pub max_total_alpha_time_s: f64,
    /// Largest angular speed |ω|, rad/s.
    pub max_angular_rate_rad_s: f64,
    /// When, s.
    pub max_angular_rate_time_s: f64,
    /// Attitude quaternion `(w, x, y, z)` when the body reached the ground
    /// (`None` if it did not).
    pub impact_attitude: Option<[f64; 4]>,
    /// Yaw, pitch and roll at impact, rad (`None` if it did not land).
    pub impact_yaw_pitch_roll_rad: Option<[f64; 3]>,
}

impl RigidBodySummary {
    /// Updates the extremes with the rotation `r` at time `t_s`, and the
    /// impact attitude once the body is `down`.
    pub fn observe(&mut self, t_s: f64, r: &crate::output::RotationSample, down: bool) {
        if r.total_alpha_rad > self.max_total_alpha_rad {
            self.max_total_alpha_rad = r.total_alpha_rad;
            self.max_total_alpha_time_s = t_s;
        }
        let w = r.angular_velocity_rad_s;
        let rate = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        if rate > self.max_angular_rate_rad_s {
            self.max_angular_rate_rad_s = rate;
            self.max_angular_rate_time_s = t_s;
        }
        if down && self.impact_attitude.is_none() {
            self.impact_attitude = Some(r.attitude);
            self.impact_yaw_pitch_roll_rad = Some(r.yaw_pitch_roll_rad);
        }
    }
}

/// What the integrator did (`integrator` in `summary.json`): the method
/// chosen (`simulation.integrator`), how often automatic switching changed
/// method, and each method's work. The totals are the summary's
/// `steps_accepted`, `steps_rejected` and `rhs_evals`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct IntegratorReport {
    /// `"auto"`, `"dopri5"`, `"rosenbrock"` or `"rodas4p"`.
    pub method: String,
    /// Switches between the methods (automatic switching only).
    pub switches: u64,
    /// Dormand–Prince 5(4)'s share.
    pub dopri5: MethodReport,
    /// The Rosenbrock method's share (ROS34PW2, or RODAS4P under
    /// `"rodas4p"`).
    pub rosenbrock: MethodReport,
    /// Right-hand-side evaluations spent searching the dense output for
    /// the maxima between accepted points (module documentation), besides
    /// the methods' own.
    #[serde(default)]
    pub maxima_rhs_evals: u64,
}

/// One method's share of a run's integration work.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct MethodReport {
    /// Accepted steps.
    pub steps_accepted: u64,
    /// Rejected step attempts.
    pub steps_rejected: u64,
    /// Right-hand-side evaluations (including the Jacobian's differences).
    pub rhs_evals: u64,
    /// Jacobian (`W`) evaluations.
    pub jacobian_evals: u64,
    /// Factorisations of `σ I − W`.
    pub factorizations: u64,
    /// Linear solves.
    pub linear_solves: u64,
    /// Steps the stability guard rejected (DOPRI5).
    pub stability_limited: u64,
    /// Simulated time this method integrated, s.
    pub simulated_time_s: f64,
}

impl MethodReport {
    /// The report of `stats` over `simulated_time_s` seconds.
    pub fn from_stats(stats: &crate::integrator::Stats, simulated_time_s: f64) -> Self {
        Self {
            steps_accepted: stats.accepted,
            steps_rejected: stats.rejected,
            rhs_evals: stats.rhs_evals,
            jacobian_evals: stats.jacobian_evals,
            factorizations: stats.factorizations,
            linear_solves: stats.linear_solves,
            stability_limited: stats.stability_limited,
            simulated_time_s,
        }
    }
}

/// Where the snatch tracking is (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub(crate) enum SnatchPhase {
    /// The line is not fully out yet.
    #[default]
    Deploying,
    /// Window open, the distance still growing: the first snatch is found by
    /// the integrator's `Snatch` event (`event`), a re-snatch by the sign of
    /// the distance rate at the points.
    Stretching { event: bool },
    /// Window open after the distance maximum; `closing`: a point with the
    /// distance shrinking has been seen.
    Recoiling { closing: bool },
    /// The transient is over; a slack line arms a re-snatch.
    Settled,
    /// The line went slack after a transient; the first taut point opens
    /// the next window.
    Slack,
    /// An end body is down or the line is cut: no more snatches.
    Over,
}

/// The load of one snatch, reported when its window closes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub(crate) struct SnatchLoad {
    /// Which snatch (1 = the first).
    pub number: usize,
    /// The snatch (distance maximum) time, s.
    pub snatch_time_s: f64,
    /// The largest tension of its window, N.
    pub load_n: f64,
    /// When it occurred, s.
    pub load_time_s: f64,
    /// The element that carried it (0 = at the lead).
    pub element: usize,
}

impl SnatchLoad {
    /// The detail of the `snatch-load` event.
    pub fn detail(&self) -> String {
        format!(
            "{:.1} N at {:.6} s in element {} (snatch {} at {:.6} s)",
            self.load_n, self.load_time_s, self.element, self.number, self.snatch_time_s
        )
    }
}

/// The snatch windows of a run (see the module documentation).
#[derive(Debug, Clone, Serialize, Deserialize, Default)]
pub(crate) struct SnatchTracker {
    pub phase: SnatchPhase,
    /// Largest tension of the open window: (N, s, element).
    peak: (f64, f64, usize),
    /// Time of the open window's snatch, s.
    snatch_time_s: f64,
    /// Time and distance rate (x_n − x_0)·(v_n − v_0) at the last point.
    last: Option<(f64, f64)>,
}

/// The largest tension (0 if none is positive) and its element.
pub(crate) fn max_element(tensions: &[f64]) -> (f64, usize) {
    let (mut tmax, mut imax) = (0.0, 0usize);
    for (i, &t) in tensions.iter().enumerate() {
        if t > tmax {
            tmax = t;
            imax = i;
        }
    }
    (tmax, imax)
}

/// Running extremes and times, updated by the driver.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Tracker {
    pub s: Summary,
    pub band: f64,
    pub lock_time: Option<f64>,
    pub last_outside_band: Option<f64>,
    pub window_open: bool,
    pub last_rel_speed: f64,
    pub snatch: SnatchTracker,
    /// Largest tension so far before the line is fully out, N (becomes
    /// `deployment_max_tension_n` at the lock).
    pub deploy_max: f64,
    /// Largest element tension (N) and follower acceleration (m/s²) at the
    /// last point observed: the search of the dense output for maxima
    /// between points starts from them.
    #[serde(default)]
    pub last_extremes: (f64, f64),
    /// Their rates of change over the last step (secants), N/s and m/s³.
    #[serde(default)]
    pub last_slopes: (f64, f64),
    /// Time of the last point observed, s.
    #[serde(default)]
    pub last_point_time: f64,
    /// Right-hand-side evaluations spent on that search.
    #[serde(default)]
    pub extremes_evals: u64,
    /// Largest absolute wrap around one edge at the last point, rad (to
    /// locate the entanglement time between points).
    #[serde(default)]
    pub wrap_last_rad: f64,
    /// Time and drag, ohmic and contact powers of the electrodynamic
    /// circuit at the last point observed (s, W, W, W).
    #[serde(default)]
    pub circuit_last: Option<[f64; 4]>,
}

impl Tracker {
    pub fn new(band: f64) -> Self {
        Tracker {
            s: Summary::default(),
            band,
            lock_time: None,
            last_outside_band: None,
            window_open: false,
            last_rel_speed: 0.0,
            snatch: SnatchTracker::default(),
            deploy_max: 0.0,
            wrap_last_rad: 0.0,
            circuit_last: None,
            last_extremes: (0.0, 0.0),
            last_slopes: (0.0, 0.0),
            last_point_time: 0.0,
            extremes_evals: 0,
        }
    }

    /// The running maximum of the tension that a point now could raise:
    /// the open snatch window's peak, else the deployment load before the
    /// lock, else the run's maximum, N.
    pub fn tension_reference(&self) -> f64 {
        match self.snatch.phase {
            SnatchPhase::Stretching { .. } | SnatchPhase::Recoiling { .. } => self.snatch.peak.0,
            _ if self.lock_time.is_none() => self.deploy_max,
            _ => self.s.max_tension_n,
        }
    }

    /// The running maximum of the follower's acceleration, m/s².
    pub fn accel_reference(&self) -> f64 {
        self.s.max_follower_accel_g * STANDARD_GRAVITY_M_S2
    }

    /// Records a point between two observed points (the dense output;
    /// [`Tracker::observe`] records its points' maxima through it too):
    /// it may raise the maxima (tension, its window's peak, the deployment
    /// load, the follower's acceleration) but does not move the snatch
    /// phases, which follow the observed points.
    pub fn observe_between(&mut self, t: f64, tensions: &[f64], follower_accel: f64) {
        let (tmax, imax) = max_element(tensions);
        if tmax > self.s.max_tension_n {
            self.s.max_tension_n = tmax;
            self.s.max_tension_time_s = t;
            self.s.max_tension_element = imax;
        }
        if self.lock_time.is_none() && tmax > self.deploy_max {
            self.deploy_max = tmax;
        }
        let sn = &mut self.snatch;
        if matches!(
            sn.phase,
            SnatchPhase::Stretching { .. } | SnatchPhase::Recoiling { .. }
        ) && tmax > sn.peak.0
        {
            sn.peak = (tmax, t, imax);
        }
        let g = follower_accel / STANDARD_GRAVITY_M_S2;
        if g > self.s.max_follower_accel_g {
            self.s.max_follower_accel_g = g;
        }
    }

    /// Records the state at an accepted point or sample.
    pub fn observe(
        &mut self,
        t: f64,
        tensions: &[f64],
        follower_accel: f64,
        line_out_rate: f64,
        rel_speed: f64,
    ) {
        let (tmax, imax) = max_element(tensions);
        let (t0, a0) = self.last_extremes;
        let dt = t - self.last_point_time;
        self.last_slopes = if dt > 0.0 {
            ((tmax - t0) / dt, (follower_accel - a0) / dt)
        } else {
            self.last_slopes
        };
        self.last_extremes = (tmax, follower_accel);
        self.last_point_time = t;
        self.observe_between(t, tensions, follower_accel);
        let sn = &mut self.snatch;
        match sn.phase {
            SnatchPhase::Settled if tmax == 0.0 => sn.phase = SnatchPhase::Slack,
            SnatchPhase::Slack if tmax > 0.0 => {
                sn.phase = SnatchPhase::Stretching { event: false };
                sn.peak = (tmax, t, imax);
            }
            _ => {}
        }
        if line_out_rate > self.s.max_line_out_rate_m_s {
            self.s.max_line_out_rate_m_s = line_out_rate;
        }
        if self.window_open {
            self.last_rel_speed = rel_speed;
            if rel_speed > self.band {
                self.last_outside_band = Some(t);
            }
        }
    }

    pub fn line_locked(&mut self, t: f64) {
        self.lock_time = Some(t);
        self.s.line_fully_out_time_s = Some(t);
        self.window_open = true;
        self.s.deployment_max_tension_n = Some(self.deploy_max);
        self.snatch.phase = SnatchPhase::Stretching { event: true };
        self.snatch.peak = (0.0, t, 0);
    }

    /// The snatch (a distance maximum) at `t`: the window's recoil begins.
    pub fn snatched(&mut self, t: f64) {
        self.s.snatches += 1;
        if self.s.snatch_time_s.is_none() {
            self.s.snatch_time_s = Some(t);
        }
        self.snatch.snatch_time_s = t;
        self.snatch.phase = SnatchPhase::Recoiling { closing: false };
    }

    /// The distance rate `rate` = (x_n − x_0)·(v_n − v_0) at a point `t`,
    /// before the point's tensions are observed; `over`: an end body is down
    /// or the line is cut. Returns the time of a re-snatch found between the
    /// last point and this one, and the load of a window that closed here.
    pub fn snatch_point(
        &mut self,
        t: f64,
        rate: f64,
        over: bool,
    ) -> (Option<f64>, Option<SnatchLoad>) {
        let last = self.snatch.last.replace((t, rate));
        let open = matches!(
            self.snatch.phase,
            SnatchPhase::Stretching { .. } | SnatchPhase::Recoiling { .. }
        );
        if over {
            let load = if open { self.close_snatch() } else { None };
            self.snatch.phase = SnatchPhase::Over;
            return (None, load);
        }
        match self.snatch.phase {
            SnatchPhase::Stretching { event: false } => match last {
                Some((t0, g0)) if g0 > 0.0 && rate <= 0.0 && t > t0 => {
                    let ts = t0 + (t - t0) * g0 / (g0 - rate);
                    self.snatched(ts);
                    self.snatch.phase = SnatchPhase::Recoiling {
                        closing: rate < 0.0,
                    };
                    (Some(ts), None)
                }
                _ => (None, None),
            },
            SnatchPhase::Recoiling { closing } => {
                if rate < 0.0 {
                    self.snatch.phase = SnatchPhase::Recoiling { closing: true };
                    (None, None)
                } else if closing {
                    (None, self.close_snatch())
                } else {
                    (None, None)
                }
            }
            _ => (None, None),
        }
    }

    /// Closes the open window: its load (none if it had no snatch).
    fn close_snatch(&mut self) -> Option<SnatchLoad> {
        let had_snatch = matches!(self.snatch.phase, SnatchPhase::Recoiling { .. });
        self.snatch.phase = SnatchPhase::Settled;
        if !had_snatch {
            return None;
        }
        let (load_n, load_time_s, element) = self.snatch.peak;
        let load = SnatchLoad {
            number: self.s.snatches,
            snatch_time_s: self.snatch.snatch_time_s,
            load_n,
            load_time_s,
            element,
        };
        if load.number == 1 {
            self.s.snatch_load_n = Some(load_n);
            self.s.snatch_load_time_s = Some(load_time_s);
            self.s.snatch_load_element = Some(element);
        }
        Some(load)
    }

    pub fn close_window(&mut self) {
        self.window_open = false;
    }

    pub fn finish(&mut self) {
        // A window still open at the end of the run closes there.
        if matches!(
            self.snatch.phase,
            SnatchPhase::Stretching { .. } | SnatchPhase::Recoiling { .. }
        ) {
            self.close_snatch();
        }
        self.s.time_to_steady_state_s = match self.lock_time {
            None => None,
            Some(lock) => {
                if self.last_rel_speed > self.band {
                    None
                } else {
                    Some(self.last_outside_band.unwrap_or(lock).max(lock))
                }
            }
        };
    }
}
