//! `tether completions SHELL` and `tether man [--out DIR]`: the shell
//! completion script (clap_complete) and the manual pages (clap_mangen),
//! both generated from the command line's own definition, so they list
//! exactly the subcommands and options `tether --help` shows.
//!
//! Installing them, e.g.:
//!
//! ```text
//! tether completions bash > ~/.local/share/bash-completion/completions/tether
//! tether completions zsh  > ~/.zfunc/_tether        # with fpath+=~/.zfunc
//! tether completions fish > ~/.config/fish/completions/tether.fish
//! tether man --out ~/.local/share/man/man1          # tether.1, tether-run.1, ...
//! tether man | man -l -                             # read it without installing
//! ```

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use clap::Args;
use clap_complete::Shell;

use crate::exit::CliError;

/// Arguments of `tether completions`.
#[derive(Debug, Clone, Args)]
pub struct CompletionsArgs {
    /// The shell: bash, zsh, fish, elvish or powershell.
    #[arg(value_name = "SHELL")]
    pub shell: Shell,
}

/// Arguments of `tether man`.
#[derive(Debug, Clone, Args)]
pub struct ManArgs {
    /// Write `tether.1` and one page per subcommand (`tether-run.1`, ...)
    /// into this directory (created if missing) instead of printing
    /// `tether.1` on standard output.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// Writes `bytes` to standard output; a closed pipe (`| head`) is not an
/// error, any other write error is.
fn to_stdout(bytes: &[u8]) -> Result<(), CliError> {
    let mut out = io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => {
            Err(CliError::output("standard output", e))
        }
        _ => Ok(()),
    }
}

/// The completion script of `cmd` for `shell`.
pub fn completion_script(cmd: &mut clap::Command, shell: Shell) -> Vec<u8> {
    let name = cmd.get_name().to_string();
    let mut buf = Vec::new();
    clap_complete::generate(shell, cmd, name, &mut buf);
    buf
}

/// The manual page of `cmd` (roff, section 1).
pub fn man_page(cmd: clap::Command) -> Result<Vec<u8>, CliError> {
    let mut buf = Vec::new();
    clap_mangen::Man::new(cmd)
        .render(&mut buf)
        .map_err(|e| CliError::output("the man page", e))?;
    Ok(buf)
}

/// Runs `tether completions` on the command line's definition `cmd`.
pub fn completions(a: &CompletionsArgs, mut cmd: clap::Command) -> Result<(), CliError> {
    to_stdout(&completion_script(&mut cmd, a.shell))
}

/// Writes the pages of `cmd` and of every subcommand into `dir`
/// (`tether.1`, `tether-run.1`, ...); returns the files written.
pub fn write_man_pages(cmd: clap::Command, dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    fn names(c: &clap::Command, out: &mut Vec<String>) {
        for s in c.get_subcommands().filter(|s| !s.is_hide_set()) {
            names(s, out);
        }
        out.push(c.get_display_name().unwrap_or(c.get_name()).to_string());
    }
    std::fs::create_dir_all(dir).map_err(|e| CliError::output(dir, e))?;
    // As clap_mangen::generate_to builds it: without the `help` subcommand.
    let mut cmd = cmd.disable_help_subcommand(true);
    cmd.build();
    clap_mangen::generate_to(cmd.clone(), dir).map_err(|e| CliError::output(dir, e))?;
    let mut pages = Vec::new();
    names(&cmd, &mut pages);
    Ok(pages
        .into_iter()
        .map(|n| dir.join(format!("{n}.1")))
        .collect())
}

/// Runs `tether man` on the command line's definition `cmd`.
pub fn man(a: &ManArgs, cmd: clap::Command) -> Result<(), CliError> {
    match &a.out {
        None => to_stdout(&man_page(cmd)?),
        Some(dir) => {
            let files = write_man_pages(cmd, dir)?;
            let mut text = String::new();
            for f in files {
                text.push_str(&format!("wrote {}\n", f.display()));
            }
            to_stdout(text.as_bytes())
        }
    }
}
