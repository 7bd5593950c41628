//! Long work from Python that Ctrl-C stops and that reports progress.
//!
//! [`interruptible`] runs the work on a helper thread while the calling
//! thread, without the GIL, waits for it and every [`POLL`] takes the GIL
//! for a moment to run Python's signal handlers
//! ([`Python::check_signals`]). When a handler raises (Ctrl-C's
//! `KeyboardInterrupt`), the stop flag is set: the engine's runs stop after
//! their current integrator step ([`tether_core::Observer::should_stop`],
//! through [`tether_app::control::Control`]), the work returns within a
//! step or so, and the handler's exception is raised. Progress reports of
//! the work are passed to the Python callback on the calling thread, so
//! the callback runs where the caller does (a notebook's main thread) and
//! its exceptions stop the work too.
//!
//! Python runs signal handlers only on the main thread: elsewhere the
//! work is not checked for signals (as with any Python code).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;
use tether_app::control::Control;

/// How often the waiting thread looks for signals, at most.
pub const POLL: Duration = Duration::from_millis(10);

/// Stack of the helper thread, bytes (the main thread's usual size).
const STACK_BYTES: usize = 8 << 20;

enum Msg {
    Progress(usize, usize),
}

fn on_main_thread(py: Python<'_>) -> PyResult<bool> {
    let threading = py.import("threading")?;
    let main = threading.call_method0("main_thread")?;
    let current = threading.call_method0("current_thread")?;
    Ok(main.is(&current))
}

/// Runs `work` (given a [`Control`] with the stop flag `stop` and, when
/// `progress` is given, a progress callback) without the GIL, stopping it
/// on a signal or when `progress` raises, as the module documentation
/// says. `progress(done, total)` is called on this thread, once for each
/// report, in order.
pub fn interruptible<T, W>(
    py: Python<'_>,
    stop: &AtomicBool,
    progress: Option<&Bound<'_, PyAny>>,
    work: W,
) -> PyResult<T>
where
    T: Send,
    W: FnOnce(&Control) -> T + Send,
{
    let main = on_main_thread(py)?;
    if !main && progress.is_none() {
        return Ok(py.detach(|| work(&Control::new().with_stop(stop))));
    }
    let progress = progress.map(|p| p.clone().unbind());
    let with_progress = progress.is_some();
    let (tx, rx) = mpsc::channel::<Msg>();
    let (result, raised) = py.detach(move || {
        std::thread::scope(|s| {
            let helper = std::thread::Builder::new()
                .name("tether-work".into())
                .stack_size(STACK_BYTES)
                .spawn_scoped(s, move || {
                    let report = move |done: usize, total: usize| {
                        let _ = tx.send(Msg::Progress(done, total));
                    };
                    let ctl = Control::new().with_stop(stop);
                    let ctl = if with_progress {
                        ctl.with_progress(&report)
                    } else {
                        ctl
                    };
                    work(&ctl)
                });
            let helper = match helper {
                Ok(h) => h,
                // No thread to spare: run here, unchecked.
                Err(_) => return (None, None),
            };
            let mut raised: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(Msg::Progress(done, total)) => {
                        if raised.is_some() {
                            continue;
                        }
                        if let Some(cb) = &progress {
                            let r = Python::attach(|py| cb.bind(py).call1((done, total)).map(drop));
                            if let Err(e) = r {
                                stop.store(true, Ordering::Relaxed);
                                raised = Some(e);
                            }
                        }
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        if main && raised.is_none() {
                            if let Err(e) = Python::attach(|py| py.check_signals()) {
                                stop.store(true, Ordering::Relaxed);
                                raised = Some(e);
                            }
                        }
                    }
                    // The helper has returned (its sender is gone).
                    Err(mpsc::RecvTimeoutError::Disconnected) => break,
                }
            }
            match helper.join() {
                Ok(r) => (Some(r), raised),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        })
    });
    if let Some(e) = raised {
        return Err(e);
    }
    match result {
        Some(r) => Ok(r),
        None => Err(pyo3::exceptions::PyRuntimeError::new_err(
            "could not start a worker thread",
        )),
    }
}
