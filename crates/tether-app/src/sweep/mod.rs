//! Parameter sweeps: one scenario run for each value of one parameter, in
//! parallel, keeping only each run's [`Summary`] (no time series, so memory
//! does not grow with the length of the runs), with the rows streamed to
//! `envelope.csv` in parameter order as the runs finish.
//!
//! ```no_run
//! # use std::path::Path;
//! use tether_app::scenario::Scenario;
//! use tether_app::sweep::{run_sweep, SweepParam};
//! let base = Scenario::from_path(Path::new("scenarios/frost1999/stiffness.toml"))?;
//! let rows = run_sweep(&base, &SweepParam::Stiffness, &[1e4, 5e4, 7.5e4], Some(2), &|row| {
//!     eprintln!("run {} done", row.index);
//! });
//! for r in &rows {
//!     println!("{} -> {:?}", r.value, r.result.as_ref().map(|s| s.max_tension_n));
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod params;
pub mod runner;

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::{self, BufWriter};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use tether_core::{Simulation, Summary, SystemConfig};

use crate::control::{Control, STOPPED};

pub use params::{apply_param, ParamError, SweepParam};
pub use runner::{run_indexed, thread_count};

use crate::scenario::{Scenario, Units};

/// The file name of a sweep's table.
pub const ENVELOPE_FILE: &str = "envelope.csv";

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// Position of the value in the sweep (0-based).
    pub index: usize,
    /// The parameter value, in the scenario's units.
    pub value: f64,
    /// The run's summary, or why the run (or the parameter value) failed.
    pub result: Result<Summary, String>,
}

/// Every [`Summary`] metric, by its `summary.json` name, in a fixed order
/// (the order of the struct's fields).
pub const METRIC_COLUMNS: &[&str] = &[
    "line_fully_out_time_s",
    "snatch_time_s",
    "snatch_load_n",
    "snatch_load_time_s",
    "snatch_load_element",
    "snatches",
    "deployment_max_tension_n",
    "max_tension_n",
    "max_tension_time_s",
    "max_tension_element",
    "max_follower_accel_g",
    "max_line_out_rate_m_s",
    "time_to_steady_state_s",
    "lead_impact_time_s",
    "follower_impact_time_s",
    "lead_range_m",
    "follower_range_m",
    "untethered_lead_range_m",
    "untethered_lead_impact_time_s",
    "lead_impact_deviation_m",
    "beads_released",
    "contacts",
    "first_contact_time_s",
    "max_contact_force_n",
    "time_in_contact_s",
    "face_impacts",
    "time_through_panel_s",
    "first_through_panel_time_s",
    "max_through_panel_depth_m",
    "max_wrap_rad",
    "entangled_time_s",
    "severance_time_s",
    "beads_absorbed",
    "end_time_s",
    "steps_accepted",
    "steps_rejected",
    "rhs_evals",
    "wall_time_s",
];

/// Where the space-tether metrics start in [`METRIC_COLUMNS`], and how many.
const SPACE_METRICS_AT: (usize, usize) = (21, 12);

/// The space-tether metrics of [`METRIC_COLUMNS`], from `contacts` to
/// `beads_absorbed` (envelope files written before they existed lack only
/// these).
pub const SPACE_METRIC_COLUMNS: &[&str] = METRIC_COLUMNS
    .split_at(SPACE_METRICS_AT.0)
    .1
    .split_at(SPACE_METRICS_AT.1)
    .0;

/// The metrics added with the snatch-transient definition (issue 14):
/// envelope files written before lack only these (and the space ones),
/// read back as absent.
pub const SNATCH_METRIC_COLUMNS: &[&str] = &[
    "snatch_load_time_s",
    "snatch_load_element",
    "snatches",
    "deployment_max_tension_n",
    "untethered_lead_impact_time_s",
];

const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

// The slice is the run it should be.
const _: () = {
    assert!(same(SPACE_METRIC_COLUMNS[0], "contacts"));
    assert!(same(
        SPACE_METRIC_COLUMNS[SPACE_METRICS_AT.1 - 1],
        "beads_absorbed"
    ));
};

/// The metrics of `s` aligned with [`METRIC_COLUMNS`] (`None` where the
/// metric did not occur).
pub fn metric_values(s: &Summary) -> Vec<Option<f64>> {
    let v = serde_json::to_value(s).unwrap_or(serde_json::Value::Null);
    METRIC_COLUMNS
        .iter()
        .map(|k| v.get(*k).and_then(|x| x.as_f64()))
        .collect()
}

/// A summary from metric values aligned with [`METRIC_COLUMNS`] (as read
/// back from `envelope.csv`; a missing count or extreme is 0).
pub fn summary_from_metrics(v: &[Option<f64>]) -> Summary {
    // By name: a column moved in METRIC_COLUMNS cannot land in another field.
    let g = |name: &str| {
        METRIC_COLUMNS
            .iter()
            .position(|c| *c == name)
            .and_then(|i| v.get(i).copied().flatten())
    };
    let f = |name: &str| g(name).unwrap_or(0.0);
    let u = |name: &str| g(name).unwrap_or(0.0).max(0.0) as u64;
    Summary {
        line_fully_out_time_s: g("line_fully_out_time_s"),
        snatch_time_s: g("snatch_time_s"),
        snatch_load_n: g("snatch_load_n"),
        snatch_load_time_s: g("snatch_load_time_s"),
        snatch_load_element: g("snatch_load_element").map(|x| x.max(0.0) as usize),
        snatches: u("snatches") as usize,
        deployment_max_tension_n: g("deployment_max_tension_n"),
        max_tension_n: f("max_tension_n"),
        max_tension_time_s: f("max_tension_time_s"),
        max_tension_element: u("max_tension_element") as usize,
        max_follower_accel_g: f("max_follower_accel_g"),
        max_line_out_rate_m_s: f("max_line_out_rate_m_s"),
        time_to_steady_state_s: g("time_to_steady_state_s"),
        lead_impact_time_s: g("lead_impact_time_s"),
        follower_impact_time_s: g("follower_impact_time_s"),
        lead_range_m: f("lead_range_m"),
        follower_range_m: f("follower_range_m"),
        untethered_lead_range_m: g("untethered_lead_range_m"),
        untethered_lead_impact_time_s: g("untethered_lead_impact_time_s"),
        lead_impact_deviation_m: g("lead_impact_deviation_m"),
        beads_released: u("beads_released") as usize,
        contacts: u("contacts") as usize,
        first_contact_time_s: g("first_contact_time_s"),
        max_contact_force_n: g("max_contact_force_n"),
        time_in_contact_s: f("time_in_contact_s"),
        face_impacts: u("face_impacts") as usize,
        time_through_panel_s: f("time_through_panel_s"),
        first_through_panel_time_s: g("first_through_panel_time_s"),
        max_through_panel_depth_m: g("max_through_panel_depth_m"),
        max_wrap_rad: g("max_wrap_rad"),
        entangled_time_s: g("entangled_time_s"),
        severance_time_s: g("severance_time_s"),
        beads_absorbed: u("beads_absorbed") as usize,
        end_time_s: f("end_time_s"),
        steps_accepted: u("steps_accepted"),
        steps_rejected: u("steps_rejected"),
        rhs_evals: u("rhs_evals"),
        wall_time_s: f("wall_time_s"),
        rigid_bodies: None,
        electrodynamic: None,
        // Not a metric: the integrator's work is not part of a sweep row.
        integrator: Default::default(),
    }
}

/// The value of one metric of `s` by its column name.
pub fn metric(s: &Summary, name: &str) -> Option<f64> {
    let i = METRIC_COLUMNS.iter().position(|c| *c == name)?;
    metric_values(s)[i]
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        s.to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic".to_string()
    }
}

/// Runs one configuration to its summary; every failure (invalid
/// configuration, failed integration, even a panic) becomes a message.
pub fn run_config(config: &SystemConfig) -> Result<Summary, String> {
    run_config_controlled(config, &Control::default())
}

/// The message of a failed run: [`STOPPED`] for a run stopped by its
/// [`Control`], else `simulation failed: …`.
fn sim_failure(e: tether_core::SimError) -> String {
    match e {
        tether_core::SimError::Run(tether_core::sim::RunError::Stopped { .. }) => {
            STOPPED.to_string()
        }
        e => format!("simulation failed: {e}"),
    }
}

/// As [`run_config`], stopping after the current step once `ctl`'s stop
/// flag is set (and not starting once it is): the error is then
/// [`STOPPED`].
pub fn run_config_controlled(config: &SystemConfig, ctl: &Control) -> Result<Summary, String> {
    if ctl.stopped() {
        return Err(STOPPED.to_string());
    }
    let run = || -> Result<Summary, String> {
        let sim = Simulation::new(config).map_err(|e| format!("invalid scenario: {e}"))?;
        sim.run(
            &tether_core::RunOptions::default(),
            &mut ctl.observer(tether_core::output::NoOutput),
        )
        .map_err(sim_failure)
    };
    catch_unwind(AssertUnwindSafe(run))
        .unwrap_or_else(|p| Err(format!("run panicked: {}", panic_message(p))))
}

/// The CSV column of the transient line load.
pub const TRANSIENT_COLUMN: &str = "transient_max_tension_n";

/// The **transient line load** (the optimiser's Tt): the larger of the
/// deployment load (`deployment_max_tension_n`, the largest tension before
/// the line is fully out) and the snatch load (`snatch_load_n`, the largest
/// tension of the snatch transient) — the loads a reel design changes,
/// without the steady tow that follows (which grows as the pair falls into
/// denser air) nor the jerk of the lead's ground impact. Both are taken at
/// the points `max_tension_n` is (definitions in [`tether_core::summary`]).
/// A run whose line never snatches gives its deployment load, and one whose
/// line is never paid out (nor snatches) its overall maximum.
pub fn transient_max_tension(s: &Summary) -> f64 {
    match (s.deployment_max_tension_n, s.snatch_load_n) {
        (None, None) => s.max_tension_n,
        (d, l) => d.unwrap_or(0.0).max(l.unwrap_or(0.0)),
    }
}

/// Runs one configuration to its summary and its transient line load
/// ([`transient_max_tension`]).
pub fn run_config_transient(config: &SystemConfig) -> Result<(Summary, f64), String> {
    run_config_transient_controlled(config, &Control::default())
}

/// As [`run_config_transient`], stopped by `ctl` as
/// [`run_config_controlled`] is.
pub fn run_config_transient_controlled(
    config: &SystemConfig,
    ctl: &Control,
) -> Result<(Summary, f64), String> {
    let s = run_config_controlled(config, ctl)?;
    let t = transient_max_tension(&s);
    Ok((s, t))
}

/// As [`run_point`], also giving the transient line load.
pub fn run_point_transient(
    base: &Scenario,
    p: &SweepParam,
    value: f64,
    hook: &(dyn Fn(&mut SystemConfig) + Sync),
) -> Result<(Summary, f64), String> {
    run_point_transient_controlled(base, p, value, hook, &Control::default())
}

/// As [`run_point_transient`], stopped by `ctl` as
/// [`run_config_controlled`] is.
pub fn run_point_transient_controlled(
    base: &Scenario,
    p: &SweepParam,
    value: f64,
    hook: &(dyn Fn(&mut SystemConfig) + Sync),
    ctl: &Control,
) -> Result<(Summary, f64), String> {
    let mut s = base.clone();
    apply_param(&mut s, p, value).map_err(|e| format!("{p} = {value}: {e}"))?;
    let mut config = s.config().clone();
    hook(&mut config);
    run_config_transient_controlled(&config, ctl)
}

/// One sweep point: `base` with `p = value`, then `hook` on its engine
/// configuration, run to its summary.
pub fn run_point(
    base: &Scenario,
    p: &SweepParam,
    value: f64,
    hook: &(dyn Fn(&mut SystemConfig) + Sync),
) -> Result<Summary, String> {
    run_point_controlled(base, p, value, hook, &Control::default())
}

/// As [`run_point`], stopped by `ctl` as [`run_config_controlled`] is.
pub fn run_point_controlled(
    base: &Scenario,
    p: &SweepParam,
    value: f64,
    hook: &(dyn Fn(&mut SystemConfig) + Sync),
    ctl: &Control,
) -> Result<Summary, String> {
    let mut s = base.clone();
    apply_param(&mut s, p, value).map_err(|e| format!("{p} = {value}: {e}"))?;
    let mut config = s.config().clone();
    hook(&mut config);
    run_config_controlled(&config, ctl)
}

/// Runs `base` once for each of `values` of `p` (scenario units) on a rayon
/// pool of `jobs` threads (`None`: every core). `on_row` is called with each
/// row as its run finishes (from a worker thread, in completion order); the
/// returned rows are in parameter order. A value that cannot be applied or a
/// run that fails is a row holding its error. The results are the same
/// whatever `jobs` is (each run is deterministic; only `wall_time_s`
/// differs).
pub fn run_sweep(
    base: &Scenario,
    p: &SweepParam,
    values: &[f64],
    jobs: Option<usize>,
    on_row: &(dyn Fn(&SweepRow) + Sync),
) -> Vec<SweepRow> {
    run_sweep_with(base, p, values, jobs, &|_| {}, on_row)
}

/// As [`run_sweep`], with `hook` applied to every run's engine
/// configuration after the parameter (the envelope uses it to put an
/// optimised reel law in).
pub fn run_sweep_with(
    base: &Scenario,
    p: &SweepParam,
    values: &[f64],
    jobs: Option<usize>,
    hook: &(dyn Fn(&mut SystemConfig) + Sync),
    on_row: &(dyn Fn(&SweepRow) + Sync),
) -> Vec<SweepRow> {
    run_sweep_controlled(base, p, values, jobs, hook, on_row, &Control::default())
}

/// As [`run_sweep_with`], with `ctl`'s progress callback called with
/// (runs finished, `values.len()`) as each run finishes and its stop flag
/// stopping the sweep: once it is set, the runs in progress stop after
/// their current step and the rest do not start; their rows hold the error
/// [`STOPPED`].
pub fn run_sweep_controlled(
    base: &Scenario,
    p: &SweepParam,
    values: &[f64],
    jobs: Option<usize>,
    hook: &(dyn Fn(&mut SystemConfig) + Sync),
    on_row: &(dyn Fn(&SweepRow) + Sync),
    ctl: &Control,
) -> Vec<SweepRow> {
    let counter = ctl.counter(values.len());
    run_indexed(
        values.len(),
        jobs,
        |i| SweepRow {
            index: i,
            value: values[i],
            result: run_point_controlled(base, p, values[i], hook, ctl),
        },
        |_, row| {
            on_row(row);
            counter.add(1);
        },
    )
}

/// `steps` values from `from` to `to` inclusive, evenly spaced (one value
/// when `steps` is 1).
pub fn linspace(from: f64, to: f64, steps: usize) -> Vec<f64> {
    match steps {
        0 => Vec::new(),
        1 => vec![from],
        n => (0..n)
            .map(|i| {
                if i == n - 1 {
                    to
                } else {
                    from + (to - from) * i as f64 / (n - 1) as f64
                }
            })
            .collect(),
    }
}

/// A number as written in the CSV files: the shortest text that reads back
/// to the same `f64`; empty for a missing value.
pub fn csv_number(x: Option<f64>) -> String {
    match x {
        Some(v) if v.is_finite() => format!("{v}"),
        Some(v) => format!("{v}"),
        None => String::new(),
    }
}

/// The column of `envelope.csv` that names the unit system of the parameter
/// column (and of `design_value`): `si` or `us`, the scenario's. The metric
/// columns are always SI (their names end in their unit).
pub const UNITS_COLUMN: &str = "units";

/// The header of `envelope.csv`: `index`, optionally `design_value`, the
/// parameter's name, [`UNITS_COLUMN`], every metric, `error`.
pub fn envelope_header(p: &SweepParam, with_design: bool) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    if with_design {
        h.push("design_value".to_string());
    }
    h.push(p.name().to_string());
    h.push(UNITS_COLUMN.to_string());
    h.extend(METRIC_COLUMNS.iter().map(|c| c.to_string()));
    h.push("error".to_string());
    h
}

/// [`envelope_header`] with the [`TRANSIENT_COLUMN`] before `error` (as
/// `tether envelope` writes it).
pub fn envelope_header_transient(p: &SweepParam, with_design: bool) -> Vec<String> {
    let mut h = envelope_header(p, with_design);
    h.insert(h.len() - 1, TRANSIENT_COLUMN.to_string());
    h
}

/// One record of `envelope.csv` (see [`envelope_header`]); `units`: the
/// scenario's, in which the parameter value is.
pub fn envelope_record(row: &SweepRow, design: Option<f64>, units: Units) -> Vec<String> {
    let mut r = vec![row.index.to_string()];
    if let Some(d) = design {
        r.push(csv_number(Some(d)));
    }
    r.push(csv_number(Some(row.value)));
    r.push(units.as_str().to_string());
    match &row.result {
        Ok(s) => {
            r.extend(metric_values(s).into_iter().map(csv_number));
            r.push(String::new());
        }
        Err(e) => {
            r.extend(METRIC_COLUMNS.iter().map(|_| String::new()));
            r.push(e.clone());
        }
    }
    r
}

/// The columns of an `envelope.csv`: which key columns it has besides
/// `index` and the (first) parameter. With none of them it is the
/// one-parameter file of [`envelope_header`] (and [`TRANSIENT_COLUMN`]).
#[derive(Debug, Clone, PartialEq)]
pub struct EnvelopeLayout {
    /// The (first) parameter, the fast-varying one of a grid.
    pub param: SweepParam,
    /// The second parameter of a grid sweep (a column after the first).
    pub param2: Option<SweepParam>,
    /// A `design_value` column (`--optimize-at`).
    pub design: bool,
    /// A `deployment` column (`--deployment`: `pop-out` or `all-out`).
    pub deployment: bool,
    /// A [`TRANSIENT_COLUMN`] before `error`.
    pub transient: bool,
}

impl EnvelopeLayout {
    /// The layout of a one-parameter sweep of `p`.
    pub fn one(p: &SweepParam, with_design: bool, transient: bool) -> Self {
        EnvelopeLayout {
            param: p.clone(),
            param2: None,
            design: with_design,
            deployment: false,
            transient,
        }
    }

    /// The header: `index`, `design_value` (if any), `deployment` (if
    /// any), the parameter, the second parameter (if any), [`UNITS_COLUMN`],
    /// every metric, the transient load (if any), `error`.
    pub fn header(&self) -> Vec<String> {
        let mut h = vec!["index".to_string()];
        if self.design {
            h.push("design_value".to_string());
        }
        if self.deployment {
            h.push(DEPLOYMENT_COLUMN.to_string());
        }
        h.push(self.param.name().to_string());
        if let Some(p2) = &self.param2 {
            h.push(p2.name().to_string());
        }
        h.push(UNITS_COLUMN.to_string());
        h.extend(METRIC_COLUMNS.iter().map(|c| c.to_string()));
        if self.transient {
            h.push(TRANSIENT_COLUMN.to_string());
        }
        h.push("error".to_string());
        h
    }
}

/// The column of `envelope.csv` naming a row's deployment method
/// (`pop-out` or `all-out`), written by `tether envelope --deployment`.
pub const DEPLOYMENT_COLUMN: &str = "deployment";

/// The key values of one `envelope.csv` row besides its index and first
/// parameter value (each written only when the layout has its column).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RowKeys<'a> {
    /// The design value (`--optimize-at`), scenario units.
    pub design: Option<f64>,
    /// The deployment method's name.
    pub deployment: Option<&'a str>,
    /// The second parameter's value, scenario units.
    pub value2: Option<f64>,
}

/// One record of an `envelope.csv` of `layout` ([`EnvelopeLayout::header`]);
/// `units`: the scenario's, in which the parameter values are.
pub fn envelope_record_keys(
    layout: &EnvelopeLayout,
    row: &SweepRow,
    keys: &RowKeys<'_>,
    transient: Option<f64>,
    units: Units,
) -> Vec<String> {
    let mut r = vec![row.index.to_string()];
    if layout.design {
        r.push(csv_number(keys.design));
    }
    if layout.deployment {
        r.push(keys.deployment.unwrap_or("").to_string());
    }
    r.push(csv_number(Some(row.value)));
    if layout.param2.is_some() {
        r.push(csv_number(keys.value2));
    }
    r.push(units.as_str().to_string());
    match &row.result {
        Ok(s) => r.extend(metric_values(s).into_iter().map(csv_number)),
        Err(_) => r.extend(METRIC_COLUMNS.iter().map(|_| String::new())),
    }
    if layout.transient {
        r.push(csv_number(transient));
    }
    r.push(row.result.as_ref().err().cloned().unwrap_or_default());
    r
}

/// Writes a whole sweep to `path` (see [`CsvSink`] for the format), through
/// a temporary file renamed at the end.
pub fn write_envelope_csv(
    path: &Path,
    p: &SweepParam,
    units: Units,
    rows: &[SweepRow],
) -> io::Result<()> {
    let sink = CsvSink::create(path, p, units, false)?;
    for r in rows {
        sink.push(r, None)?;
    }
    sink.finish(rows.len()).map(|_| ())
}

struct SinkState {
    w: Option<csv::Writer<BufWriter<File>>>,
    next: usize,
    pending: BTreeMap<usize, Vec<String>>,
    error: Option<io::Error>,
}

/// Writes sweep rows to a CSV file as runs finish, in index order: a row
/// that arrives before its predecessors is held back only until they have
/// been written. The file is written under a temporary name
/// (`.envelope.csv.XXXXXX.tmp`, a fresh name created exclusively) and renamed by [`finish`](Self::finish);
/// dropping an unfinished sink removes the temporary.
///
/// Columns ([`EnvelopeLayout::header`]): `index`, `design_value` (with
/// `--optimize-at`), `deployment` (with `--deployment`), the parameter
/// (named as on the command line, in the scenario's units), the second
/// parameter of a grid sweep (likewise), `units` (that unit system, `si` or
/// `us`, on every row), every metric of [`METRIC_COLUMNS`] (SI, empty when
/// it did not occur), the transient line load (`tether envelope`) and
/// `error` (empty for a successful run).
pub struct CsvSink {
    state: Mutex<SinkState>,
    tmp: PathBuf,
    path: PathBuf,
    finished: bool,
    layout: EnvelopeLayout,
    units: Units,
}

impl CsvSink {
    /// Creates the temporary file and writes the header.
    pub fn create(
        path: &Path,
        p: &SweepParam,
        units: Units,
        with_design: bool,
    ) -> io::Result<Self> {
        Self::create_with(path, p, units, with_design, false)
    }

    /// As [`create`](Self::create); with `transient`, the file has the
    /// [`TRANSIENT_COLUMN`] before `error` (give it to
    /// [`push_transient`](Self::push_transient)).
    pub fn create_with(
        path: &Path,
        p: &SweepParam,
        units: Units,
        with_design: bool,
        transient: bool,
    ) -> io::Result<Self> {
        Self::create_layout(path, &EnvelopeLayout::one(p, with_design, transient), units)
    }

    /// As [`create`](Self::create), with the columns of `layout` (a grid,
    /// a deployment column; give the rows' keys to
    /// [`push_keys`](Self::push_keys)).
    pub fn create_layout(path: &Path, layout: &EnvelopeLayout, units: Units) -> io::Result<Self> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| ENVELOPE_FILE.to_string());
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        // A fresh random name opened with O_EXCL: never a planted link.
        let (file, tmp) = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".tmp")
            .tempfile_in(dir)?
            .keep()
            .map_err(|e| e.error)?;
        crate::output::atomic::track(&tmp);
        let mut w = csv::Writer::from_writer(BufWriter::new(file));
        w.write_record(layout.header()).map_err(io::Error::other)?;
        Ok(CsvSink {
            state: Mutex::new(SinkState {
                w: Some(w),
                next: 0,
                pending: BTreeMap::new(),
                error: None,
            }),
            tmp,
            path: path.to_path_buf(),
            finished: false,
            layout: layout.clone(),
            units,
        })
    }

    /// Adds a finished row; writes it (and any held-back successors) when
    /// every earlier index has been written. `row.index` counts from 0 over
    /// the whole file.
    pub fn push(&self, row: &SweepRow, design: Option<f64>) -> io::Result<()> {
        self.push_transient(row, design, None)
    }

    /// As [`push`](Self::push), with the transient line load of the run
    /// (written only by a sink made with `transient`).
    pub fn push_transient(
        &self,
        row: &SweepRow,
        design: Option<f64>,
        transient: Option<f64>,
    ) -> io::Result<()> {
        let keys = RowKeys {
            design,
            ..Default::default()
        };
        self.push_keys(row, &keys, transient)
    }

    /// As [`push_transient`](Self::push_transient), with every key column
    /// of the sink's layout ([`RowKeys`]).
    pub fn push_keys(
        &self,
        row: &SweepRow,
        keys: &RowKeys<'_>,
        transient: Option<f64>,
    ) -> io::Result<()> {
        let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(e) = &st.error {
            return Err(io::Error::new(e.kind(), e.to_string()));
        }
        let rec = envelope_record_keys(&self.layout, row, keys, transient, self.units);
        st.pending.insert(row.index, rec);
        while let Some(rec) = {
            let next = st.next;
            st.pending.remove(&next)
        } {
            let Some(w) = st.w.as_mut() else {
                return Err(io::Error::other("the sink is finished"));
            };
            if let Err(e) = w.write_record(&rec) {
                let e = io::Error::other(e);
                st.error = Some(io::Error::new(e.kind(), e.to_string()));
                return Err(e);
            }
            st.next += 1;
        }
        Ok(())
    }

    /// Rows held back now (waiting for an earlier index).
    pub fn held_back(&self) -> usize {
        self.state.lock().map(|s| s.pending.len()).unwrap_or(0)
    }

    /// Checks that `rows` rows were written, flushes, syncs and renames the
    /// file to its final name; returns it.
    pub fn finish(mut self, rows: usize) -> io::Result<PathBuf> {
        let st = self.state.get_mut().unwrap_or_else(|e| e.into_inner());
        if let Some(e) = st.error.take() {
            return Err(e);
        }
        if st.next != rows || !st.pending.is_empty() {
            return Err(io::Error::other(format!(
                "{} of {rows} rows written ({} waiting)",
                st.next,
                st.pending.len()
            )));
        }
        let Some(mut w) = st.w.take() else {
            return Err(io::Error::other("the sink is finished"));
        };
        w.flush()?;
        let inner = w
            .into_inner()
            .map_err(|e| io::Error::other(e.to_string()))?;
        let f = inner.into_inner().map_err(|e| e.into_error())?;
        f.sync_all()?;
        drop(f);
        fs::rename(&self.tmp, &self.path)?;
        crate::output::atomic::untrack(&self.tmp);
        self.finished = true;
        Ok(self.path.clone())
    }
}

impl Drop for CsvSink {
    fn drop(&mut self) {
        if !self.finished {
            let _ = fs::remove_file(&self.tmp);
            crate::output::atomic::untrack(&self.tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metric_columns_are_the_summary_fields() {
        let v = serde_json::to_value(Summary::default()).unwrap();
        // Every field but the integrator's work report, the rigid bodies'
        // extremes and the electrodynamic circuit's (not scalar metrics).
        let keys: Vec<&String> = v
            .as_object()
            .unwrap()
            .keys()
            .filter(|k| *k != "integrator" && *k != "rigid_bodies" && *k != "electrodynamic")
            .collect();
        assert_eq!(keys.len(), METRIC_COLUMNS.len());
        for c in METRIC_COLUMNS {
            assert!(v.get(*c).is_some(), "{c}");
        }
        let s = Summary {
            max_tension_n: 3.5,
            steps_accepted: 7,
            ..Default::default()
        };
        let m = metric_values(&s);
        let at = |c: &str| METRIC_COLUMNS.iter().position(|x| *x == c).unwrap();
        assert_eq!(m[at("max_tension_n")], Some(3.5));
        assert_eq!(m[0], None);
        assert_eq!(metric(&s, "steps_accepted"), Some(7.0));
    }

    #[test]
    fn summaries_read_back() {
        // Every field gets a value of its own (counts an integer, the rest
        // a fraction), set by name from METRIC_COLUMNS: a field read back
        // from the wrong index differs.
        let template = serde_json::to_value(Summary::default()).unwrap();
        let mut fields = serde_json::Map::new();
        for (i, c) in METRIC_COLUMNS.iter().enumerate() {
            // Counts and element indices (also the optional ones) are integers.
            let x = if template[*c].is_u64() || c.ends_with("_element") {
                serde_json::json!(i as u64 + 1)
            } else {
                serde_json::json!(i as f64 + 1.5)
            };
            fields.insert(c.to_string(), x);
        }
        let s: Summary = serde_json::from_value(serde_json::Value::Object(fields.clone())).unwrap();
        let back = serde_json::to_value(summary_from_metrics(&metric_values(&s))).unwrap();
        for c in METRIC_COLUMNS {
            assert_eq!(back[*c], fields[*c], "{c} read back from the wrong column");
        }
        assert_eq!(summary_from_metrics(&metric_values(&s)), s);
        // Missing values: None for the optional fields, 0 for the others.
        let empty = summary_from_metrics(&vec![None; METRIC_COLUMNS.len()]);
        assert_eq!(empty, Summary::default());
    }

    #[test]
    fn linspace_ends() {
        assert_eq!(linspace(1.0, 2.0, 3), vec![1.0, 1.5, 2.0]);
        assert_eq!(linspace(1.0, 2.0, 1), vec![1.0]);
        assert!(linspace(1.0, 2.0, 0).is_empty());
        assert_eq!(*linspace(0.1, 0.7, 7).last().unwrap(), 0.7);
    }

    #[test]
    fn sink_orders_rows() {
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join(ENVELOPE_FILE);
        let sink = CsvSink::create(&path, &SweepParam::Stiffness, Units::Si, false).unwrap();
        let row = |i: usize| SweepRow {
            index: i,
            value: i as f64,
            result: if i == 1 {
                Err("bad, \"quoted\"".into())
            } else {
                Ok(Summary::default())
            },
        };
        sink.push(&row(2), None).unwrap();
        sink.push(&row(1), None).unwrap();
        assert_eq!(sink.held_back(), 2);
        assert!(!path.exists());
        sink.push(&row(0), None).unwrap();
        assert_eq!(sink.held_back(), 0);
        sink.finish(3).unwrap();
        let mut r = csv::Reader::from_path(&path).unwrap();
        let h = r.headers().unwrap().clone();
        assert_eq!(&h[1], "stiffness");
        assert_eq!(&h[h.len() - 1], "error");
        let recs: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        assert_eq!(recs.len(), 3);
        assert_eq!(&recs[0][0], "0");
        assert_eq!(&recs[1][h.len() - 1], "bad, \"quoted\"");
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 1);
    }

    /// The one-parameter layout is the file of earlier versions; the key
    /// columns of a grid with both methods sit where the readers look.
    #[test]
    fn layouts_keep_the_one_parameter_format() {
        let p = SweepParam::DragRatio;
        for design in [false, true] {
            assert_eq!(
                EnvelopeLayout::one(&p, design, false).header(),
                envelope_header(&p, design)
            );
            assert_eq!(
                EnvelopeLayout::one(&p, design, true).header(),
                envelope_header_transient(&p, design)
            );
        }
        let row = SweepRow {
            index: 3,
            value: 1.5,
            result: Ok(Summary::default()),
        };
        let keys = RowKeys {
            design: Some(2.0),
            ..Default::default()
        };
        let one = EnvelopeLayout::one(&p, true, false);
        assert_eq!(
            envelope_record_keys(&one, &row, &keys, None, Units::Us),
            envelope_record(&row, Some(2.0), Units::Us)
        );
        let grid = EnvelopeLayout {
            param: p.clone(),
            param2: Some(SweepParam::MassRatio),
            design: false,
            deployment: true,
            transient: true,
        };
        let h = grid.header();
        assert_eq!(
            &h[..5],
            ["index", "deployment", "drag-ratio", "mass-ratio", "units"]
        );
        assert_eq!(&h[h.len() - 2..], [TRANSIENT_COLUMN, "error"]);
        let keys = RowKeys {
            deployment: Some("all-out"),
            value2: Some(0.05),
            ..Default::default()
        };
        let failed = SweepRow {
            result: Err("bad".into()),
            ..row
        };
        let r = envelope_record_keys(&grid, &failed, &keys, None, Units::Si);
        assert_eq!(r.len(), h.len());
        assert_eq!(&r[..5], ["3", "all-out", "1.5", "0.05", "si"]);
        assert_eq!(r.last().unwrap(), "bad");
    }

    #[test]
    fn unfinished_sink_leaves_nothing() {
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join(ENVELOPE_FILE);
        {
            let sink = CsvSink::create(&path, &SweepParam::Beads, Units::Si, true).unwrap();
            sink.push(
                &SweepRow {
                    index: 1,
                    value: 1.0,
                    result: Err("x".into()),
                },
                Some(2.0),
            )
            .unwrap();
            assert!(sink.finish(2).is_err());
        }
        assert_eq!(fs::read_dir(d.path()).unwrap().count(), 0);
    }
}
