//! Saving a [`Run`](super::Run) and resuming it.
//!
//! # Format
//!
//! [`Checkpoint::to_bytes`] writes:
//!
//! | bytes | content |
//! |---|---|
//! | 0–7 | the magic `b"TETHERCK"` |
//! | 8–11 | the format version, `u32` little-endian ([`Checkpoint::FORMAT_VERSION`]) |
//! | 12– | the checkpoint in [postcard](https://docs.rs/postcard) (serde's compact binary format: every `f64` as its 8 bytes, so NaN and the last bit survive): the configuration as a JSON string (the serde form of [`SystemConfig`], numbers written shortest-round-trip and read back exactly), then the run's state |
//!
//! The checkpoint holds the complete configuration ([`SystemConfig`]), the
//! run's options, and everything that changes during a run: the state
//! vector, the integrator's step-size controller, stage and dense-output
//! buffers and statistics, the discrete state (reel, releases, ground,
//! contacts, cuts, …), the host's inputs, the summary's running extremes and
//! the output schedule. Nothing else is needed to resume, so a resumed run
//! is bit-identical to the run that was saved. The observer's state (e.g. a
//! [`Recorder`](crate::output::Recorder)'s samples) is the caller's: save it
//! beside.
//!
//! A different format version is refused ([`CheckpointError::Version`]);
//! the version changes whenever the layout of any of those parts does.

use serde::{Deserialize, Serialize};

use super::{RunOptions, RunState};
use crate::config::SystemConfig;
use crate::error::CheckpointError;
use crate::integrator::{StepOutcome, Stepper};
use crate::model::OdeSnapshot;

/// What changes during a run (private layout; see the module docs).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct RunSnapshot {
    pub opts: RunOptions,
    pub ode: OdeSnapshot,
    pub stepper: Stepper,
    pub st: RunState,
    pub pending: Option<StepOutcome>,
    pub time_s: f64,
    pub t_final: f64,
    pub finished: bool,
}

/// The saved state of a [`Run`](super::Run) (see the [module
/// documentation](self) for the format).
#[derive(Debug, Clone)]
pub struct Checkpoint {
    config: SystemConfig,
    snapshot: RunSnapshot,
}

/// The layout written: the configuration's tagged enums need a
/// self-describing format, so it goes as JSON text.
#[derive(Serialize, Deserialize)]
struct Stored {
    config_json: String,
    snapshot: RunSnapshot,
}

const MAGIC: &[u8; 8] = b"TETHERCK";

impl Checkpoint {
    /// The format version written and read by this build (3: the rigid
    /// bodies' states and samples, the node states, the dense-output
    /// maxima's and the entanglement's bookkeeping).
    pub const FORMAT_VERSION: u32 = 3;

    pub(crate) fn new(config: SystemConfig, snapshot: RunSnapshot) -> Self {
        Checkpoint { config, snapshot }
    }

    pub(crate) fn snapshot(&self) -> &RunSnapshot {
        &self.snapshot
    }

    /// The configuration of the saved run.
    pub fn config(&self) -> &SystemConfig {
        &self.config
    }

    /// The run's time when it was saved, s.
    pub fn time_s(&self) -> f64 {
        self.snapshot.time_s
    }

    /// The checkpoint as bytes (magic, version, postcard payload).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(1024);
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&Self::FORMAT_VERSION.to_le_bytes());
        let stored = Stored {
            config_json: serde_json::to_string(&self.config)
                .expect("a validated configuration is finite and serialises"),
            snapshot: self.snapshot.clone(),
        };
        postcard::to_io(&stored, &mut out).expect("writing to a Vec cannot fail");
        out
    }

    /// Reads a checkpoint written by [`Checkpoint::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, CheckpointError> {
        if bytes.len() < 12 || &bytes[..8] != MAGIC {
            return Err(CheckpointError::NotACheckpoint);
        }
        let found = u32::from_le_bytes(bytes[8..12].try_into().expect("4 bytes"));
        if found != Self::FORMAT_VERSION {
            return Err(CheckpointError::Version {
                found,
                expected: Self::FORMAT_VERSION,
            });
        }
        let (stored, rest): (Stored, &[u8]) = postcard::take_from_bytes(&bytes[12..])
            .map_err(|e| CheckpointError::Corrupt(e.to_string()))?;
        let config: SystemConfig = serde_json::from_str(&stored.config_json)
            .map_err(|e| CheckpointError::Corrupt(format!("its configuration: {e}")))?;
        let ck = Checkpoint {
            config,
            snapshot: stored.snapshot,
        };
        if !rest.is_empty() {
            return Err(CheckpointError::Corrupt(format!(
                "{} bytes after the end of the checkpoint",
                rest.len()
            )));
        }
        ck.config
            .validate()
            .map_err(|e| CheckpointError::Corrupt(format!("its configuration: {e}")))?;
        Ok(ck)
    }
}
