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

pub use params::{apply_param, ParamError, SweepParam};
pub use runner::{run_indexed, thread_count};

use crate::output::atomic::temp_name;
use crate::scenario::Scenario;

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
    "severance_time_s",
    "beads_absorbed",
    "end_time_s",
    "steps_accepted",
    "steps_rejected",
    "rhs_evals",
    "wall_time_s",
];

/// Where the space-tether metrics start in [`METRIC_COLUMNS`], and how many.
const SPACE_METRICS_AT: (usize, usize) = (16, 10);

/// The space-tether metrics of [`METRIC_COLUMNS`], from `contacts` to
/// `beads_absorbed` (envelope files written before they existed lack only
/// these).
pub const SPACE_METRIC_COLUMNS: &[&str] = METRIC_COLUMNS
    .split_at(SPACE_METRICS_AT.0)
    .1
    .split_at(SPACE_METRICS_AT.1)
    .0;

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
    let g = |i: usize| v.get(i).copied().flatten();
    let f = |i: usize| g(i).unwrap_or(0.0);
    let u = |i: usize| g(i).unwrap_or(0.0).max(0.0) as u64;
    Summary {
        line_fully_out_time_s: g(0),
        snatch_time_s: g(1),
        snatch_load_n: g(2),
        max_tension_n: f(3),
        max_tension_time_s: f(4),
        max_tension_element: u(5) as usize,
        max_follower_accel_g: f(6),
        max_line_out_rate_m_s: f(7),
        time_to_steady_state_s: g(8),
        lead_impact_time_s: g(9),
        follower_impact_time_s: g(10),
        lead_range_m: f(11),
        follower_range_m: f(12),
        untethered_lead_range_m: g(13),
        lead_impact_deviation_m: g(14),
        beads_released: u(15) as usize,
        contacts: u(16) as usize,
        first_contact_time_s: g(17),
        max_contact_force_n: g(18),
        time_in_contact_s: f(19),
        face_impacts: u(20) as usize,
        time_through_panel_s: f(21),
        first_through_panel_time_s: g(22),
        max_through_panel_depth_m: g(23),
        severance_time_s: g(24),
        beads_absorbed: u(25) as usize,
        end_time_s: f(26),
        steps_accepted: u(27),
        steps_rejected: u(28),
        rhs_evals: u(29),
        wall_time_s: f(30),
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
    let run = || -> Result<Summary, String> {
        let sim = Simulation::new(config).map_err(|e| format!("invalid scenario: {e}"))?;
        sim.run_summary()
            .map_err(|e| format!("simulation failed: {e}"))
    };
    catch_unwind(AssertUnwindSafe(run))
        .unwrap_or_else(|p| Err(format!("run panicked: {}", panic_message(p))))
}

/// Rate of the samples from which [`transient_max_tension`] is taken, Hz.
pub const TRANSIENT_SAMPLE_HZ: f64 = 500.0;

/// The CSV column of the transient line load.
pub const TRANSIENT_COLUMN: &str = "transient_max_tension_n";

/// Keeps the largest tension of each output sample.
struct SampleMax(Vec<(f64, f64)>);

impl tether_core::Observer for SampleMax {
    fn on_sample(&mut self, s: &tether_core::Sample) {
        self.0.push((s.time_s, s.max_tension_n));
    }
}

/// The **transient line load**: the largest element tension from the
/// start until steady state (the deployment and snatch loads, without the
/// steady tow that follows, which grows as the pair falls into denser air,
/// nor the jerk of the lead's ground impact). When the run's overall
/// maximum happened before steady state it is that (exact) maximum;
/// otherwise the largest tension of the [`TRANSIENT_SAMPLE_HZ`] samples up
/// to steady state. A run that never reaches steady state gives its overall
/// maximum.
pub fn transient_max_tension(s: &Summary, samples: &[(f64, f64)]) -> f64 {
    let Some(tss) = s.time_to_steady_state_s else {
        return s.max_tension_n;
    };
    if s.max_tension_time_s <= tss {
        return s.max_tension_n;
    }
    samples
        .iter()
        .filter(|(t, _)| *t <= tss)
        .map(|(_, m)| *m)
        .fold(0.0, f64::max)
}

/// Runs one configuration to its summary and its transient line load
/// ([`transient_max_tension`]).
pub fn run_config_transient(config: &SystemConfig) -> Result<(Summary, f64), String> {
    let run = || -> Result<(Summary, f64), String> {
        let sim = Simulation::new(config).map_err(|e| format!("invalid scenario: {e}"))?;
        let opts = tether_core::RunOptions {
            output_rate_hz: Some(TRANSIENT_SAMPLE_HZ),
            reference_lead: true,
        };
        let mut obs = SampleMax(Vec::new());
        let s = sim
            .run(&opts, &mut obs)
            .map_err(|e| format!("simulation failed: {e}"))?;
        let t = transient_max_tension(&s, &obs.0);
        Ok((s, t))
    };
    catch_unwind(AssertUnwindSafe(run))
        .unwrap_or_else(|p| Err(format!("run panicked: {}", panic_message(p))))
}

/// As [`run_point`], also giving the transient line load.
pub fn run_point_transient(
    base: &Scenario,
    p: &SweepParam,
    value: f64,
    hook: &(dyn Fn(&mut SystemConfig) + Sync),
) -> Result<(Summary, f64), String> {
    let mut s = base.clone();
    apply_param(&mut s, p, value).map_err(|e| format!("{p} = {value}: {e}"))?;
    let mut config = s.config().clone();
    hook(&mut config);
    run_config_transient(&config)
}

/// One sweep point: `base` with `p = value`, then `hook` on its engine
/// configuration, run to its summary.
pub fn run_point(
    base: &Scenario,
    p: &SweepParam,
    value: f64,
    hook: &(dyn Fn(&mut SystemConfig) + Sync),
) -> Result<Summary, String> {
    let mut s = base.clone();
    apply_param(&mut s, p, value).map_err(|e| format!("{p} = {value}: {e}"))?;
    let mut config = s.config().clone();
    hook(&mut config);
    run_config(&config)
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
    run_indexed(
        values.len(),
        jobs,
        |i| SweepRow {
            index: i,
            value: values[i],
            result: run_point(base, p, values[i], hook),
        },
        |_, row| on_row(row),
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

/// The header of `envelope.csv`: `index`, optionally `design_value`, the
/// parameter's name, every metric, `error`.
pub fn envelope_header(p: &SweepParam, with_design: bool) -> Vec<String> {
    let mut h = vec!["index".to_string()];
    if with_design {
        h.push("design_value".to_string());
    }
    h.push(p.name().to_string());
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

/// One record of `envelope.csv` (see [`envelope_header`]).
pub fn envelope_record(row: &SweepRow, design: Option<f64>) -> Vec<String> {
    let mut r = vec![row.index.to_string()];
    if let Some(d) = design {
        r.push(csv_number(Some(d)));
    }
    r.push(csv_number(Some(row.value)));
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

/// Writes a whole sweep to `path` (see [`CsvSink`] for the format), through
/// a temporary file renamed at the end.
pub fn write_envelope_csv(path: &Path, p: &SweepParam, rows: &[SweepRow]) -> io::Result<()> {
    let sink = CsvSink::create(path, p, false)?;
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
/// (`.envelope.csv.tmp-<pid>`) and renamed by [`finish`](Self::finish);
/// dropping an unfinished sink removes the temporary.
///
/// Columns: `index`, `design_value` (with `--optimize-at`), the parameter
/// (named as on the command line, in the scenario's units), every metric of
/// [`METRIC_COLUMNS`] (SI, empty when it did not occur) and `error` (empty
/// for a successful run).
pub struct CsvSink {
    state: Mutex<SinkState>,
    tmp: PathBuf,
    path: PathBuf,
    finished: bool,
    transient: bool,
}

impl CsvSink {
    /// Creates the temporary file and writes the header.
    pub fn create(path: &Path, p: &SweepParam, with_design: bool) -> io::Result<Self> {
        Self::create_with(path, p, with_design, false)
    }

    /// As [`create`](Self::create); with `transient`, the file has the
    /// [`TRANSIENT_COLUMN`] before `error` (give it to
    /// [`push_transient`](Self::push_transient)).
    pub fn create_with(
        path: &Path,
        p: &SweepParam,
        with_design: bool,
        transient: bool,
    ) -> io::Result<Self> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| ENVELOPE_FILE.to_string());
        let tmp = path.with_file_name(temp_name(&name));
        let file = File::create(&tmp)?;
        crate::output::atomic::track(&tmp);
        let mut w = csv::Writer::from_writer(BufWriter::new(file));
        let header = if transient {
            envelope_header_transient(p, with_design)
        } else {
            envelope_header(p, with_design)
        };
        w.write_record(header).map_err(io::Error::other)?;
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
            transient,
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
        let mut st = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(e) = &st.error {
            return Err(io::Error::new(e.kind(), e.to_string()));
        }
        let mut rec = envelope_record(row, design);
        if self.transient {
            let at = rec.len() - 1;
            rec.insert(at, csv_number(transient));
        }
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
        let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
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
        assert_eq!(m[3], Some(3.5));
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
            let x = if template[*c].is_u64() {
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
        let sink = CsvSink::create(&path, &SweepParam::Stiffness, false).unwrap();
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

    #[test]
    fn unfinished_sink_leaves_nothing() {
        let d = tempfile::tempdir().unwrap();
        let path = d.path().join(ENVELOPE_FILE);
        {
            let sink = CsvSink::create(&path, &SweepParam::Beads, true).unwrap();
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
