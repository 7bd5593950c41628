//! The `tether` command; everything lives in the `tether_cli` library.

fn main() -> std::process::ExitCode {
    // An interrupted run removes its temporary files (no partial output).
    tether_cli::signal::install_interrupt_handler();
    tether_cli::cli::main(std::env::args_os())
}
