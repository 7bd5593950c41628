//! The progress bars of the long commands (indicatif, on standard error):
//! shown only when standard error is a terminal and the command was not
//! given `--quiet`, so that logs and pipes get no control characters.
//! `tether run` draws simulated time ([`super::run`]); `envelope` and
//! `converge` count runs; `optimize` and `envelope --optimize-at` count
//! Nelder–Mead iterations over every start, fed by
//! [`tether_app::optimize::optimize_config_controlled`]'s progress reports.

use std::io::{self, IsTerminal};
use std::sync::Mutex;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// Whether a bar is drawn: not `quiet` and standard error is a terminal.
pub fn bars_shown(quiet: bool) -> bool {
    !quiet && io::stderr().is_terminal()
}

/// A progress bar of `len` items named `what` on standard error, hidden
/// with `quiet` or when standard error is not a terminal. It ticks every
/// 250 ms so the elapsed time moves while a long item runs.
pub fn progress_bar(len: u64, quiet: bool, what: &str) -> ProgressBar {
    let target = if bars_shown(quiet) {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    };
    let bar = ProgressBar::with_draw_target(Some(len), target);
    if let Ok(style) = ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} {what}  {{msg}}  [{{elapsed_precise}}, eta {{eta}}]"
    )) {
        bar.set_style(style);
    }
    if !bar.is_hidden() {
        bar.enable_steady_tick(Duration::from_millis(250));
    }
    bar
}

/// The bar of an optimisation of `starts` starts of at most `max_iters`
/// iterations each (`repeats` times over, for `envelope --optimize-at`):
/// its position is the Nelder–Mead iterations done over every start (a
/// start that stops early counts as all of its `max_iters`), as
/// [`tether_app::optimize::optimize_config_controlled`] reports them.
pub struct OptimizeBar {
    /// The bar.
    pub bar: ProgressBar,
    state: Mutex<OptState>,
}

struct OptState {
    /// Iterations of the optimisations already finished.
    done_before: u64,
    /// Most iterations of one optimisation (starts × max_iters).
    per_optimisation: u64,
}

/// An [`OptimizeBar`] for `repeats` optimisations of `starts` starts.
pub fn optimize_bar(repeats: usize, starts: usize, max_iters: u64, quiet: bool) -> OptimizeBar {
    let per = starts as u64 * max_iters.max(1);
    OptimizeBar {
        bar: progress_bar(repeats as u64 * per, quiet, "iterations"),
        state: Mutex::new(OptState {
            done_before: 0,
            per_optimisation: per,
        }),
    }
}

impl OptimizeBar {
    /// Takes one progress report of the current optimisation: `done` of
    /// `total` iterations.
    pub fn report(&self, done: usize, _total: usize) {
        let s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        self.bar.set_position(s.done_before + done as u64);
    }

    /// Starts the next optimisation (`envelope --optimize-at`): what the
    /// last one did counts as done.
    pub fn next_optimisation(&self) {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        s.done_before += s.per_optimisation;
        self.bar.set_position(s.done_before);
    }
}
