//! Design of the reel resistance (Frost 1999, §2.3): choose R1, R2 of a
//! resistance law to minimise J = C1·Tg + C2·tss + C3·Tt + C4·|d| + barrier
//! terms ([`cost`]) with argmin's Nelder–Mead simplex, from several starts
//! in parallel.
//!
//! **Parameters stay ≥ 0**: the simplex moves in u with R1 = S1·u1²,
//! R2 = S2·u2² ([`cost::Transform`]); S is the thesis' optimum for the law,
//! so u = (1, 1) is the thesis' design and the first start. Further starts
//! are the Halton points (bases 2, 3) mapped to u ∈ [0.3, 1.8]².
//!
//! **The line load Tt** is the transient load: the larger of the deployment
//! load and the snatch load ([`crate::sweep::transient_max_tension`]), i.e.
//! the loads the reel is meant to limit. The steady tow
//! that follows grows as the pair falls into denser air (to about 1270 lbf
//! near the ground at the nominal point with this project's drag curve) and
//! no reel law changes it.
//!
//! **The deviation d** is, by default, the shift of the lead's impact point
//! caused by the reel design: the deviation from the untethered lead minus
//! that of the same system without reel resistance
//! ([`DeviationReference::NoResistance`]). Towing the follower alone costs
//! the nominal lead about 1200 ft of range in this model — beyond the ±1000
//! ft allowable whatever the reel does — so measuring d from the untethered
//! lead ([`DeviationReference::Untethered`]) leaves no feasible design at
//! the nominal point.
//!
//! The wrapper [`nelder_mead`] works on any argmin [`CostFunction`] over
//! `Vec<f64>` (e.g. [`FnCost`] around a closure) and records every
//! evaluation.

pub mod cost;
pub mod limits;

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

use argmin::core::observers::{Observe, ObserverMode};
use argmin::core::{CostFunction, Error, Executor, State, KV};
use argmin::solver::neldermead::NelderMead;
use tether_core::reel::ResistanceLaw;
use tether_core::units::{FOOT_M, POUND_FORCE_N};
use tether_core::{Summary, SystemConfig};

pub use cost::{Quantities, ReelCost, Transform};
pub use limits::{
    limits_from_arg, limits_from_file, limits_named, Limits, LimitsError, LIMIT_SETS,
};

use serde_json::json;

use crate::control::{Control, STOPPED};
use crate::error::AppError;
use crate::scenario::{Scenario, Units};
use crate::sweep::{run_config_controlled, run_indexed};

/// A reel resistance law with two parameters (eqs. 23–24).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Law {
    /// F = R1 (s − R2) for s ≥ R2: R1 in N/m (lbf/ft), R2 in m (ft).
    LineOut,
    /// F = R1 (s' − R2)² for s' ≥ R2: R1 in N/(m/s)² (lbf/(ft/s)²), R2 in
    /// m/s (ft/s).
    LineOutRate,
}

impl Law {
    /// `line-out` or `line-out-rate`.
    pub fn name(self) -> &'static str {
        match self {
            Law::LineOut => "line-out",
            Law::LineOutRate => "line-out-rate",
        }
    }

    /// The engine's law with R1, R2 in SI.
    pub fn resistance(self, r1: f64, r2: f64) -> ResistanceLaw {
        match self {
            Law::LineOut => ResistanceLaw::LineOut {
                gain_n_per_m: r1,
                threshold_m: r2,
            },
            Law::LineOutRate => ResistanceLaw::LineOutRate {
                gain_n_s2_per_m2: r1,
                threshold_m_s: r2,
            },
        }
    }

    /// The law and (R1, R2), SI, of an engine law of this kind.
    pub fn of(law: &ResistanceLaw) -> Option<(Law, f64, f64)> {
        match *law {
            ResistanceLaw::LineOut {
                gain_n_per_m,
                threshold_m,
            } => Some((Law::LineOut, gain_n_per_m, threshold_m)),
            ResistanceLaw::LineOutRate {
                gain_n_s2_per_m2,
                threshold_m_s,
            } => Some((Law::LineOutRate, gain_n_s2_per_m2, threshold_m_s)),
            _ => None,
        }
    }

    /// The thesis' optimum at the nominal point, SI: line-out R1 = 0.2511
    /// lbf/ft, R2 = 314.83 ft; line-out-rate R1 = 1697.26 lbf/(ft/s)²,
    /// R2 = 42.62 ft/s.
    pub fn thesis_optimum_si(self) -> [f64; 2] {
        let f = self.factors_us();
        match self {
            Law::LineOut => [0.2511 * f[0], 314.83 * f[1]],
            Law::LineOutRate => [1697.26 * f[0], 42.62 * f[1]],
        }
    }

    /// SI per US customary unit of R1 and R2.
    fn factors_us(self) -> [f64; 2] {
        match self {
            Law::LineOut => [POUND_FORCE_N / FOOT_M, FOOT_M],
            Law::LineOutRate => [POUND_FORCE_N / (FOOT_M * FOOT_M), FOOT_M],
        }
    }

    /// (R1, R2) converted from SI to `units`.
    pub fn to_units(self, r1: f64, r2: f64, units: Units) -> (f64, f64) {
        match units {
            Units::Si => (r1, r2),
            Units::Us => {
                let f = self.factors_us();
                (r1 / f[0], r2 / f[1])
            }
        }
    }

    /// The unit symbols of R1 and R2 in `units`.
    pub fn units(self, units: Units) -> (&'static str, &'static str) {
        match (self, units) {
            (Law::LineOut, Units::Si) => ("N/m", "m"),
            (Law::LineOut, Units::Us) => ("lbf/ft", "ft"),
            (Law::LineOutRate, Units::Si) => ("N/(m/s)^2", "m/s"),
            (Law::LineOutRate, Units::Us) => ("lbf/(ft/s)^2", "ft/s"),
        }
    }
}

impl fmt::Display for Law {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Law {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "line-out" => Ok(Law::LineOut),
            "line-out-rate" => Ok(Law::LineOutRate),
            other => Err(format!(
                "unknown law '{other}': expected line-out or line-out-rate"
            )),
        }
    }
}

/// Why an optimisation could not run.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    /// The reference run without reel resistance failed.
    #[error("the reference run without reel resistance failed: {0}")]
    Reference(String),
    /// Bad settings (no starts, a wrong simplex).
    #[error("{0}")]
    Settings(String),
    /// argmin reported an error.
    #[error("Nelder-Mead failed: {0}")]
    Solver(String),
    /// The stop flag of the [`Control`] was set
    /// ([`optimize_config_controlled`]).
    #[error("the optimisation was stopped")]
    Stopped,
}

/// Settings of the simplex.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NelderMeadOptions {
    /// Most iterations (default 60).
    pub max_iters: u64,
    /// Stop when the standard deviation of the cost over the simplex's
    /// vertices is below this (default 1e-4).
    pub sd_tolerance: f64,
}

impl Default for NelderMeadOptions {
    fn default() -> Self {
        NelderMeadOptions {
            max_iters: 60,
            sd_tolerance: 1e-4,
        }
    }
}

/// One cost evaluation of a Nelder–Mead run.
#[derive(Debug, Clone, PartialEq)]
pub struct NmEvaluation {
    /// The iteration it belongs to (0: the initial simplex).
    pub iteration: u64,
    /// The point.
    pub param: Vec<f64>,
    /// Its cost.
    pub cost: f64,
    /// The lowest cost so far.
    pub best_cost: f64,
}

/// The result of [`nelder_mead`].
#[derive(Debug, Clone, PartialEq)]
pub struct NmOutcome {
    /// The best point found.
    pub param: Vec<f64>,
    /// Its cost.
    pub cost: f64,
    /// Iterations done.
    pub iterations: u64,
    /// Every evaluation, in order.
    pub evaluations: Vec<NmEvaluation>,
    /// Why it stopped.
    pub termination: String,
}

/// A cost function from a closure.
pub struct FnCost<F>(pub F);

impl<F: Fn(&[f64]) -> f64> CostFunction for FnCost<F> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Self::Param) -> Result<f64, Error> {
        Ok((self.0)(p))
    }
}

type EvalLog = Arc<Mutex<Vec<(Vec<f64>, f64)>>>;

/// Logs every evaluation of the wrapped cost, reports finished iterations
/// (counted by [`IterMarks`]) to `on_iters` and stops the solver once
/// `ctl`'s stop flag is set.
struct Logged<'a, C> {
    inner: &'a C,
    log: EvalLog,
    marks: Arc<Mutex<Vec<usize>>>,
    reported: AtomicUsize,
    ctl: Control<'a>,
    on_iters: &'a (dyn Fn(usize) + Sync),
}

impl<C> Logged<'_, C> {
    /// Reports the iterations finished since the last report.
    fn report(&self) {
        let done = self.marks.lock().map(|m| m.len()).unwrap_or(0);
        let before = self.reported.swap(done, Ordering::Relaxed);
        if done > before {
            (self.on_iters)(done - before);
        }
    }
}

impl<C: CostFunction<Param = Vec<f64>, Output = f64>> CostFunction for Logged<'_, C> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, p: &Vec<f64>) -> Result<f64, Error> {
        self.report();
        if self.ctl.stopped() {
            return Err(Error::msg(STOPPED));
        }
        let c = self.inner.cost(p)?;
        if self.ctl.stopped() {
            return Err(Error::msg(STOPPED));
        }
        // NaN would break the simplex ordering: treat it as very bad.
        let c = if c.is_nan() { f64::MAX } else { c };
        self.log
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push((p.clone(), c));
        Ok(c)
    }
}

/// Records after each iteration how many evaluations had been made.
struct IterMarks {
    log: EvalLog,
    marks: Arc<Mutex<Vec<usize>>>,
}

impl<I: State> Observe<I> for IterMarks {
    fn observe_iter(&mut self, _state: &I, _kv: &KV) -> Result<(), Error> {
        let n = self.log.lock().map(|l| l.len()).unwrap_or(0);
        self.marks.lock().unwrap_or_else(|e| e.into_inner()).push(n);
        Ok(())
    }
}

/// The initial simplex around `x0`: `x0` and `x0 + step·e_i` for each axis.
pub fn initial_simplex(x0: &[f64], step: f64) -> Vec<Vec<f64>> {
    let mut s = vec![x0.to_vec()];
    for i in 0..x0.len() {
        let mut v = x0.to_vec();
        v[i] += step;
        s.push(v);
    }
    s
}

/// Minimises `cost` with argmin's Nelder–Mead from `simplex` (n + 1
/// points of dimension n), recording every evaluation.
///
/// ```
/// use tether_app::optimize::{initial_simplex, nelder_mead, FnCost, NelderMeadOptions};
/// let bowl = FnCost(|x: &[f64]| (x[0] - 1.0).powi(2) + 4.0 * (x[1] + 0.5).powi(2));
/// let opts = NelderMeadOptions { max_iters: 200, sd_tolerance: 1e-12 };
/// let r = nelder_mead(&bowl, initial_simplex(&[3.0, 2.0], 0.5), &opts).unwrap();
/// assert!((r.param[0] - 1.0).abs() < 1e-4 && (r.param[1] + 0.5).abs() < 1e-4);
/// assert_eq!(r.evaluations[0].iteration, 0);
/// ```
pub fn nelder_mead<C>(
    cost: &C,
    simplex: Vec<Vec<f64>>,
    opts: &NelderMeadOptions,
) -> Result<NmOutcome, OptimizeError>
where
    C: CostFunction<Param = Vec<f64>, Output = f64>,
{
    nelder_mead_controlled(cost, simplex, opts, &Control::default(), &|_| {})
}

/// As [`nelder_mead`], calling `on_iters(k)` as `k` more iterations have
/// finished (the iterations a run stopped at its tolerance did not need are
/// not reported) and stopping with [`OptimizeError::Stopped`] once `ctl`'s
/// stop flag is set.
pub fn nelder_mead_controlled<C>(
    cost: &C,
    simplex: Vec<Vec<f64>>,
    opts: &NelderMeadOptions,
    ctl: &Control,
    on_iters: &(dyn Fn(usize) + Sync),
) -> Result<NmOutcome, OptimizeError>
where
    C: CostFunction<Param = Vec<f64>, Output = f64>,
{
    let dim = simplex.first().map_or(0, |p| p.len());
    if dim == 0 || simplex.len() != dim + 1 || simplex.iter().any(|p| p.len() != dim) {
        return Err(OptimizeError::Settings(format!(
            "a simplex of dimension n needs n + 1 points of n coordinates (got {} points)",
            simplex.len()
        )));
    }
    let log: EvalLog = Arc::default();
    let marks: Arc<Mutex<Vec<usize>>> = Arc::default();
    let problem = Logged {
        inner: cost,
        log: log.clone(),
        marks: marks.clone(),
        reported: AtomicUsize::new(0),
        ctl: *ctl,
        on_iters,
    };
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(opts.sd_tolerance)
        .map_err(|e| OptimizeError::Settings(e.to_string()))?;
    let observer = IterMarks {
        log: log.clone(),
        marks: marks.clone(),
    };
    let res = Executor::new(problem, solver)
        .configure(|s| s.max_iters(opts.max_iters))
        .add_observer(observer, ObserverMode::Always)
        .run()
        .map_err(|e| {
            if ctl.stopped() {
                OptimizeError::Stopped
            } else {
                OptimizeError::Solver(e.to_string())
            }
        })?;
    let state = res.state();
    let marks = marks.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let evals = log.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let mut best = f64::INFINITY;
    let mut out = Vec::with_capacity(evals.len());
    for (k, (p, c)) in evals.into_iter().enumerate() {
        // The first n + 1 evaluations are the initial simplex's; mark i is
        // the count after iteration i + 1.
        let iteration = if k < dim + 1 {
            0
        } else {
            1 + marks.iter().filter(|&&m| m <= k).count() as u64
        };
        best = best.min(c);
        out.push(NmEvaluation {
            iteration,
            param: p,
            cost: c,
            best_cost: best,
        });
    }
    let (param, cost) = match state.get_best_param() {
        Some(p) => (p.clone(), state.get_best_cost()),
        None => {
            let b = out
                .iter()
                .min_by(|a, b| a.cost.total_cmp(&b.cost))
                .ok_or_else(|| OptimizeError::Solver("no evaluation".into()))?;
            (b.param.clone(), b.cost)
        }
    };
    Ok(NmOutcome {
        param,
        cost,
        iterations: state.get_iter(),
        evaluations: out,
        termination: state.get_termination_status().to_string(),
    })
}

/// Where the lead's impact deviation d is measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum DeviationReference {
    /// The same system without reel resistance (the default): d is the
    /// impact-point shift the reel design causes.
    #[default]
    NoResistance,
    /// The untethered lead (the summary's `lead_impact_deviation_m`).
    Untethered,
}

/// Settings of [`optimize_config`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OptimizeOptions {
    /// The simplex.
    pub nelder_mead: NelderMeadOptions,
    /// Where d is measured from.
    pub deviation: DeviationReference,
    /// The integration tolerance of the search runs (rtol = atol,
    /// dimensionless / SI state units), `None` (the default): the
    /// scenario's own. With `Some(tol)` every run of the simplex (and the
    /// reference run d is measured from) uses `rtol = max(rtol, tol)` and
    /// `atol = max(atol, tol)`, and the best point found is run once more
    /// (with its reference) at the scenario's own tolerances: the reported
    /// J, quantities and summary are those of that run, the history the
    /// search's. See [`default_search_tolerance`].
    pub search_tolerance: Option<f64>,
}

/// The search tolerance `tether optimize` uses by default: ten times the
/// scenario's larger tolerance, at most 1e-5 — `None` (search at the
/// scenario's own tolerances) when that is not looser than them. At the
/// default 1e-6 the search runs at 1e-5, where the nominal drop's user
/// metrics (snatch load, follower acceleration, transient line load, the
/// impact deviation) stay within a tenth of the issue-20 targets (1 % /
/// 1 ms / 1 m; docs/benchmarks.md, "Tolerances mean the same thing") and
/// a 100-bead run costs about half (docs/benchmarks.md, "`tether
/// optimize` at 100 beads").
///
/// ```
/// use tether_app::optimize::default_search_tolerance;
/// assert_eq!(default_search_tolerance(1e-6, 1e-6), Some(1e-5));
/// assert_eq!(default_search_tolerance(1e-8, 1e-9), Some(1e-7));
/// assert_eq!(default_search_tolerance(1e-5, 1e-6), None);
/// ```
pub fn default_search_tolerance(rtol: f64, atol: f64) -> Option<f64> {
    let own = rtol.max(atol);
    // Ten times, rounded to 12 significant digits (10 × 1e-6 is
    // 9.999999999999999e-6 in binary).
    let tol = format!("{:.11e}", 10.0 * own)
        .parse::<f64>()
        .unwrap_or(10.0 * own)
        .min(1e-5);
    (tol > own).then_some(tol)
}

/// `base` with its tolerances loosened to at least `tol` (unchanged for
/// `None`).
fn with_search_tolerance(base: &SystemConfig, tol: Option<f64>) -> SystemConfig {
    let mut c = base.clone();
    if let Some(tol) = tol {
        c.solver.rtol = c.solver.rtol.max(tol);
        c.solver.atol = c.solver.atol.max(tol);
    }
    c
}

/// One evaluation in the history, R1 and R2 in SI.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HistoryRow {
    /// Which start.
    pub start: usize,
    /// Nelder–Mead iteration (0: the initial simplex).
    pub iteration: u64,
    /// R1, SI.
    pub r1: f64,
    /// R2, SI.
    pub r2: f64,
    /// J at this point.
    pub cost: f64,
    /// Lowest J of this start so far.
    pub best_cost: f64,
}

/// The outcome of one start.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct StartResult {
    /// Index of the start.
    pub start: usize,
    /// Where it started, (R1, R2) SI.
    pub initial: (f64, f64),
    /// Where it ended, R1 SI.
    pub r1: f64,
    /// Where it ended, R2 SI.
    pub r2: f64,
    /// J there.
    pub cost: f64,
    /// Iterations.
    pub iterations: u64,
    /// Cost evaluations (simulation runs).
    pub evaluations: usize,
    /// Why it stopped.
    pub termination: String,
}

/// The optimum over all starts.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimizeResult {
    /// The law.
    pub law: Law,
    /// Optimal R1, SI.
    pub r1: f64,
    /// Optimal R2, SI.
    pub r2: f64,
    /// J at the optimum.
    pub cost: f64,
    /// The run at the optimum.
    pub summary: Summary,
    /// Its constrained quantities (d as used in the cost).
    pub quantities: Quantities,
    /// The limits used.
    pub limits: Limits,
    /// The weights used.
    pub weights: [f64; 4],
    /// Every evaluation of every start.
    pub history: Vec<HistoryRow>,
    /// Each start's outcome, in start order.
    pub starts: Vec<StartResult>,
    /// The reference deviation subtracted from d, m.
    pub deviation_offset_m: Option<f64>,
    /// The tolerance the search ran at (`None`: the scenario's own); the
    /// reported J, quantities and summary are at the scenario's own
    /// ([`OptimizeOptions::search_tolerance`]).
    pub search_tolerance: Option<f64>,
}

impl OptimizeResult {
    /// Whether every quantity is within its limit at the optimum.
    pub fn feasible(&self) -> bool {
        self.quantities.feasible(&self.limits)
    }
}

/// The Halton number of `i` in base `b`.
fn halton(mut i: usize, b: usize) -> f64 {
    let (mut f, mut r) = (1.0, 0.0);
    while i > 0 {
        f /= b as f64;
        r += f * (i % b) as f64;
        i /= b;
    }
    r
}

/// The starting points u of the starts: (1, 1), then Halton points in
/// [0.3, 1.8]².
pub fn start_points(starts: usize) -> Vec<[f64; 2]> {
    (0..starts)
        .map(|k| {
            if k == 0 {
                [1.0, 1.0]
            } else {
                [0.3 + 1.5 * halton(k, 2), 0.3 + 1.5 * halton(k, 3)]
            }
        })
        .collect()
}

/// Optimises R1, R2 of `law` for the scenario (its engine configuration)
/// with the default options: `starts` starts run in parallel on `jobs`
/// threads; the result does not depend on `jobs`.
pub fn optimize(
    base: &Scenario,
    law: Law,
    limits: &Limits,
    weights: [f64; 4],
    starts: usize,
    jobs: Option<usize>,
) -> Result<OptimizeResult, OptimizeError> {
    optimize_config(
        base.config(),
        law,
        limits,
        weights,
        starts,
        jobs,
        &OptimizeOptions::default(),
    )
}

/// As [`optimize`], on an engine configuration, with options.
pub fn optimize_config(
    base: &SystemConfig,
    law: Law,
    limits: &Limits,
    weights: [f64; 4],
    starts: usize,
    jobs: Option<usize>,
    opts: &OptimizeOptions,
) -> Result<OptimizeResult, OptimizeError> {
    optimize_config_controlled(
        base,
        law,
        limits,
        weights,
        starts,
        jobs,
        opts,
        &Control::default(),
    )
}

/// As [`optimize_config`], with `ctl`: its progress callback gets
/// (iterations done, `starts` × `max_iters`) where one unit is one
/// Nelder–Mead iteration of one start (a start that meets its tolerance
/// early counts its remaining iterations as done, so the last report is
/// (total, total)); its stop flag stops every start (the runs in progress
/// after their current step) and gives [`OptimizeError::Stopped`].
#[allow(clippy::too_many_arguments)]
pub fn optimize_config_controlled(
    base: &SystemConfig,
    law: Law,
    limits: &Limits,
    weights: [f64; 4],
    starts: usize,
    jobs: Option<usize>,
    opts: &OptimizeOptions,
    ctl: &Control,
) -> Result<OptimizeResult, OptimizeError> {
    if starts == 0 {
        return Err(OptimizeError::Settings(
            "at least one start is needed".into(),
        ));
    }
    if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
        return Err(OptimizeError::Settings(format!(
            "weights must be finite and >= 0, got {weights:?}"
        )));
    }
    let offset_of = |c: &SystemConfig| -> Result<Option<f64>, OptimizeError> {
        match opts.deviation {
            DeviationReference::Untethered => Ok(Some(0.0)),
            DeviationReference::NoResistance => {
                let mut c = c.clone();
                c.reel.resistance = ResistanceLaw::None;
                let s = run_config_controlled(&c, ctl).map_err(|e| {
                    if ctl.stopped() {
                        OptimizeError::Stopped
                    } else {
                        OptimizeError::Reference(e)
                    }
                })?;
                Ok(s.lead_impact_deviation_m)
            }
        }
    };
    let search_base = with_search_tolerance(base, opts.search_tolerance);
    let search_tolerance = opts
        .search_tolerance
        .filter(|_| search_base.solver != base.solver);
    let offset = offset_of(&search_base)?;
    let transform = Transform::for_law(law);
    let points = start_points(starts);
    let per_start = usize::try_from(opts.nelder_mead.max_iters).unwrap_or(usize::MAX);
    let counter = ctl.counter(starts.saturating_mul(per_start));
    let outcomes = run_indexed(
        starts,
        jobs,
        |k| {
            let cost = ReelCost {
                base: search_base.clone(),
                law,
                limits: *limits,
                weights,
                transform,
                deviation_offset_m: offset,
                log: Mutex::new(Vec::new()),
            };
            let reported = AtomicUsize::new(0);
            let on_iters = |n: usize| {
                reported.fetch_add(n, Ordering::Relaxed);
                counter.add(n);
            };
            let controlled = cost::Controlled {
                cost: &cost,
                ctl: *ctl,
            };
            let nm = nelder_mead_controlled(
                &controlled,
                initial_simplex(&points[k], 0.25),
                &opts.nelder_mead,
                ctl,
                &on_iters,
            );
            // A start that finished early: its remaining iterations are done.
            if nm.is_ok() {
                counter.add(per_start.saturating_sub(reported.load(Ordering::Relaxed)));
            }
            let log = cost.log.into_inner().unwrap_or_else(|e| e.into_inner());
            nm.map(|o| (o, log))
        },
        |_, _| {},
    );
    let mut history = Vec::new();
    let mut results = Vec::new();
    let mut best: Option<(usize, cost::Evaluation)> = None;
    for (k, r) in outcomes.into_iter().enumerate() {
        let (o, log) = r?;
        for e in &o.evaluations {
            let (r1, r2) = transform.params(&e.param);
            history.push(HistoryRow {
                start: k,
                iteration: e.iteration,
                r1,
                r2,
                cost: e.cost,
                best_cost: e.best_cost,
            });
        }
        // The best evaluated point of this start (NM's best vertex is one).
        let b = log
            .iter()
            .filter(|e| e.summary.is_some())
            .min_by(|a, b| a.cost.total_cmp(&b.cost))
            .cloned();
        let (r1, r2) = transform.params(&o.param);
        results.push(StartResult {
            start: k,
            initial: transform.params(&points[k]),
            r1,
            r2,
            cost: o.cost,
            iterations: o.iterations,
            evaluations: o.evaluations.len(),
            termination: o.termination.clone(),
        });
        if let Some(b) = b {
            if best.as_ref().is_none_or(|(_, cur)| b.cost < cur.cost) {
                best = Some((k, b));
            }
        }
    }
    let (_, mut b) =
        best.ok_or_else(|| OptimizeError::Solver("every run of every start failed".into()))?;
    let mut offset = offset;
    if search_tolerance.is_some() {
        // The best point once more at the scenario's own tolerances: what
        // the user gets is not loosened by the search's.
        offset = offset_of(base)?;
        let own = ReelCost {
            base: base.clone(),
            law,
            limits: *limits,
            weights,
            transform,
            deviation_offset_m: offset,
            log: Mutex::new(Vec::new()),
        };
        let e = own.evaluate_controlled(b.r1, b.r2, ctl);
        if ctl.stopped() {
            return Err(OptimizeError::Stopped);
        }
        if e.summary.is_none() {
            return Err(OptimizeError::Solver(format!(
                "the best point (R1 = {}, R2 = {}, SI) failed at the scenario's own tolerances",
                b.r1, b.r2
            )));
        }
        b = e;
    }
    let summary = b.summary.clone().expect("filtered on a summary");
    let transient = b.transient_tension_n.unwrap_or(summary.max_tension_n);
    Ok(OptimizeResult {
        law,
        r1: b.r1,
        r2: b.r2,
        cost: b.cost,
        quantities: Quantities::of(&summary, transient, offset),
        summary,
        limits: *limits,
        weights,
        history,
        starts: results,
        deviation_offset_m: offset,
        search_tolerance,
    })
}

/// Checks the weights C1..C4 of Tg, tss, Tt, |d| (`--weights`, or the
/// Python `weights`): four finite numbers ≥ 0.
pub fn weights_of(w: &[f64]) -> Result<[f64; 4], AppError> {
    match w {
        [a, b, c, d] if w.iter().all(|x| x.is_finite() && *x >= 0.0) => Ok([*a, *b, *c, *d]),
        _ => Err(AppError::Settings(format!(
            "--weights needs four finite numbers >= 0 (C1,C2,C3,C4), got {w:?}"
        ))),
    }
}

/// The law for limits: the given one, else the scenario's, else
/// line-out-rate.
pub fn law_for_limits(given: Option<Law>, config: &SystemConfig) -> Law {
    given
        .or_else(|| Law::of(&config.reel.resistance).map(|(l, _, _)| l))
        .unwrap_or(Law::LineOutRate)
}

/// The `optimum.json` document of an optimum: R1, R2 in the scenario's
/// units and SI, the cost, limits, quantities, every start and the optimum
/// run's summary.
pub fn optimum_document(
    r: &OptimizeResult,
    units: Units,
    scenario_name: &str,
) -> serde_json::Value {
    let (r1, r2) = r.law.to_units(r.r1, r.r2, units);
    let (u1, u2) = r.law.units(units);
    json!({
        "scenario_name": scenario_name,
        "law": r.law,
        "units": units.as_str(),
        "r1": r1, "r1_unit": u1, "r2": r2, "r2_unit": u2,
        "r1_si": r.r1, "r2_si": r.r2,
        "cost": r.cost,
        "feasible": r.feasible(),
        "weights": r.weights,
        "limits_si": r.limits,
        "quantities_si": r.quantities,
        "deviation_offset_m": r.deviation_offset_m,
        "search_tolerance": r.search_tolerance,
        "starts": r.starts,
        "summary": r.summary,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn laws() {
        assert_eq!("line-out".parse::<Law>().unwrap(), Law::LineOut);
        assert!("rate".parse::<Law>().is_err());
        let [r1, r2] = Law::LineOutRate.thesis_optimum_si();
        let (a, b) = Law::LineOutRate.to_units(r1, r2, Units::Us);
        assert!((a - 1697.26).abs() < 1e-9 && (b - 42.62).abs() < 1e-12);
        assert_eq!(
            Law::of(&Law::LineOut.resistance(1.0, 2.0)),
            Some((Law::LineOut, 1.0, 2.0))
        );
    }

    #[test]
    fn search_at_a_looser_tolerance_reports_the_own_tolerance_run() {
        let mut base = SystemConfig::frost1999_nominal();
        base.tether.beads = 4;
        let opts = |search| OptimizeOptions {
            nelder_mead: NelderMeadOptions {
                max_iters: 2,
                sd_tolerance: 1e-12,
            },
            search_tolerance: search,
            ..Default::default()
        };
        let limits = Limits::maximum(Law::LineOut);
        let w = [1.0; 4];
        let ctl = Control::default();
        let r = optimize_config_controlled(
            &base,
            Law::LineOut,
            &limits,
            w,
            1,
            Some(1),
            &opts(Some(1e-4)),
            &ctl,
        )
        .unwrap();
        assert_eq!(r.search_tolerance, Some(1e-4));
        // The reported optimum is the run at the scenario's tolerances.
        let mut c = base.clone();
        c.reel.resistance = Law::LineOut.resistance(r.r1, r.r2);
        let own = run_config_controlled(&c, &ctl).unwrap();
        assert_eq!(own.steps_accepted, r.summary.steps_accepted);
        assert_eq!(own.max_tension_n, r.summary.max_tension_n);
        let mut reference = base.clone();
        reference.reel.resistance = ResistanceLaw::None;
        let reference = run_config_controlled(&reference, &ctl).unwrap();
        assert_eq!(r.deviation_offset_m, reference.lead_impact_deviation_m);
        // ... and differs from the search's own run of that point.
        let searched = with_search_tolerance(&c, Some(1e-4));
        assert_eq!(searched.solver.rtol, 1e-4);
        let s = run_config_controlled(&searched, &ctl).unwrap();
        assert_ne!(s.steps_accepted, own.steps_accepted);
        // Searching at the scenario's own tolerance is the old behaviour.
        let same = optimize_config_controlled(
            &base,
            Law::LineOut,
            &limits,
            w,
            1,
            Some(1),
            &opts(None),
            &ctl,
        )
        .unwrap();
        assert_eq!(same.search_tolerance, None);
    }

    #[test]
    fn starts_are_distinct_and_positive() {
        let p = start_points(5);
        assert_eq!(p[0], [1.0, 1.0]);
        for (i, a) in p.iter().enumerate() {
            assert!(a[0] > 0.0 && a[1] > 0.0);
            for b in &p[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }

    #[test]
    fn bowl_with_barrier() {
        // min (x-2)^2 + (y-1)^2 subject to x <= 1.5 via the cost barrier.
        let f = FnCost(|x: &[f64]| {
            let r = x[0] / 1.5;
            (x[0] - 2.0).powi(2) + (x[1] - 1.0).powi(2) + 1e-3 * cost::barrier(Some(r))
        });
        let opts = NelderMeadOptions {
            max_iters: 400,
            sd_tolerance: 1e-14,
        };
        let r = nelder_mead(&f, initial_simplex(&[0.2, 0.2], 0.3), &opts).unwrap();
        assert!((r.param[0] - 1.5).abs() < 2e-3, "{:?}", r.param);
        assert!((r.param[1] - 1.0).abs() < 1e-3, "{:?}", r.param);
        // The history's best cost never goes up.
        assert!(r
            .evaluations
            .windows(2)
            .all(|w| w[1].best_cost <= w[0].best_cost));
        assert!(r.evaluations.last().unwrap().iteration >= 1);
    }
}
