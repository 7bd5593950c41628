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
