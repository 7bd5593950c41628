//! Bead-count convergence (Frost 1999, §3.1, figs. 4–8): the same system
//! run with several bead counts and deployment methods, each compared with
//! the finest run of its method.
//!
//! The follower's position is sampled on a common output grid (every run
//! samples at the same times k / rate from the dense output, so no further
//! interpolation is needed); the position error of a run is the largest
//! distance between its follower and the finest run's over the times both
//! runs cover. Step times come from [`Observer::on_step`] and are binned for
//! the step-density figures.
//!
//! [`run_convergence_with`] reports each run's start and end
//! ([`ConvergeProgress`]) to a hook, for progress bars; [`case_config`]
//! gives a run's configuration (e.g. to estimate its cost first with
//! `tether_core::stability::estimate_steps`).

use crate::control::{Control, STOPPED};
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use tether_core::config::Deployment;
use tether_core::{Observer, RunOptions, Sample, Simulation, SystemConfig};

use crate::sweep::run_indexed;

/// A deployment method of the study.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Method {
    /// Beads released one by one.
    PopOut,
    /// Every bead in the air from separation.
    AllOut,
}

impl Method {
    /// `pop-out` or `all-out`.
    pub fn name(self) -> &'static str {
        match self {
            Method::PopOut => "pop-out",
            Method::AllOut => "all-out",
        }
    }

    /// The engine's deployment for this method. All-out starts with
    /// `initial_line_out_m` of line out when given, else the base's (when
    /// the base is all-out), else none.
    pub fn deployment(self, base: &Deployment, initial_line_out_m: Option<f64>) -> Deployment {
        match self {
            Method::PopOut => Deployment::PopOut,
            Method::AllOut => {
                let (s0, direction) = match base {
                    Deployment::AllOut {
                        initial_line_out_m,
                        direction,
                    } => (*initial_line_out_m, *direction),
                    _ => (0.0, None),
                };
                Deployment::AllOut {
                    initial_line_out_m: initial_line_out_m.unwrap_or(s0),
                    direction,
                }
            }
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "pop-out" => Ok(Method::PopOut),
            "all-out" => Ok(Method::AllOut),
            other => Err(format!(
                "unknown deployment method '{other}': expected pop-out or all-out"
            )),
        }
    }
}

/// Settings of a study.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergeOptions {
    /// Bead counts (default 10, 20, 50, 100, 200, the thesis' study; with
    /// the default `"auto"` integrator it finishes in about 80 s wall on two shared
    /// cores).
    pub beads: Vec<usize>,
    /// Deployment methods.
    pub methods: Vec<Method>,
    /// Rate of the common output grid, Hz (default 20).
    pub grid_rate_hz: f64,
    /// Width of a step-density bin, s (default 0.5).
    pub bin_s: f64,
    /// Line out at the start of the all-out runs, m (`None`: the base
    /// scenario's when it is all-out, else 0). All-out from zero line out
    /// is very stiff (tiny bead masses); the thesis suggests starting with
    /// some line out.
    pub all_out_initial_line_out_m: Option<f64>,
    /// Worker threads (`None`: every core). Runs sharing the machine make
    /// each other's wall times longer.
    pub jobs: Option<usize>,
}

impl Default for ConvergeOptions {
    fn default() -> Self {
        ConvergeOptions {
            beads: vec![10, 20, 50, 100, 200],
            methods: vec![Method::PopOut, Method::AllOut],
            grid_rate_hz: 20.0,
            bin_s: 0.5,
            all_out_initial_line_out_m: None,
            jobs: None,
        }
    }
}

/// One row of `converge.csv`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConvergeRow {
    /// Bead count.
    pub beads: usize,
    /// Deployment method name.
    pub deployment: String,
    /// Largest follower position difference from the finest run of the
    /// same method, m (0 for the finest run; `None` if either failed).
    pub max_follower_position_error_m: Option<f64>,
    /// Largest line load, N.
    pub max_tension_n: Option<f64>,
    /// Accepted steps.
    pub steps_accepted: Option<u64>,
    /// Rejected steps.
    pub steps_rejected: Option<u64>,
    /// Right-hand-side evaluations.
    pub rhs_evals: Option<u64>,
    /// Wall-clock time, s.
    pub wall_time_s: f64,
    /// Why the run failed (`None` when it succeeded).
    pub error: Option<String>,
}

/// One run's record.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergeRun {
    /// Its row (the error column is filled once every run is done).
    pub row: ConvergeRow,
    /// Follower positions on the grid, from t = 0.
    pub follower_m: Vec<[f64; 3]>,
    /// Accepted steps per bin, from t = 0.
    pub step_bins: Vec<u64>,
}

/// The whole study, in method-then-bead-count order.
#[derive(Debug, Clone, PartialEq)]
pub struct ConvergeStudy {
    /// The settings.
    pub options: ConvergeOptions,
    /// Every run.
    pub runs: Vec<ConvergeRun>,
}

struct Track {
    follower: Vec<[f64; 3]>,
    bins: Vec<u64>,
    bin_s: f64,
}

impl Observer for Track {
    fn on_sample(&mut self, s: &Sample) {
        self.follower.push(s.follower.position_m);
    }
    fn on_step(&mut self, _t0: f64, t1: f64) {
        let b = (t1 / self.bin_s).floor().max(0.0) as usize;
        if self.bins.len() <= b {
            self.bins.resize(b + 1, 0);
        }
        self.bins[b] += 1;
    }
}

fn distance(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// A progress report of [`run_convergence_with`], from the worker thread
/// doing the run (reports of parallel runs interleave).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConvergeProgress<'a> {
    /// A run is starting.
    Started {
        /// Index of the run in method-then-bead-count order.
        index: usize,
        /// Number of runs of the study.
        total: usize,
        /// Its bead count.
        beads: usize,
        /// Its deployment method.
        method: Method,
    },
    /// A run has ended.
    Finished {
        /// Index of the run in method-then-bead-count order.
        index: usize,
        /// Number of runs of the study.
        total: usize,
        /// Its row (the position error is filled in once every run is done).
        row: &'a ConvergeRow,
    },
}

/// What is called with each [`ConvergeProgress`] (from worker threads).
pub type ConvergeProgressHook<'a> = &'a (dyn Fn(ConvergeProgress<'_>) + Sync);

/// The configuration of one run of the study: `base` with `beads` beads
/// and `method`'s deployment.
pub fn case_config(
    base: &SystemConfig,
    opts: &ConvergeOptions,
    method: Method,
    beads: usize,
) -> SystemConfig {
    let mut c = base.clone();
    c.tether.beads = beads;
    c.deployment = method.deployment(&base.deployment, opts.all_out_initial_line_out_m);
    c
}

/// The runs of a study, (method, beads), in method-then-bead-count order.
pub fn cases(opts: &ConvergeOptions) -> Vec<(Method, usize)> {
    opts.methods
        .iter()
        .flat_map(|m| opts.beads.iter().map(move |b| (*m, *b)))
        .collect()
}

/// Runs the study on `base` (its bead count and deployment replaced).
pub fn run_convergence(base: &SystemConfig, opts: &ConvergeOptions) -> ConvergeStudy {
    run_convergence_full(base, opts, &Control::default(), &|_| {})
}

/// As [`run_convergence`], with `ctl`'s progress callback called with
/// (runs finished, runs) as each run finishes and its stop flag stopping
/// the study (the runs in progress after their current step, the rest not
/// started; their rows hold the error [`STOPPED`]).
pub fn run_convergence_controlled(
    base: &SystemConfig,
    opts: &ConvergeOptions,
    ctl: &Control,
) -> ConvergeStudy {
    run_convergence_full(base, opts, ctl, &|_| {})
}

/// As [`run_convergence`], reporting each run's start and end to
/// `progress` ([`ConvergeProgress`]); the study is the same.
pub fn run_convergence_with(
    base: &SystemConfig,
    opts: &ConvergeOptions,
    progress: ConvergeProgressHook<'_>,
) -> ConvergeStudy {
    run_convergence_full(base, opts, &Control::default(), progress)
}

/// The study, stopped and counted by `ctl`, reported to `progress`.
fn run_convergence_full(
    base: &SystemConfig,
    opts: &ConvergeOptions,
    ctl: &Control,
    progress: ConvergeProgressHook<'_>,
) -> ConvergeStudy {
    let cases = cases(opts);
    let total = cases.len();
    let counter = ctl.counter(total);
    let mut runs = run_indexed(
        total,
        opts.jobs,
        |i| {
            let (method, beads) = cases[i];
            progress(ConvergeProgress::Started {
                index: i,
                total,
                beads,
                method,
            });
            let c = case_config(base, opts, method, beads);
            let mut track = Track {
                follower: Vec::new(),
                bins: Vec::new(),
                bin_s: opts.bin_s,
            };
            let wall = Instant::now();
            let result = if ctl.stopped() {
                Err(STOPPED.to_string())
            } else {
                Simulation::new(&c)
                    .map_err(|e| format!("invalid scenario: {e}"))
                    .and_then(|sim| {
                        let ro = RunOptions {
                            output_rate_hz: Some(opts.grid_rate_hz),
                            reference_lead: false,
                        };
                        sim.run(&ro, &mut ctl.observer(&mut track))
                            .map_err(|e| match e {
                                tether_core::SimError::Run(
                                    tether_core::sim::RunError::Stopped { .. },
                                ) => STOPPED.to_string(),
                                e => format!("simulation failed: {e}"),
                            })
                    })
            };
            let wall_time_s = wall.elapsed().as_secs_f64();
            let (s, error) = match result {
                Ok(s) => (Some(s), None),
                Err(e) => (None, Some(e)),
            };
            ConvergeRun {
                row: ConvergeRow {
                    beads,
                    deployment: method.name().to_string(),
                    max_follower_position_error_m: None,
                    max_tension_n: s.as_ref().map(|s| s.max_tension_n),
                    steps_accepted: s.as_ref().map(|s| s.steps_accepted),
                    steps_rejected: s.as_ref().map(|s| s.steps_rejected),
                    rhs_evals: s.as_ref().map(|s| s.rhs_evals),
                    wall_time_s,
                    error,
                },
                follower_m: track.follower,
                step_bins: track.bins,
            }
        },
        |i, run: &ConvergeRun| {
            counter.add(1);
            progress(ConvergeProgress::Finished {
                index: i,
                total,
                row: &run.row,
            })
        },
    );
    // Errors against the finest successful run of each method.
    for m in &opts.methods {
        let idx: Vec<usize> = (0..runs.len())
            .filter(|&i| runs[i].row.deployment == m.name())
            .collect();
        let finest = idx
            .iter()
            .copied()
            .filter(|&i| runs[i].row.error.is_none())
            .max_by_key(|&i| runs[i].row.beads);
        let Some(f) = finest else { continue };
        let reference = runs[f].follower_m.clone();
        for &i in &idx {
            if runs[i].row.error.is_some() {
                continue;
            }
            let err = runs[i]
                .follower_m
                .iter()
                .zip(&reference)
                .map(|(a, b)| distance(a, b))
                .fold(0.0, f64::max);
            runs[i].row.max_follower_position_error_m = Some(err);
        }
    }
    ConvergeStudy {
        options: opts.clone(),
        runs,
    }
}

/// The header of `converge.csv`.
pub const CONVERGE_COLUMNS: [&str; 9] = [
    "beads",
    "deployment",
    "max_follower_position_error_m",
    "max_tension_n",
    "steps_accepted",
    "steps_rejected",
    "rhs_evals",
    "wall_time_s",
    "error",
];

impl ConvergeRow {
    /// The row as CSV fields, aligned with [`CONVERGE_COLUMNS`].
    pub fn record(&self) -> Vec<String> {
        let f = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v}"));
        let u = |x: Option<u64>| x.map_or(String::new(), |v| v.to_string());
        vec![
            self.beads.to_string(),
            self.deployment.clone(),
            f(self.max_follower_position_error_m),
            f(self.max_tension_n),
            u(self.steps_accepted),
            u(self.steps_rejected),
            u(self.rhs_evals),
            format!("{}", self.wall_time_s),
            self.error.clone().unwrap_or_default(),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_study() {
        let mut c = SystemConfig::frost1999_nominal();
        c.solver.end_time_s = 3.0;
        let opts = ConvergeOptions {
            beads: vec![2, 4],
            methods: vec![Method::PopOut],
            jobs: Some(2),
            ..Default::default()
        };
        let s = run_convergence(&c, &opts);
        assert_eq!(s.runs.len(), 2);
        assert_eq!(s.runs[1].row.max_follower_position_error_m, Some(0.0));
        assert!(s.runs[0].row.max_follower_position_error_m.unwrap() >= 0.0);
        assert_eq!(s.runs[0].follower_m.len(), 61);
        let steps: u64 = s.runs[0].step_bins.iter().sum();
        assert_eq!(Some(steps), s.runs[0].row.steps_accepted);
        assert_eq!("all-out".parse::<Method>().unwrap(), Method::AllOut);
    }
}
