//! The `tether` command; everything lives in the `tether_cli` library.

fn main() -> std::process::ExitCode {
    // An interrupted run removes its temporary files (no partial output).
    tether_cli::output::atomic::install_interrupt_handler();
    tether_cli::commands::main(std::env::args_os())
}
