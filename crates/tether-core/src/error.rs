//! Error types of the library.

use thiserror::Error;

use crate::integrator::IntegrationError;

/// An invalid parameter: names the parameter by its scenario key path
/// (e.g. `tether.length`), the offending value (SI, with its unit) and what is
/// allowed.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{key} = {value}: expected {expected}")]
pub struct ConfigError {
    /// Scenario key path of the parameter, e.g. `tether.beads` or `lead.drag.mach[2]`.
    pub key: String,
    /// The rejected value as text, in SI units with the unit named.
    pub value: String,
    /// What would have been accepted.
    pub expected: String,
}

impl ConfigError {
    /// Builds an error for `key` holding `value`, expecting `expected`.
    pub fn new(key: impl Into<String>, value: impl ToString, expected: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// Prefixes the key path with `parent.` (used when a nested part is
    /// validated on its own).
    pub fn within(mut self, parent: &str) -> Self {
        if !parent.is_empty() {
            self.key = format!("{parent}.{}", self.key);
        }
        self
    }
}

/// A failure while simulating: says when (simulated time, s) and why.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The scenario is invalid.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A request to a stepped run it cannot carry out.
    #[error(transparent)]
    Run(#[from] RunError),
    /// A checkpoint that cannot be read or resumed.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The integrator failed (step-size underflow, non-finite state, …).
    #[error("integration failed: {0}")]
    Integration(#[from] IntegrationError),
    /// An element was stretched beyond twice its rest length (tension above
    /// EA), where the linear elastic line model no longer means anything;
    /// the run stops rather than report such loads. Checked in every run
    /// ([`Tension::strain_limit`](crate::forces::tension::Tension::strain_limit);
    /// docs/model.md, "Force models").
    #[error(
        "element {element} stretched beyond twice its rest length at t = {time_s} s \
         (tension {tension_n:.6e} N > EA = {ea_n} N): the linear elastic line has left its range \
         (hauling line in over an edge is a known limitation, see docs/space.md)"
    )]
    StrainLimit {
        /// Time, s.
        time_s: f64,
        /// Element, 1-based from the lead.
        element: usize,
        /// Its tension, N.
        tension_n: f64,
        /// The line's EA, N.
        ea_n: f64,
    },
}

/// A request a [`Run`](crate::sim::Run) cannot carry out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// `step_to` was asked for a time before the run's time, past its end,
    /// or not finite.
    #[error("step_to({requested_s} s): expected a finite time from the run's time {now_s} s to simulation.end_time = {end_s} s")]
    TimeOutOfRange {
        /// The time asked for, s.
        requested_s: f64,
        /// The run's time, s.
        now_s: f64,
        /// The run's end time, s.
        end_s: f64,
    },
    /// The run is over (every free end body is down, or the end time was
    /// reached): its state can be read but not changed.
    #[error("the run has finished at {time_s} s: its inputs can no longer be changed")]
    Finished {
        /// When it finished, s.
        time_s: f64,
    },
    /// A node index out of range.
    #[error("node {node}: expected a node index from 0 (the lead) to {last} (the follower)")]
    NoSuchNode {
        /// The index given.
        node: usize,
        /// The follower's index n.
        last: usize,
    },
    /// The observer asked the run to stop
    /// ([`Observer::should_stop`](crate::Observer::should_stop)), after the
    /// step that reached `time_s`; the run is left there, whole, and
    /// [`Run::step_to`](crate::sim::Run::step_to) may continue it.
    #[error("the run was stopped at t = {time_s} s by its observer")]
    Stopped {
        /// The time of the last step taken, s.
        time_s: f64,
    },
    /// An input value that is not allowed.
    #[error("{what} = {value}: expected {expected}")]
    InvalidInput {
        /// Which input.
        what: String,
        /// The value given.
        value: String,
        /// What is allowed.
        expected: String,
    },
}

/// Why a checkpoint cannot be read or resumed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    /// The bytes do not start with the checkpoint magic.
    #[error("not a tether checkpoint (expected the bytes to start with \"TETHERCK\")")]
    NotACheckpoint,
    /// Written by a different format version.
    #[error("checkpoint format version {found}: this tether reads version {expected}")]
    Version {
        /// The version in the file.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// The payload cannot be decoded, or does not fit the configuration.
    #[error("corrupt checkpoint: {0}")]
    Corrupt(String),
    /// Resumed on a simulation of another configuration.
    #[error("the checkpoint was made for another configuration: build the simulation from Checkpoint::config()")]
    OtherConfiguration,
}
