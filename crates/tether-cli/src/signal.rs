//! Interrupts: SIGINT and SIGTERM remove the temporary files of the outputs
//! being written ([`tether_app::output::atomic`]) before the process exits
//! with status 130, so an interrupted command leaves no partial output.

/// Exit status of an interrupted command (128 + SIGINT).
pub const EXIT_INTERRUPTED: i32 = 130;

/// Installs the SIGINT/SIGTERM handler that removes the tracked temporaries
/// and exits with status [`EXIT_INTERRUPTED`]. Call once, at start-up.
pub fn install_interrupt_handler() {
    // Failing to install (a handler already set) is not fatal.
    let _ = ctrlc::set_handler(|| {
        tether_app::output::atomic::remove_tracked();
        eprintln!("interrupted: no output was written");
        std::process::exit(EXIT_INTERRUPTED);
    });
}
