//! The error of the application layer: why loading a scenario, running it,
//! a study or writing its output failed.
//!
//! Each front end maps the variants onto its own channel: `tether` onto its
//! exit statuses (scenario, configuration and settings errors 2; simulation
//! and output errors 1), the Python package onto its exception classes. The
//! `Display` text is the message both show.

use std::io;
use std::path::PathBuf;

use tether_core::integrator::IntegrationError;
use tether_core::{ConfigError, SimError};

use crate::scenario::ScenarioError;

/// Why an application operation failed.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// The scenario file could not be read or parsed, or a `--set` is bad
    /// (its message carries file:line:column).
    #[error("{0}")]
    Scenario(ScenarioError),
    /// A parameter is out of range (names its scenario key).
    #[error("invalid scenario: {0}")]
    Config(#[source] ConfigError),
    /// The simulation failed (says when and why).
    #[error("simulation failed: {0}{hint}", hint = max_steps_hint(.0))]
    Simulation(#[source] SimError),
    /// Invalid settings of a command or study (a sweep's values, weights,
    /// limits, an input out of range) that the scenario file does not hold;
    /// the message names the setting, the value and what was expected.
    #[error("{0}")]
    Settings(String),
    /// An output file or directory could not be written.
    #[error("cannot write {}: {source}", path.display())]
    Output {
        /// The file or directory.
        path: PathBuf,
        /// What went wrong.
        #[source]
        source: io::Error,
    },
}

/// The advice appended to a run that hit its step limit.
fn max_steps_hint(e: &SimError) -> &'static str {
    match e {
        SimError::Integration(IntegrationError::MaxSteps { .. }) => {
            " (raise simulation.max_steps, or loosen simulation.rtol)"
        }
        _ => "",
    }
}

impl AppError {
    /// An output error for `path`.
    pub fn output(path: impl Into<PathBuf>, source: io::Error) -> Self {
        AppError::Output {
            path: path.into(),
            source,
        }
    }
}

impl From<ScenarioError> for AppError {
    fn from(e: ScenarioError) -> Self {
        AppError::Scenario(e)
    }
}

impl From<ConfigError> for AppError {
    fn from(e: ConfigError) -> Self {
        AppError::Config(e)
    }
}

impl From<SimError> for AppError {
    /// A configuration error found while running is still a configuration
    /// error; anything else is a simulation failure.
    fn from(e: SimError) -> Self {
        match e {
            SimError::Config(c) => AppError::Config(c),
            other => AppError::Simulation(other),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages() {
        let c = ConfigError::new("tether.length", "-1 m", "a finite value > 0");
        assert!(matches!(
            AppError::from(SimError::Config(c.clone())),
            AppError::Config(_)
        ));
        assert!(AppError::from(c)
            .to_string()
            .starts_with("invalid scenario: "));
        let io = AppError::output("x", io::Error::other("disk full"));
        assert_eq!(io.to_string(), "cannot write x: disk full");
        assert_eq!(
            AppError::Settings("--steps must be at least 1".into()).to_string(),
            "--steps must be at least 1"
        );
    }
}
