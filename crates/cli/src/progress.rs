//! Progress and interruption of long commands that have no count to show (a continuation,
//! a long integration, an attractor search): a spinner on stderr with the elapsed time, and a
//! message on Ctrl-C saying what an interrupt leaves behind.
//!
//! While a [`Busy`] guard lives, SIGINT writes its message to stderr and ends the program
//! with status 130 (128 + SIGINT, the shell convention). The message is written with
//! write(2) only, which is async-signal-safe; outside a guard SIGINT has its default action.
//! The spinner draws only when stderr is a terminal (indicatif's rule), so scripts and tests
//! see nothing, and not at all inside `hunting reproduce`, whose stage lines it would erase.

use std::sync::Once;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicUsize, Ordering};
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// The message of the guard now alive (null: none) and its length.
static MESSAGE: AtomicPtr<u8> = AtomicPtr::new(std::ptr::null_mut());
static LENGTH: AtomicUsize = AtomicUsize::new(0);
/// No spinners (set by `hunting reproduce`).
static QUIET: AtomicBool = AtomicBool::new(false);
static INSTALL: Once = Once::new();

/// Turns the spinners off for the rest of the process.
pub fn quiet() {
    QUIET.store(true, Ordering::Relaxed);
}

/// The SIGINT handler: the message of the live guard, then exit 130; without a guard, the
/// default action.
#[cfg(unix)]
#[allow(unsafe_code)]
extern "C" fn on_sigint(_: libc::c_int) {
    let p = MESSAGE.load(Ordering::SeqCst);
    let n = LENGTH.load(Ordering::SeqCst);
    // SAFETY: `p` is null or points to a `'static` string of `n` bytes (set by `Busy::new`);
    // write(2), signal(2), raise(3) and _exit(2) are async-signal-safe.
    unsafe {
        if p.is_null() {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            libc::raise(libc::SIGINT);
        } else {
            libc::write(2, p.cast(), n);
            libc::_exit(130);
        }
    }
}

#[cfg(unix)]
#[allow(unsafe_code)]
fn install() {
    INSTALL.call_once(|| {
        // SAFETY: `on_sigint` has the signature of a signal handler and touches only
        // atomics and async-signal-safe calls.
        unsafe {
            libc::signal(
                libc::SIGINT,
                on_sigint as extern "C" fn(libc::c_int) as libc::sighandler_t,
            );
        }
    });
}

#[cfg(not(unix))]
fn install() {}

/// A long step in progress: a spinner with `what` and the elapsed time, and the Ctrl-C
/// message; both end when the guard is dropped.
pub struct Busy {
    bar: ProgressBar,
    /// The message of an enclosing guard (a stage inside `hunting reproduce`), restored on drop.
    outer: (*mut u8, usize),
}

impl Busy {
    /// Starts the spinner showing `what`; on Ctrl-C, `on_interrupt` is printed (on a line of
    /// its own) and the program exits with status 130.
    pub fn new(what: &str, on_interrupt: &'static str) -> Self {
        install();
        let outer = (
            MESSAGE.load(Ordering::SeqCst),
            LENGTH.load(Ordering::SeqCst),
        );
        LENGTH.store(0, Ordering::SeqCst);
        MESSAGE.store(on_interrupt.as_ptr().cast_mut(), Ordering::SeqCst);
        LENGTH.store(on_interrupt.len(), Ordering::SeqCst);
        let bar = if QUIET.load(Ordering::Relaxed) {
            ProgressBar::hidden()
        } else {
            ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr())
        };
        bar.set_style(
            ProgressStyle::with_template("{spinner} {msg} ({elapsed})")
                .unwrap_or_else(|_| ProgressStyle::default_spinner()),
        );
        bar.set_message(what.to_string());
        bar.enable_steady_tick(Duration::from_millis(200));
        Self { bar, outer }
    }
}

impl Drop for Busy {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
        LENGTH.store(0, Ordering::SeqCst);
        MESSAGE.store(self.outer.0, Ordering::SeqCst);
        LENGTH.store(self.outer.1, Ordering::SeqCst);
    }
}

/// The Ctrl-C message of a command whose outputs are written at the end, atomically.
pub const NOTHING_WRITTEN: &str = "\ninterrupted: this command cannot resume; it writes its files only when it has finished (each atomically), so none was left half-written. Run it again to start over.\n";

/// The progress bar of a command that counts `total` items, on stderr, or a hidden one with
/// `quiet`: `items` is what follows the count `{pos}/{len}` in the template (e.g.
/// `"speeds ({eta} left) {msg}"`).
pub fn counting(quiet: bool, total: usize, items: &str) -> ProgressBar {
    if quiet {
        return ProgressBar::hidden();
    }
    let b = ProgressBar::with_draw_target(Some(total as u64), ProgressDrawTarget::stderr());
    b.set_style(
        ProgressStyle::with_template(&format!(
            "{{spinner}} [{{elapsed_precise}}] {{bar:40}} {{pos}}/{{len}} {items}"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    b
}
