//! Output files of `tether run`, written into one directory:
//!
//! - [`SUMMARY_FILE`] (`summary.json`): every summary metric, the resolved
//!   scenario and the events ([`summary_json`]);
//! - [`TIMESERIES_FILE`] (`timeseries.csv`): one row per sample
//!   ([`timeseries_csv`]);
//! - [`MCAP_FILE`] (`run.mcap`): every sample and event on MCAP topics, with
//!   a Foxglove 3D scene ([`mcap_writer`], [`foxglove`]);
//! - [`BODIES_FILE`] (`bodies.csv`), only when an end body is rigid: its
//!   attitude, rates, angles of attack and aerodynamic moment per sample
//!   ([`bodies_csv`]);
//! - [`CONTACTS_FILE`] (`contacts.csv`), only when the scenario has a
//!   structure (quads): one row per active edge contact per sample
//!   ([`timeseries_csv::ContactsCsv`]);
//! - [`NODES_FILE`] (`nodes.csv`) and [`ELEMENTS_FILE`] (`elements.csv`),
//!   only on request (`tether run --nodes`, [`RunOutput::create_with_nodes`]):
//!   one row per node / element per sample ([`nodes_csv`]); `run.mcap`
//!   then has the topic `/nodes` too.
//!
//! [`RunOutput`] is the [`Observer`] that streams a run into the CSV and MCAP
//! files as it goes (nothing is buffered but the events), in a private
//! staging directory ([`atomic`]); [`RunOutput::finish`] writes the summary
//! and commits all of them together only when the run has succeeded: the
//! output directory then holds this run's files ([`RUN_OWNED_FILES`]) and
//! no other run's.

pub mod atomic;
pub mod bodies_csv;
pub mod foxglove;
pub mod mcap_writer;
pub mod nodes_csv;
pub mod summary_json;
pub mod timeseries_csv;

use std::fs::File;
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};

use serde_json::Value;
use tether_core::output::RunInfo;
use tether_core::{Event, Observer, Sample};

use self::atomic::AtomicOutputs;
use self::bodies_csv::BodiesCsv;
use self::mcap_writer::{McapInfo, McapRun};
use self::nodes_csv::{ElementsCsv, NodesCsv};
use self::timeseries_csv::{ContactsCsv, TimeseriesCsv};
use crate::error::AppError;

/// File name of the summary.
pub const SUMMARY_FILE: &str = "summary.json";
/// File name of the time series.
pub const TIMESERIES_FILE: &str = "timeseries.csv";
/// File name of the MCAP recording.
pub const MCAP_FILE: &str = "run.mcap";
/// File name of the contact table (scenarios with a structure only).
pub const CONTACTS_FILE: &str = "contacts.csv";
/// File name of the node table (`tether run --nodes` only).
pub const NODES_FILE: &str = "nodes.csv";
/// File name of the element table (`tether run --nodes` only).
pub const ELEMENTS_FILE: &str = "elements.csv";
/// File name of the rigid bodies' table (scenarios with a rigid end only).
pub const BODIES_FILE: &str = "bodies.csv";
/// Every output file of a run without a structure.
pub const OUTPUT_FILES: [&str; 3] = [SUMMARY_FILE, TIMESERIES_FILE, MCAP_FILE];

/// Every file name `tether run` owns in its output directory: a commit
/// replaces each of them, removing one that the new run does not write
/// (e.g. `contacts.csv` of an earlier run with a structure), and never
/// touches a file with another name ([`atomic`]).
pub const RUN_OWNED_FILES: [&str; 7] = [
    SUMMARY_FILE,
    TIMESERIES_FILE,
    MCAP_FILE,
    CONTACTS_FILE,
    NODES_FILE,
    ELEMENTS_FILE,
    BODIES_FILE,
];

/// The output files of a run: [`OUTPUT_FILES`], and [`CONTACTS_FILE`] when
/// the scenario has a structure (quads).
pub fn output_files(structure: bool) -> Vec<&'static str> {
    let mut v = OUTPUT_FILES.to_vec();
    if structure {
        v.push(CONTACTS_FILE);
    }
    v
}

/// The staged `nodes.csv` and `elements.csv` of a run with node states.
type NodeTables = (NodesCsv<BufWriter<File>>, ElementsCsv<BufWriter<File>>);

/// Streams a run's samples and events into the output files.
///
/// Observer methods cannot fail, so the first write error is kept and
/// reported by [`finish`](Self::finish); writing stops after it.
pub struct RunOutput {
    // Field order matters: the writers close their files before `files`
    // removes the temporaries of an unfinished run.
    csv: Option<TimeseriesCsv<BufWriter<File>>>,
    contacts: Option<ContactsCsv<BufWriter<File>>>,
    /// Opened at the first sample with a rigid body.
    bodies: Option<BodiesCsv<BufWriter<File>>>,
    mcap: Option<McapRun<BufWriter<File>>>,
    nodes: Option<NodeTables>,
    events: Vec<Event>,
    error: Option<AppError>,
    csv_path: PathBuf,
    contacts_path: PathBuf,
    bodies_path: PathBuf,
    mcap_path: PathBuf,
    files: AtomicOutputs,
}

impl RunOutput {
    /// Creates `dir` if needed and opens the staged CSV and MCAP files
    /// (and `contacts.csv` when `info` has a structure).
    pub fn create(dir: &Path, info: &McapInfo) -> Result<Self, AppError> {
        Self::create_with_nodes(dir, info, false)
    }

    /// As [`create`](Self::create); with `nodes` also the staged
    /// `nodes.csv` and `elements.csv` and the MCAP topic `/nodes`, and the
    /// run is asked for its node states
    /// ([`Observer::wants_node_states`]).
    pub fn create_with_nodes(dir: &Path, info: &McapInfo, nodes: bool) -> Result<Self, AppError> {
        let structure = !info.quads.is_empty();
        let mut files = AtomicOutputs::with_owned(dir, &RUN_OWNED_FILES)?;
        let csv_path = dir.join(TIMESERIES_FILE);
        let contacts_path = dir.join(CONTACTS_FILE);
        let mcap_path = dir.join(MCAP_FILE);
        let csv_file = files.create(TIMESERIES_FILE)?;
        // The circuit's columns when the scenario has `[electrodynamic]`.
        let circuit = info
            .scenario
            .get("electrodynamic")
            .is_some_and(|v| !v.is_null());
        let csv = TimeseriesCsv::new_with(BufWriter::new(csv_file), structure, circuit)
            .map_err(|e| AppError::output(&csv_path, e))?;
        let contacts = if structure {
            let f = files.create(CONTACTS_FILE)?;
            Some(
                ContactsCsv::new(BufWriter::new(f))
                    .map_err(|e| AppError::output(&contacts_path, e))?,
            )
        } else {
            None
        };
        let mcap_file = files.create(MCAP_FILE)?;
        let mut mcap = McapRun::new(BufWriter::new(mcap_file), info)
            .map_err(|e| AppError::output(&mcap_path, e))?;
        let nodes = if nodes {
            mcap.add_nodes_topic()
                .map_err(|e| AppError::output(&mcap_path, e))?;
            let np = dir.join(NODES_FILE);
            let ep = dir.join(ELEMENTS_FILE);
            let n = NodesCsv::new(BufWriter::new(files.create(NODES_FILE)?))
                .map_err(|e| AppError::output(&np, e))?;
            let e = ElementsCsv::new(BufWriter::new(files.create(ELEMENTS_FILE)?))
                .map_err(|e| AppError::output(&ep, e))?;
            Some((n, e))
        } else {
            None
        };
        Ok(RunOutput {
            csv: Some(csv),
            contacts,
            bodies: None,
            bodies_path: dir.join(BODIES_FILE),
            mcap: Some(mcap),
            nodes,
            events: Vec::new(),
            error: None,
            csv_path,
            contacts_path,
            mcap_path,
            files,
        })
    }

    /// The events seen so far.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Number of samples written.
    pub fn samples(&self) -> u64 {
        self.csv.as_ref().map_or(0, |c| c.rows())
    }

    fn fail(&mut self, path: PathBuf, e: io::Error) {
        if self.error.is_none() {
            self.error = Some(AppError::output(path, e));
        }
    }

    /// Number of `contacts.csv` rows written (0 without a structure).
    pub fn contact_rows(&self) -> u64 {
        self.contacts.as_ref().map_or(0, |c| c.rows())
    }

    /// Completes the CSV and MCAP files, writes `summary` (the document of
    /// [`summary_json::summary_document`]) and commits all of them into
    /// the output directory ([`AtomicOutputs::commit`]). Returns the final
    /// paths.
    pub fn finish(self, summary: &Value) -> Result<Vec<PathBuf>, AppError> {
        let RunOutput {
            csv,
            contacts,
            bodies,
            mcap,
            nodes,
            error,
            csv_path,
            contacts_path,
            bodies_path,
            mcap_path,
            mut files,
            ..
        } = self;
        if let Some(e) = error {
            // Close the files before `files` removes them.
            drop(csv);
            drop(contacts);
            drop(bodies);
            drop(mcap);
            drop(nodes);
            return Err(e);
        }
        let sync = |w: BufWriter<File>| -> io::Result<()> {
            let f = w.into_inner().map_err(|e| e.into_error())?;
            f.sync_all()
        };
        if let Some(csv) = csv {
            csv.finish()
                .and_then(sync)
                .map_err(|e| AppError::output(&csv_path, e))?;
        }
        if let Some(c) = contacts {
            c.finish()
                .and_then(sync)
                .map_err(|e| AppError::output(&contacts_path, e))?;
        }
        if let Some(b) = bodies {
            b.finish()
                .and_then(sync)
                .map_err(|e| AppError::output(&bodies_path, e))?;
        }
        if let Some(m) = mcap {
            m.finish()
                .and_then(sync)
                .map_err(|e| AppError::output(&mcap_path, e))?;
        }
        if let Some((n, e)) = nodes {
            let dir = files.dir().to_path_buf();
            n.finish()
                .and_then(sync)
                .map_err(|x| AppError::output(dir.join(NODES_FILE), x))?;
            e.finish()
                .and_then(sync)
                .map_err(|x| AppError::output(dir.join(ELEMENTS_FILE), x))?;
        }
        let summary_path = files.dir().join(SUMMARY_FILE);
        let mut w = BufWriter::new(files.create(SUMMARY_FILE)?);
        summary_json::write_json(&mut w, summary)
            .and_then(|_| sync(w))
            .map_err(|e| AppError::output(&summary_path, e))?;
        files.commit()
    }
}

impl Observer for RunOutput {
    fn on_start(&mut self, _info: &RunInfo) {}

    fn on_sample(&mut self, s: &Sample) {
        if self.error.is_some() {
            return;
        }
        if let Some(c) = self.csv.as_mut() {
            if let Err(e) = c.write_sample(s) {
                let p = self.csv_path.clone();
                self.fail(p, e);
                return;
            }
        }
        if let Some(c) = self.contacts.as_mut() {
            if let Err(e) = c.write_sample(s) {
                let p = self.contacts_path.clone();
                self.fail(p, e);
                return;
            }
        }
        if self.bodies.is_none() && (s.lead_rotation.is_some() || s.follower_rotation.is_some()) {
            let opened = self.files.create(BODIES_FILE).and_then(|f| {
                BodiesCsv::new(BufWriter::new(f))
                    .map_err(|e| AppError::output(&self.bodies_path, e))
            });
            match opened {
                Ok(b) => self.bodies = Some(b),
                Err(e) => {
                    self.error.get_or_insert(e);
                    return;
                }
            }
        }
        if let Some(b) = self.bodies.as_mut() {
            if let Err(e) = b.write_sample(s) {
                let p = self.bodies_path.clone();
                self.fail(p, e);
                return;
            }
        }
        if let Some(m) = self.mcap.as_mut() {
            if let Err(e) = m.write_sample(s) {
                let p = self.mcap_path.clone();
                self.fail(p, e);
                return;
            }
        }
        if let Some((n, e)) = self.nodes.as_mut() {
            let r = n
                .write_sample(s)
                .map_err(|x| (NODES_FILE, x))
                .and_then(|_| e.write_sample(s).map_err(|x| (ELEMENTS_FILE, x)));
            if let Err((name, x)) = r {
                let p = self.files.dir().join(name);
                self.fail(p, x);
            }
        }
    }

    fn wants_node_states(&self) -> bool {
        self.nodes.is_some()
    }

    fn on_event(&mut self, e: &Event) {
        self.events.push(e.clone());
        if self.error.is_some() {
            return;
        }
        if let Some(m) = self.mcap.as_mut() {
            if let Err(err) = m.write_event(e) {
                let p = self.mcap_path.clone();
                self.fail(p, err);
            }
        }
    }
}
