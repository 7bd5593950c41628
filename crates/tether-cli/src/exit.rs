//! Errors of the commands and their exit statuses.
//!
//! | status | meaning |
//! | --- | --- |
//! | 0 | success |
//! | 1 | the simulation failed, or an output file could not be written |
//! | 2 | usage error: bad command line (clap), unreadable or invalid scenario, bad `--set`, out-of-range input |

use std::fmt;
use std::io;
use std::path::PathBuf;

use tether_core::{ConfigError, SimError};

use crate::scenario::ScenarioError;

/// Exit status of a successful command.
pub const EXIT_OK: u8 = 0;
/// Exit status of a run that failed (simulation or output).
pub const EXIT_FAILURE: u8 = 1;
/// Exit status of a usage or scenario error (clap uses 2 as well).
pub const EXIT_USAGE: u8 = 2;

/// Why a command failed.
#[derive(Debug)]
pub enum CliError {
    /// The scenario file could not be read or parsed, or a `--set` is bad
    /// (its message carries file:line:column).
    Scenario(ScenarioError),
    /// A parameter is out of range (names its scenario key).
    Config(ConfigError),
    /// The simulation failed (says when and why).
    Simulation(SimError),
    /// Invalid command-line input that clap could not catch.
    Usage(String),
    /// An output file or directory could not be written.
    Output {
        /// The file or directory.
        path: PathBuf,
        /// What went wrong.
        source: io::Error,
    },
}

impl CliError {
    /// The process exit status for this error (see the module table).
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Scenario(_) | CliError::Config(_) | CliError::Usage(_) => EXIT_USAGE,
            CliError::Simulation(_) | CliError::Output { .. } => EXIT_FAILURE,
        }
    }

    /// An output error for `path`.
    pub fn output(path: impl Into<PathBuf>, source: io::Error) -> Self {
        CliError::Output {
            path: path.into(),
            source,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Scenario(e) => write!(f, "{e}"),
            CliError::Config(e) => write!(f, "invalid scenario: {e}"),
            CliError::Simulation(e) => {
                write!(f, "simulation failed: {e}")?;
                if let tether_core::SimError::Integration(
                    tether_core::integrator::IntegrationError::MaxSteps { .. },
                ) = e
                {
                    write!(
                        f,
                        " (raise simulation.max_steps, or loosen simulation.rtol)"
                    )?;
                }
                Ok(())
            }
            CliError::Usage(m) => write!(f, "{m}"),
            CliError::Output { path, source } => {
                write!(f, "cannot write {}: {source}", path.display())
            }
        }
    }
}

impl std::error::Error for CliError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            CliError::Config(e) => Some(e),
            CliError::Simulation(e) => Some(e),
            CliError::Output { source, .. } => Some(source),
            CliError::Scenario(_) | CliError::Usage(_) => None,
        }
    }
}

impl From<ScenarioError> for CliError {
    fn from(e: ScenarioError) -> Self {
        CliError::Scenario(e)
    }
}

impl From<ConfigError> for CliError {
    fn from(e: ConfigError) -> Self {
        CliError::Config(e)
    }
}

impl From<SimError> for CliError {
    /// A configuration error found while running is still a scenario error
    /// (status 2); anything else is a simulation failure (status 1).
    fn from(e: SimError) -> Self {
        match e {
            SimError::Config(c) => CliError::Config(c),
            other => CliError::Simulation(other),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statuses() {
        let c = ConfigError::new("tether.length", "-1 m", "a finite value > 0");
        assert_eq!(CliError::from(c.clone()).exit_code(), EXIT_USAGE);
        assert_eq!(CliError::from(SimError::Config(c)).exit_code(), EXIT_USAGE);
        let io = CliError::output("x", io::Error::other("disk full"));
        assert_eq!(io.exit_code(), EXIT_FAILURE);
        assert!(io.to_string().contains("cannot write x: disk full"));
    }
}
