//! Errors of the commands and their exit statuses.
//!
//! | status | meaning |
//! | --- | --- |
//! | 0 | success |
//! | 1 | the simulation failed, or an output file could not be written |
//! | 2 | usage error: bad command line (clap), unreadable or invalid scenario, bad `--set`, out-of-range input ([`AppError::Settings`]), unreadable input file (too large, not UTF-8, corrupt MCAP) |
//! | 130 | interrupted by SIGINT or SIGTERM ([`crate::signal`]) |
//!
//! Standard output closed by its reader (`tether check … | head -2`, a
//! broken pipe): the command has done its work and ends quietly with
//! status 0, printing nothing more. Any other failure to write standard
//! output (a full disk, `>/dev/full`) is an output error: `error: cannot
//! write standard output: …` and status 1.

use tether_app::AppError;

/// Exit status of a successful command.
pub const EXIT_OK: u8 = 0;
/// Exit status of a run that failed (simulation or output).
pub const EXIT_FAILURE: u8 = 1;
/// Exit status of a usage or scenario error (clap uses 2 as well).
pub const EXIT_USAGE: u8 = 2;

/// The name of standard output in output errors.
pub const STDOUT: &str = "standard output";

/// Whether `e` is a write to standard output that failed because its
/// reader closed it (EPIPE): not an error of the command.
pub fn is_broken_pipe(e: &AppError) -> bool {
    matches!(e, AppError::Output { path, source }
        if path.as_os_str() == STDOUT && source.kind() == std::io::ErrorKind::BrokenPipe)
}

/// Why a command failed: the application's error ([`AppError`]), whose
/// [`AppError::Settings`] variant carries the command-line input that clap
/// could not check (a value out of range, an inconsistent set of options).
pub type CliError = AppError;

/// The process exit status for an error (see the module table).
pub fn exit_code(e: &AppError) -> u8 {
    match e {
        AppError::Scenario(_) | AppError::Config(_) | AppError::Settings(_) => EXIT_USAGE,
        AppError::Simulation(_) | AppError::Output { .. } => EXIT_FAILURE,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io;
    use tether_core::{ConfigError, SimError};

    #[test]
    fn statuses() {
        let c = ConfigError::new("tether.length", "-1 m", "a finite value > 0");
        assert_eq!(exit_code(&CliError::from(c.clone())), EXIT_USAGE);
        assert_eq!(exit_code(&CliError::from(SimError::Config(c))), EXIT_USAGE);
        let io = CliError::output("x", io::Error::other("disk full"));
        assert_eq!(exit_code(&io), EXIT_FAILURE);
        assert!(io.to_string().contains("cannot write x: disk full"));
    }
}
