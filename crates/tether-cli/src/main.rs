//! The `tether` command; everything lives in the `tether_cli` library.

fn main() -> std::process::ExitCode {
    tether_cli::commands::main(std::env::args_os())
}
