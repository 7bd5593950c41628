//! The summary of a run: every metric in SI units, `None` where the thing
//! measured did not happen (the line never fully out, no impact, …).
//!
//! Extremes (maximum tension, acceleration, line-out rate) are taken at every
//! accepted integration step (and the event points), not at output samples,
//! so the summary does not depend on the output rate.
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
    /// Largest tension at or after the line is fully out (the snatch load), N.
    pub snatch_load_n: Option<f64>,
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
    /// Range of the same lead body dropped without a tether, m (None if it does
    /// not reach the ground within the end time).
    pub untethered_lead_range_m: Option<f64>,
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
}

/// What the integrator did (`integrator` in `summary.json`): the method
/// chosen (`simulation.integrator`), how often automatic switching changed
/// method, and each method's work. The totals are the summary's
/// `steps_accepted`, `steps_rejected` and `rhs_evals`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct IntegratorReport {
    /// `"auto"`, `"dopri5"` or `"rosenbrock"`.
    pub method: String,
    /// Switches between the methods (automatic switching only).
    pub switches: u64,
    /// Dormand–Prince 5(4)'s share.
    pub dopri5: MethodReport,
    /// The Rosenbrock-W method's (ROS34PW2) share.
    pub rosenbrock: MethodReport,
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

/// Running extremes and times, updated by the driver.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct Tracker {
    pub s: Summary,
    pub band: f64,
    pub lock_time: Option<f64>,
    pub last_outside_band: Option<f64>,
    pub window_open: bool,
    pub last_rel_speed: f64,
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
        let (mut tmax, mut imax) = (0.0, 0usize);
        for (i, &t) in tensions.iter().enumerate() {
            if t > tmax {
                tmax = t;
                imax = i;
            }
        }
        if tmax > self.s.max_tension_n {
            self.s.max_tension_n = tmax;
            self.s.max_tension_time_s = t;
            self.s.max_tension_element = imax;
        }
        if self.lock_time.is_some() {
            let snatch = self.s.snatch_load_n.get_or_insert(0.0);
            if tmax > *snatch {
                *snatch = tmax;
            }
        }
        let g = follower_accel / STANDARD_GRAVITY_M_S2;
        if g > self.s.max_follower_accel_g {
            self.s.max_follower_accel_g = g;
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
        self.s.snatch_load_n.get_or_insert(0.0);
    }

    pub fn close_window(&mut self) {
        self.window_open = false;
    }

    pub fn finish(&mut self) {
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
