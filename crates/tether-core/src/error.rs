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
}
