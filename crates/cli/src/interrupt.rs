//! What Ctrl-C (SIGINT) says in a resumable command: how to resume.
//!
//! A resumable command (`sweep`, `map`) calls [`resume_hint`] once its journal is open; a
//! SIGINT then writes that sentence to stderr and ends the process with status 130 (128 +
//! SIGINT, as a shell reports it). The journal is written record by record with each record
//! complete on disk before the next starts, so an interrupt at any point leaves a journal the
//! rerun resumes from (as after `kill -9`). The handler only calls `write(2)` and `_exit(2)`,
//! both async-signal-safe.

/// Prints `message` on SIGINT, then exits with status 130.
#[cfg(unix)]
#[allow(unsafe_code)]
pub fn resume_hint(message: &str) {
    use std::sync::atomic::Ordering;
    let text: &'static [u8] = Box::leak(format!("\n{message}\n").into_bytes().into_boxed_slice());
    imp::LEN.store(text.len(), Ordering::SeqCst);
    imp::TEXT.store(text.as_ptr().cast_mut(), Ordering::SeqCst);
    let handler: extern "C" fn(libc::c_int) = imp::on_sigint;
    // SAFETY: the handler calls only async-signal-safe functions on a message that is never
    // freed (leaked above); installing a handler for SIGINT replaces only the default.
    unsafe {
        libc::signal(libc::SIGINT, handler as libc::sighandler_t);
    }
}

/// No handler outside Unix: Ctrl-C ends the process as usual.
#[cfg(not(unix))]
pub fn resume_hint(_message: &str) {}

#[cfg(unix)]
#[allow(unsafe_code)]
mod imp {
    use std::sync::atomic::{AtomicPtr, AtomicUsize, Ordering};

    pub static TEXT: AtomicPtr<u8> = AtomicPtr::new(std::ptr::null_mut());
    pub static LEN: AtomicUsize = AtomicUsize::new(0);

    pub extern "C" fn on_sigint(_: libc::c_int) {
        let p = TEXT.load(Ordering::SeqCst);
        let n = LEN.load(Ordering::SeqCst);
        // SAFETY: `p` points to `n` bytes leaked by `resume_hint` (or is null, then not
        // used); write and _exit are async-signal-safe.
        unsafe {
            if !p.is_null() {
                libc::write(2, p.cast(), n);
            }
            libc::_exit(130);
        }
    }
}
