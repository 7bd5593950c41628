//! Interrupts: on SIGINT or SIGTERM, [`tether_app::output::atomic::interrupt`]
//! lets a commit of outputs that has begun complete (the handler waits for
//! it), removes the staging directories and temporaries of unfinished
//! outputs, and the process exits with status [`EXIT_INTERRUPTED`] after a
//! message that says what is true: either no output was written (the files
//! already in the output directory are unchanged), or the outputs of the
//! named directories had been written completely before the interrupt. An
//! output directory never holds a mix of two runs' files.

use std::io::Write;

/// Exit status of an interrupted command (128 + SIGINT).
pub const EXIT_INTERRUPTED: i32 = 130;

/// Installs the SIGINT/SIGTERM handler described in the module
/// documentation. Call once, at start-up.
pub fn install_interrupt_handler() {
    // Failing to install (a handler already set) is not fatal.
    let _ = ctrlc::set_handler(|| {
        let report = tether_app::output::atomic::interrupt();
        // Never panic here (standard error may be closed or full).
        let _ = writeln!(std::io::stderr(), "{}", report.message());
        std::process::exit(EXIT_INTERRUPTED);
    });
}
