//! The cost function of the reel design (Frost 1999, eq. 25) with a
//! documented barrier in place of the scan's lost eq. 26.
//!
//! For each constrained quantity q with limit L (follower acceleration Tg,
//! time to steady state tss, line load Tt, |lead impact deviation| |d|) let
//! r = q / L. The cost is
//!
//! ```text
//! J = Σ_i C_i r_i + Σ_i B(r_i)
//!
//! B(r) = −μ ln(1 − r)                  for 0 ≤ r < 1   (μ = BARRIER_MU)
//!      = P + S (r − 1)                 for r ≥ 1       (P = OUTSIDE_PENALTY, S = OUTSIDE_SLOPE)
//! ```
//!
//! Inside the limits the barrier grows without bound as a quantity nears its
//! limit; outside it is a large penalty that still slopes down towards the
//! feasible region, so a simplex started at an infeasible design can walk
//! back in. Each term is normalised by its limit, so the weights C_i are
//! dimensionless (default 1 each). A metric that is missing — the system
//! never reaches steady state, the lead never lands — counts as infeasible
//! with r = [`MISSING_RATIO`]; a run that fails costs [`FAILED_COST`].

use argmin::core::{CostFunction, Error};
use tether_core::{Summary, SystemConfig};

use super::{Law, Limits};
use crate::control::Control;
use crate::sweep::run_config_transient_controlled;

/// μ of the log barrier.
pub const BARRIER_MU: f64 = 0.1;
/// Penalty at a limit, for a quantity on or beyond it.
pub const OUTSIDE_PENALTY: f64 = 1.0e3;
/// Slope of the penalty beyond a limit, per unit of q/L.
pub const OUTSIDE_SLOPE: f64 = 1.0e4;
/// The ratio q/L used for a metric that did not occur.
pub const MISSING_RATIO: f64 = 2.0;
/// The cost of a run that failed.
pub const FAILED_COST: f64 = 1.0e6;

/// The barrier B(r) of the module documentation (`None`: missing metric).
///
/// ```
/// use tether_app::optimize::cost::barrier;
/// assert_eq!(barrier(Some(0.0)), 0.0);
/// assert!(barrier(Some(0.999)) > barrier(Some(0.9)));
/// assert!(barrier(Some(1.0)) >= 1e3);
/// assert!(barrier(Some(1.5)) > barrier(Some(1.1)));
/// assert!(barrier(None) > barrier(Some(1.5)));
/// ```
pub fn barrier(r: Option<f64>) -> f64 {
    let r = match r {
        Some(r) if r.is_finite() => r.max(0.0),
        _ => MISSING_RATIO,
    };
    if r < 1.0 {
        -BARRIER_MU * (1.0 - r).ln()
    } else {
        OUTSIDE_PENALTY + OUTSIDE_SLOPE * (r - 1.0)
    }
}

/// The four constrained quantities of a run, SI (`None`: did not occur).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Quantities {
    /// Largest follower acceleration, g.
    pub accel_g: Option<f64>,
    /// Time to steady state, s.
    pub tss_s: Option<f64>,
    /// The transient line load Tt, N: the larger of the deployment and
    /// snatch loads ([`crate::sweep::transient_max_tension`]).
    pub tension_n: Option<f64>,
    /// Lead impact-point deviation, m (signed; the cost uses |d|).
    pub deviation_m: Option<f64>,
}

impl Quantities {
    /// The quantities of a run with transient line load `tension_n`; `d` is
    /// measured from `deviation_offset_m` (the deviation of the reference
    /// run, 0 for the untethered lead).
    pub fn of(s: &Summary, tension_n: f64, deviation_offset_m: Option<f64>) -> Quantities {
        Quantities {
            accel_g: Some(s.max_follower_accel_g),
            tss_s: s.time_to_steady_state_s,
            tension_n: Some(tension_n),
            deviation_m: match (s.lead_impact_deviation_m, deviation_offset_m) {
                (Some(d), Some(o)) => Some(d - o),
                _ => None,
            },
        }
    }

    /// q / L for each quantity, in the order Tg, tss, Tt, |d|.
    pub fn ratios(&self, l: &Limits) -> [Option<f64>; 4] {
        [
            self.accel_g.map(|q| q / l.max_accel_g),
            self.tss_s.map(|q| q / l.max_tss_s),
            self.tension_n.map(|q| q / l.max_tension_n),
            self.deviation_m.map(|q| q.abs() / l.max_abs_deviation_m),
        ]
    }

    /// Whether every quantity occurred and is below its limit.
    pub fn feasible(&self, l: &Limits) -> bool {
        self.ratios(l)
            .iter()
            .all(|r| matches!(r, Some(r) if *r < 1.0))
    }
}

/// J for the quantities `q` (module documentation).
pub fn cost_of(q: &Quantities, limits: &Limits, weights: &[f64; 4]) -> f64 {
    q.ratios(limits)
        .iter()
        .zip(weights)
        .map(|(r, c)| {
            let objective = r
                .filter(|r| r.is_finite())
                .map_or(MISSING_RATIO, |r| r.max(0.0));
            c * objective + barrier(*r)
        })
        .sum()
}

/// The optimiser's parameters: `u` with R1 = scale₁ u₁², R2 = scale₂ u₂²
/// (so R1, R2 ≥ 0 wherever the simplex goes).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// The SI values of R1 and R2 at u = (1, 1).
    pub scale: [f64; 2],
}

impl Transform {
    /// For a law, scaled by the thesis' optimum at the nominal point (in
    /// SI): line-out R1 = 0.2511 lbf/ft, R2 = 314.83 ft; line-out-rate
    /// R1 = 1697.26 lbf/(ft/s)², R2 = 42.62 ft/s.
    pub fn for_law(law: Law) -> Transform {
        Transform {
            scale: law.thesis_optimum_si(),
        }
    }

    /// (R1, R2), SI, of a point u.
    pub fn params(&self, u: &[f64]) -> (f64, f64) {
        (self.scale[0] * u[0] * u[0], self.scale[1] * u[1] * u[1])
    }

    /// The point u of (R1, R2), SI (both ≥ 0).
    pub fn point(&self, r1: f64, r2: f64) -> Vec<f64> {
        vec![
            (r1.max(0.0) / self.scale[0]).sqrt(),
            (r2.max(0.0) / self.scale[1]).sqrt(),
        ]
    }
}

/// One evaluation of the reel cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// R1, SI.
    pub r1: f64,
    /// R2, SI.
    pub r2: f64,
    /// J.
    pub cost: f64,
    /// The run's summary (`None` when it failed).
    pub summary: Option<Summary>,
    /// The run's transient line load, N.
    pub transient_tension_n: Option<f64>,
}

/// The reel design cost J(R1, R2) of a base configuration, as an argmin
/// [`CostFunction`] over the transformed parameters u
/// ([`Transform`]). Every evaluation is kept, in order, for the history.
pub struct ReelCost {
    /// The configuration whose reel law is replaced.
    pub base: SystemConfig,
    /// The law.
    pub law: Law,
    /// Limits.
    pub limits: Limits,
    /// Weights C1..C4.
    pub weights: [f64; 4],
    /// Parameter transform.
    pub transform: Transform,
    /// The deviation of the reference run from which d is measured (the
    /// same system without reel resistance, or 0 for the untethered lead).
    pub deviation_offset_m: Option<f64>,
    /// Every evaluation so far.
    pub log: std::sync::Mutex<Vec<Evaluation>>,
}

impl ReelCost {
    /// Evaluates J at (R1, R2), SI, and logs it.
    pub fn evaluate(&self, r1: f64, r2: f64) -> Evaluation {
        self.evaluate_controlled(r1, r2, &Control::default())
    }

    /// As [`ReelCost::evaluate`], the run stopped by `ctl`'s stop flag
    /// (a stopped run costs as a failed one).
    pub fn evaluate_controlled(&self, r1: f64, r2: f64, ctl: &Control) -> Evaluation {
        let mut c = self.base.clone();
        c.reel.resistance = self.law.resistance(r1, r2);
        let (cost, summary, transient) = match run_config_transient_controlled(&c, ctl) {
            Ok((s, t)) => (
                cost_of(
                    &Quantities::of(&s, t, self.deviation_offset_m),
                    &self.limits,
                    &self.weights,
                ),
                Some(s),
                Some(t),
            ),
            Err(_) => (FAILED_COST, None, None),
        };
        let e = Evaluation {
            r1,
            r2,
            cost,
            summary,
            transient_tension_n: transient,
        };
        self.log
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .push(e.clone());
        e
    }
}

/// A [`ReelCost`] whose runs stop once a [`Control`]'s stop flag is set.
pub struct Controlled<'a> {
    /// The cost.
    pub cost: &'a ReelCost,
    /// Its stop flag.
    pub ctl: Control<'a>,
}

impl CostFunction for Controlled<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Self::Param) -> Result<f64, Error> {
        let (r1, r2) = self.cost.transform.params(u);
        Ok(self.cost.evaluate_controlled(r1, r2, &self.ctl).cost)
    }
}

impl CostFunction for ReelCost {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Self::Param) -> Result<f64, Error> {
        let (r1, r2) = self.transform.params(u);
        Ok(self.evaluate(r1, r2).cost)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn barrier_shape() {
        let mut last = -1.0;
        for r in [0.0, 0.5, 0.9, 0.99, 0.999999, 1.0, 1.01, 2.0] {
            let b = barrier(Some(r));
            assert!(b > last, "{r}: {b}");
            last = b;
        }
        assert_eq!(barrier(Some(-1.0)), 0.0);
        assert_eq!(barrier(Some(f64::NAN)), barrier(None));
    }

    #[test]
    fn costs() {
        let l = Limits::maximum(Law::LineOut);
        let q = Quantities {
            accel_g: Some(40.0),
            tss_s: Some(15.0),
            tension_n: Some(l.max_tension_n / 2.0),
            deviation_m: Some(-l.max_abs_deviation_m / 2.0),
        };
        assert!(q.feasible(&l));
        let j = cost_of(&q, &l, &[1.0; 4]);
        assert!(
            (j - (2.0 + 4.0 * (-BARRIER_MU * 0.5f64.ln()))).abs() < 1e-12,
            "{j}"
        );
        let never = Quantities { tss_s: None, ..q };
        assert!(!never.feasible(&l));
        assert!(cost_of(&never, &l, &[1.0; 4]) > OUTSIDE_PENALTY);
    }

    #[test]
    fn transform_round_trip() {
        let t = Transform::for_law(Law::LineOutRate);
        let (r1, r2) = t.params(&[1.0, 1.0]);
        assert_eq!((r1, r2), (t.scale[0], t.scale[1]));
        let u = t.point(2.0 * r1, 0.5 * r2);
        let (a, b) = t.params(&u);
        assert!((a - 2.0 * r1).abs() < 1e-9 * r1 && (b - 0.5 * r2).abs() < 1e-9 * r2);
        assert_eq!(t.params(&[-1.0, -2.0]), t.params(&[1.0, 2.0]));
    }
}
