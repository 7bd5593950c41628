//! Monte Carlo dispersion and sensitivity studies: a scenario run many
//! times with its uncertain inputs drawn from distributions ([`spec`]),
//! each run's inputs and summary streamed to `dispersion.csv` and
//! `dispersion.parquet`, then the statistics of the chosen metrics
//! ([`stats`]: mean, standard deviation, percentiles 1–99 with bootstrap
//! intervals, P(snatch_load_n > strength) with its Wilson interval) and
//! their sensitivity to the inputs (Spearman rank correlations; Sobol'
//! first-order and total indices with `sampling = "saltelli"`).
//!
//! Runs are computed in chunks of [`CHUNK`] on a rayon pool and written in
//! run order as each chunk finishes, so memory does not grow with the
//! number of runs except for the columns the statistics need (8 bytes per
//! run for each input and each chosen metric: 4 MB for 10⁵ runs of 5
//! inputs and 5 metrics). Every sample point depends only on the seed and
//! the run index ([`sample`]), and every run is deterministic, so the same
//! seed gives the same files bit for bit whatever the number of threads or
//! cluster workers (the tables leave out `wall_time_s` for that reason).
//!
//! ```no_run
//! # use std::path::Path;
//! use tether_app::control::Control;
//! use tether_app::dispersion::{Spec, Study};
//! use tether_app::scenario::Scenario;
//! let base = Scenario::from_path(Path::new("scenarios/frost1999/nominal.toml"))?;
//! let spec = Spec::from_path(Path::new("scenarios/frost1999/studies/dispersion.toml"), &base)?;
//! let study = Study::new(base, spec, 200)?;
//! let mut acc = study.collector();
//! study.run_range(0..study.runs(), Some(2), &Control::default(), &mut |row| {
//!     acc.push(&row);
//!     Ok(())
//! })?;
//! let report = study.report(&acc);
//! println!("{:?}", report.exceedance);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod dist;
pub mod sample;
pub mod spec;
pub mod stats;
pub mod table;

use std::ops::Range;

use serde::Serialize;
use tether_core::Summary;

use crate::control::{Control, STOPPED};
use crate::error::AppError;
use crate::scenario::Scenario;
use crate::sweep::{apply_param, metric_values, run_indexed, METRIC_COLUMNS};
use tether_core::output::{BodyState, Event, EventName, RunInfo, Sample};
use tether_core::{Observer, RunOptions, Simulation, SystemConfig};

pub use sample::{Method, Sampler};
pub use spec::{Input, Spec};
pub use stats::{Estimate, Exceedance, MetricStats, SobolIndex};

/// Runs computed (and written) together: results are held for at most
/// this many runs.
pub const CHUNK: usize = 1024;

/// The most runs of one study.
pub const MAX_RUNS: usize = 10_000_000;

/// The metrics of a dispersion table: every [`METRIC_COLUMNS`] entry but
/// `wall_time_s` (which differs from one computer to the next).
pub fn table_metrics() -> Vec<&'static str> {
    METRIC_COLUMNS
        .iter()
        .copied()
        .filter(|c| *c != "wall_time_s")
        .collect()
}

/// One run of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct RunRow {
    /// The run index (0-based).
    pub index: usize,
    /// The Saltelli block (0 = A, 1 = B, 2 + i = ABᵢ; 0 for other methods).
    pub block: usize,
    /// The input values, in spec order (scenario units).
    pub inputs: Vec<f64>,
    /// The run's summary, or why the inputs could not be applied or the
    /// run failed.
    pub result: Result<Summary, String>,
    /// Where the lead and the follower hit the ground, horizontal (x, y)
    /// from the release point, m (`None` for a body still in the air at the
    /// end, or a failed run).
    pub impacts: [Option<[f64; 2]>; 2],
}

/// The sample rate of the impact observer, Hz: each body's impact point is
/// its last sample's position carried to the impact time with the sample's
/// velocity and acceleration (error of order jerk·Δt³/6 at Δt ≤ 0.05 s).
pub const IMPACT_SAMPLE_HZ: f64 = 20.0;

/// Records the lead's and follower's ground-impact points.
#[derive(Debug, Default)]
struct ImpactObserver {
    origin: Option<[f64; 2]>,
    last: Option<(f64, BodyState, BodyState)>,
    impacts: [Option<[f64; 2]>; 2],
}

fn carried(b: &BodyState, dt: f64) -> [f64; 2] {
    let p = |k: usize| {
        b.position_m[k] + b.velocity_m_s[k] * dt + 0.5 * b.acceleration_m_s2[k] * dt * dt
    };
    [p(0), p(1)]
}

impl Observer for ImpactObserver {
    fn on_start(&mut self, _info: &RunInfo) {}
    fn on_sample(&mut self, s: &Sample) {
        if self.origin.is_none() {
            self.origin = Some([s.lead.position_m[0], s.lead.position_m[1]]);
        }
        self.last = Some((s.time_s, s.lead, s.follower));
    }
    fn on_event(&mut self, e: &Event) {
        if e.kind != EventName::GroundImpact {
            return;
        }
        let (Some((t, lead, follower)), Some(o)) = (&self.last, self.origin) else {
            return;
        };
        let (k, b) = match e.detail.as_str() {
            "lead" => (0, lead),
            "follower" => (1, follower),
            _ => return,
        };
        let p = carried(b, e.time_s - t);
        self.impacts[k] = Some([p[0] - o[0], p[1] - o[1]]);
    }
}

/// Runs one configuration to its summary and its impact points (every
/// failure, even a panic, becomes a message, as for
/// [`crate::sweep::run_config_controlled`]).
fn run_with_impacts(
    config: &SystemConfig,
    ctl: &Control,
) -> (Result<Summary, String>, [Option<[f64; 2]>; 2]) {
    if ctl.stopped() {
        return (Err(STOPPED.to_string()), [None, None]);
    }
    let run = || -> (Result<Summary, String>, [Option<[f64; 2]>; 2]) {
        let sim = match Simulation::new(config) {
            Ok(s) => s,
            Err(e) => return (Err(format!("invalid scenario: {e}")), [None, None]),
        };
        let mut obs = ImpactObserver::default();
        let opts = RunOptions {
            output_rate_hz: Some(IMPACT_SAMPLE_HZ),
            ..Default::default()
        };
        let r = sim.run(&opts, &mut ctl.observer(&mut obs));
        match r {
            Ok(s) => (Ok(s), obs.impacts),
            Err(tether_core::SimError::Run(tether_core::sim::RunError::Stopped { .. })) => {
                (Err(STOPPED.to_string()), [None, None])
            }
            Err(e) => (Err(format!("simulation failed: {e}")), [None, None]),
        }
    };
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(run)).unwrap_or_else(|p| {
        let m = p
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| p.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".into());
        (Err(format!("run panicked: {m}")), [None, None])
    })
}

/// A dispersion study: a base scenario, its spec and the number of samples.
#[derive(Debug, Clone)]
pub struct Study {
    base: Scenario,
    spec: Spec,
    sampler: Sampler,
}

impl Study {
    /// A study of `samples` samples (base samples for Saltelli: the study
    /// then has samples × (inputs + 2) runs).
    pub fn new(base: Scenario, spec: Spec, samples: usize) -> Result<Study, AppError> {
        if samples == 0 {
            return Err(AppError::Settings(
                "--runs 0: expected at least one run".into(),
            ));
        }
        let runs = spec.method.runs(samples, spec.inputs.len());
        if runs > MAX_RUNS {
            return Err(AppError::Settings(format!(
                "{runs} runs: at most {MAX_RUNS} per study"
            )));
        }
        if spec.method == Method::Saltelli && samples < 2 {
            return Err(AppError::Settings(
                "saltelli sampling needs --runs ≥ 2 base samples".into(),
            ));
        }
        let sampler = Sampler::new(spec.method, samples, spec.inputs.len(), spec.seed)
            .map_err(AppError::Settings)?;
        Ok(Study {
            base,
            spec,
            sampler,
        })
    }

    /// The spec.
    pub fn spec(&self) -> &Spec {
        &self.spec
    }

    /// The base scenario.
    pub fn base(&self) -> &Scenario {
        &self.base
    }

    /// The sampler.
    pub fn sampler(&self) -> &Sampler {
        &self.sampler
    }

    /// The number of runs.
    pub fn runs(&self) -> usize {
        self.sampler.runs()
    }

    /// The input names (as the parameters are named in the spec).
    pub fn input_names(&self) -> Vec<String> {
        self.spec
            .inputs
            .iter()
            .map(|i| i.param.name().to_string())
            .collect()
    }

    /// The input values of run `j` (scenario units).
    pub fn inputs_of(&self, j: usize) -> Vec<f64> {
        let mut u = self.sampler.point(j);
        if let Some(c) = &self.spec.copula {
            u = c.apply(&u);
        }
        self.spec
            .inputs
            .iter()
            .zip(u)
            .map(|(i, p)| i.dist.quantile(p))
            .collect()
    }

    /// Runs run `j` (stopped by `ctl` as a sweep point is).
    pub fn run_one(&self, j: usize, ctl: &Control) -> RunRow {
        let inputs = self.inputs_of(j);
        let config = (|| {
            let mut s = self.base.clone();
            for (inp, v) in self.spec.inputs.iter().zip(&inputs) {
                apply_param(&mut s, &inp.param, *v)
                    .map_err(|e| format!("{} = {v}: {e}", inp.param))?;
            }
            Ok::<_, String>(s.config().clone())
        })();
        let (result, impacts) = match config {
            Ok(c) => run_with_impacts(&c, ctl),
            Err(e) => (Err(e), [None, None]),
        };
        RunRow {
            index: j,
            block: self.sampler.block(j),
            inputs,
            result,
            impacts,
        }
    }

    /// Runs `range` in chunks of [`CHUNK`] on `jobs` threads (`None`:
    /// every core) and calls `on_row` with every row in run order as its
    /// chunk finishes; `ctl`'s progress gets (runs done, runs in `range`).
    /// Stops at the first error of `on_row`, or with
    /// [`AppError::Settings`]`("stopped")` once `ctl`'s stop flag is set.
    pub fn run_range(
        &self,
        range: Range<usize>,
        jobs: Option<usize>,
        ctl: &Control,
        on_row: &mut dyn FnMut(RunRow) -> Result<(), AppError>,
    ) -> Result<(), AppError> {
        let total = range.len();
        let counter = ctl.counter(total);
        let mut start = range.start;
        while start < range.end {
            let end = (start + CHUNK).min(range.end);
            let rows = run_indexed(
                end - start,
                jobs,
                |k| self.run_one(start + k, ctl),
                |_, _| counter.add(1),
            );
            if ctl.stopped() {
                return Err(AppError::Settings(STOPPED.to_string()));
            }
            for r in rows {
                on_row(r)?;
            }
            start = end;
        }
        Ok(())
    }

    /// An empty [`Collector`] for this study.
    pub fn collector(&self) -> Collector {
        let metrics: Vec<String> = self.spec.metrics.clone();
        let metric_at = metrics
            .iter()
            .map(|m| {
                METRIC_COLUMNS
                    .iter()
                    .position(|c| c == m)
                    .expect("the spec checked the metric")
            })
            .collect();
        Collector {
            inputs: vec![Vec::new(); self.spec.inputs.len()],
            metrics,
            metric_at,
            values: vec![Vec::new(); self.spec.metrics.len()],
            snatch: Vec::new(),
            impacts: [Vec::new(), Vec::new()],
            failed: 0,
            first_error: None,
        }
    }

    /// The statistics and sensitivities of the collected runs.
    pub fn report(&self, acc: &Collector) -> Report {
        let spec = &self.spec;
        let seed = spec.seed;
        let stats: Vec<MetricStats> = acc
            .metrics
            .iter()
            .zip(&acc.values)
            .enumerate()
            .map(|(k, (m, v))| {
                stats::metric_stats(
                    m,
                    v,
                    spec.bootstrap,
                    spec.confidence,
                    seed,
                    (1 << 32) + k as u64,
                )
            })
            .collect();
        let ok = acc.snatch.iter().filter(|x| !x.is_nan()).count();
        let exceedance = spec.strength_n.map(|s| {
            let k = acc.snatch.iter().filter(|x| **x > s).count();
            stats::exceedance("snatch_load_n", s, k, ok, spec.confidence)
        });
        let names = self.input_names();
        let mut sensitivity = Vec::new();
        for (k, (m, y)) in acc.metrics.iter().zip(&acc.values).enumerate() {
            let sobol = (spec.method == Method::Saltelli).then(|| {
                stats::sobol_indices(
                    y,
                    spec.inputs.len(),
                    spec.bootstrap,
                    spec.confidence,
                    seed,
                    (2 << 32) + k as u64,
                )
            });
            for (i, name) in names.iter().enumerate() {
                sensitivity.push(Sensitivity {
                    metric: m.clone(),
                    input: name.clone(),
                    spearman: stats::spearman(&acc.inputs[i], y),
                    sobol: sobol.as_ref().map(|s| s[i].clone()),
                });
            }
        }
        Report {
            runs: acc.snatch.len(),
            failed: acc.failed,
            first_error: acc.first_error.clone(),
            sampling: spec.method.name().to_string(),
            seed,
            confidence: spec.confidence,
            bootstrap: spec.bootstrap,
            inputs: names,
            statistics: stats,
            exceedance,
            sensitivity,
        }
    }
}

/// The columns of a study kept in memory for its statistics: each input
/// and each chosen metric (NaN where a run failed or the metric did not
/// occur), and the snatch load for the exceedance.
#[derive(Debug, Clone, Default)]
pub struct Collector {
    /// Input values by input, then run.
    pub inputs: Vec<Vec<f64>>,
    /// The chosen metrics.
    pub metrics: Vec<String>,
    metric_at: Vec<usize>,
    /// Metric values by metric, then run.
    pub values: Vec<Vec<f64>>,
    /// `snatch_load_n` of every run (N; 0 without a snatch, NaN for a
    /// failed run).
    pub snatch: Vec<f64>,
    /// The impact points of the lead (0) and the follower (1), horizontal
    /// (x, y) from the release point, m, of the runs in which they landed.
    pub impacts: [Vec<[f64; 2]>; 2],
    /// Failed runs.
    pub failed: usize,
    /// The first failed run's error (with its index).
    pub first_error: Option<String>,
}

impl Collector {
    /// Adds a run.
    pub fn push(&mut self, row: &RunRow) {
        for (col, p) in self.impacts.iter_mut().zip(&row.impacts) {
            if let Some(p) = p {
                col.push(*p);
            }
        }
        for (col, v) in self.inputs.iter_mut().zip(&row.inputs) {
            col.push(*v);
        }
        match &row.result {
            Ok(s) => {
                let m = metric_values(s);
                for (col, at) in self.values.iter_mut().zip(&self.metric_at) {
                    col.push(m[*at].unwrap_or(f64::NAN));
                }
                self.snatch.push(s.snatch_load_n.unwrap_or(0.0));
            }
            Err(e) => {
                for col in self.values.iter_mut() {
                    col.push(f64::NAN);
                }
                self.snatch.push(f64::NAN);
                self.failed += 1;
                if self.first_error.is_none() {
                    self.first_error = Some(format!("run {}: {e}", row.index));
                }
            }
        }
    }
}

/// One metric's sensitivity to one input.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivity {
    /// The metric.
    pub metric: String,
    /// The input.
    pub input: String,
    /// Spearman's rank correlation of the metric with the input over the
    /// runs where the metric occurred.
    pub spearman: f64,
    /// Sobol' indices (`sampling = "saltelli"` only).
    pub sobol: Option<SobolIndex>,
}

/// The results of a study (written as `statistics.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Runs.
    pub runs: usize,
    /// Failed runs (left out of every statistic).
    pub failed: usize,
    /// The first failure, if any.
    pub first_error: Option<String>,
    /// The sampling method.
    pub sampling: String,
    /// The seed.
    pub seed: u64,
    /// The confidence level of the intervals.
    pub confidence: f64,
    /// Bootstrap resamples.
    pub bootstrap: usize,
    /// The input names.
    pub inputs: Vec<String>,
    /// Per metric.
    pub statistics: Vec<MetricStats>,
    /// P(snatch_load_n > strength), when the spec gives a strength (a run
    /// without a snatch does not exceed it).
    pub exceedance: Option<Exceedance>,
    /// Per metric and input.
    pub sensitivity: Vec<Sensitivity>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::apply_sets;
    use std::path::Path;

    fn small() -> Scenario {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/frost1999/reel-line-out-rate.toml");
        let mut s = Scenario::from_path(&p).unwrap();
        apply_sets(&mut s, &["tether.beads=4".into()]).unwrap();
        s
    }

    #[test]
    fn val_impact_points_match_the_summary_ranges() {
        // The observer's impact points (last 20 Hz sample carried to the
        // impact time) against the engine's own ranges, which it takes
        // from the state located at the impact event; and sampling does not
        // change the run (the same summary as without samples).
        let s = small();
        let (r, impacts) = run_with_impacts(s.config(), &Control::default());
        let with = r.unwrap();
        let without = crate::sweep::run_config(s.config()).unwrap();
        let strip = |mut x: Summary| {
            x.wall_time_s = 0.0;
            x
        };
        assert_eq!(strip(with.clone()), strip(without));
        let lead = impacts[0].expect("the lead lands");
        let follower = impacts[1].expect("the follower lands");
        assert!(
            (lead[0].hypot(lead[1]) - with.lead_range_m).abs() < 0.05,
            "{lead:?} vs {}",
            with.lead_range_m
        );
        assert!(
            (follower[0].hypot(follower[1]) - with.follower_range_m).abs() < 0.05,
            "{follower:?} vs {}",
            with.follower_range_m
        );
    }
}
