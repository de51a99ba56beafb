//! Long computations off the Python thread: the work runs on a thread of its own (and the
//! library's rayon pool) with the GIL released, while the calling thread waits in slices of
//! [`POLL`] and, between them, takes the GIL to run the signal handlers
//! (`Python::check_signals`, so that Ctrl-C raises `KeyboardInterrupt` within a slice) and to
//! report progress to a Python callback `progress(done, total)`.
//!
//! On an exception (Ctrl-C, or one raised by the callback) the [`Ticker`]'s cancel flag is
//! set. A cancellable computation (the sweep, the Lyapunov scan) reads it and stops after the
//! work in flight, and [`run`] waits for that when asked (`wait_on_cancel`), so that a
//! journal is consistent when the exception arrives; any other computation is left to finish
//! on its thread, its result dropped. A panic of the work is caught on its thread and becomes
//! a `RuntimeError`.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

use pyo3::prelude::*;

use crate::errors;

/// How long the calling thread waits between two looks at the signals and the progress.
pub const POLL: Duration = Duration::from_millis(50);

/// What the work and the calling thread share: progress counters and the cancel flag.
#[derive(Debug, Default)]
pub struct Ticker {
    done: AtomicUsize,
    total: AtomicUsize,
    cancel: AtomicBool,
}

impl Ticker {
    /// Reports `done` of `total` units finished.
    pub fn tick(&self, done: usize, total: usize) {
        self.total.store(total, Ordering::Relaxed);
        self.done.store(done, Ordering::Relaxed);
    }

    /// Whether the caller asked the work to stop.
    pub fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }
}

/// Runs `work` on a thread of its own with the GIL released and returns its value; see the
/// module docs for signals, progress and panics.
///
/// # Errors
/// The work's own error, `KeyboardInterrupt` (or the callback's exception) after a signal, or
/// a `RuntimeError` for a panic or a thread that cannot start.
pub fn run<T, W>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    wait_on_cancel: bool,
    work: W,
) -> PyResult<T>
where
    T: Send + 'static,
    W: FnOnce(&Ticker) -> PyResult<T> + Send + 'static,
{
    let ticker = Arc::new(Ticker::default());
    let (tx, rx) = mpsc::channel();
    let shared = Arc::clone(&ticker);
    std::thread::Builder::new()
        .name("hunting-work".into())
        .spawn(move || {
            let out = catch_unwind(AssertUnwindSafe(|| work(&shared)));
            // The receiver is gone when the caller gave up on an abandoned computation.
            let _ = tx.send(out);
        })
        .map_err(|e| errors::runtime_error(format!("cannot start a worker thread: {e}")))?;
    let mut reported = (usize::MAX, usize::MAX);
    let mut rx = rx;
    loop {
        // The receiver is moved through the GIL-free section (it is `Send`, not `Sync`).
        let (back, received) = py.allow_threads(move || {
            let r = rx.recv_timeout(POLL);
            (rx, r)
        });
        rx = back;
        match received {
            Ok(Ok(value)) => {
                report(progress, &ticker, &mut reported)?;
                return value;
            }
            Ok(Err(payload)) => return Err(errors::panic(payload.as_ref())),
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(errors::runtime_error(
                    "the worker thread ended without a result",
                ));
            }
            Err(mpsc::RecvTimeoutError::Timeout) => {}
        }
        if let Err(e) = py
            .check_signals()
            .and_then(|()| report(progress, &ticker, &mut reported))
        {
            ticker.cancel.store(true, Ordering::Relaxed);
            if wait_on_cancel {
                // The work stops after what is in flight; its result is dropped.
                let _ = py.allow_threads(move || rx.recv());
            }
            return Err(e);
        }
    }
}

/// Calls `progress(done, total)` when the counters changed since `reported`.
fn report(
    progress: Option<&Bound<'_, PyAny>>,
    ticker: &Ticker,
    reported: &mut (usize, usize),
) -> PyResult<()> {
    let Some(f) = progress else {
        return Ok(());
    };
    let now = (
        ticker.done.load(Ordering::Relaxed),
        ticker.total.load(Ordering::Relaxed),
    );
    if now != *reported && now.1 > 0 {
        *reported = now;
        f.call1(now)?;
    }
    Ok(())
}
