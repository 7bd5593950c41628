//! The progress bars of the long commands (indicatif, on standard error):
//! shown only when standard error is a terminal and the command was not
//! given `--quiet`, so that logs and pipes get no control characters.
//! `tether run` draws simulated time ([`super::run`]); `envelope` and
//! `converge` count runs; `optimize` and `envelope --optimize-at` count
//! Nelder–Mead iterations over every start, fed by
//! [`tether_app::optimize::optimize_config_with`]'s progress reports.

use std::io::{self, IsTerminal};
use std::sync::Mutex;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tether_app::optimize::OptimizeProgress;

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
/// its position is the iterations done over every start (a start that
/// stops early counts as all of its `max_iters`), its message the runs
/// made and the lowest cost J so far.
pub struct OptimizeBar {
    /// The bar.
    pub bar: ProgressBar,
    state: Mutex<OptState>,
}

struct OptState {
    /// Iterations so far of each start of the current optimisation.
    iters: Vec<u64>,
    /// Iterations of the optimisations already finished.
    done_before: u64,
    /// Most iterations of one optimisation (starts × max_iters).
    per_optimisation: u64,
    runs: usize,
    best: f64,
}

/// An [`OptimizeBar`] for `repeats` optimisations of `starts` starts.
pub fn optimize_bar(repeats: usize, starts: usize, max_iters: u64, quiet: bool) -> OptimizeBar {
    let bar = progress_bar(
        (repeats * starts) as u64 * max_iters.max(1),
        quiet,
        "iterations",
    );
    OptimizeBar {
        bar,
        state: Mutex::new(OptState {
            iters: vec![0; starts],
            done_before: 0,
            per_optimisation: starts as u64 * max_iters.max(1),
            runs: 0,
            best: f64::INFINITY,
        }),
    }
}

impl OptimizeBar {
    /// Takes one progress report of the current optimisation.
    pub fn report(&self, p: &OptimizeProgress) {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        if s.iters.len() < p.starts {
            s.iters.resize(p.starts, 0);
        }
        let it = if p.finished {
            p.max_iters.max(1)
        } else {
            p.iteration.min(p.max_iters)
        };
        s.iters[p.start] = s.iters[p.start].max(it);
        if !p.finished {
            s.runs += 1;
        }
        s.best = s.best.min(p.best_cost);
        let pos = s.done_before + s.iters.iter().sum::<u64>();
        self.bar.set_position(pos);
        self.bar
            .set_message(format!("{} runs, best J = {:.4}", s.runs, s.best));
    }

    /// Starts the next optimisation (`envelope --optimize-at`): what the
    /// last one did counts as done and the lowest J starts afresh.
    pub fn next_optimisation(&self) {
        let mut s = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let n = s.iters.len();
        s.done_before += s.per_optimisation;
        s.iters = vec![0; n];
        self.bar.set_position(s.done_before);
        s.best = f64::INFINITY;
    }
}
