//! Advisory locks on the outputs of resumable commands (`sweep`, `map`): one process at a
//! time writes a journal and the files it becomes.
//!
//! The lock is a file `<journal>.lock` holding the owner's process id, locked with `flock(2)`
//! (exclusive, non-blocking). A second run on the same outputs finds the file locked and is
//! refused at once, naming the owner's pid. The kernel drops an `flock` when its process
//! dies, however it dies, so the lock file of a killed run is not a lock at all: the next run
//! locks it, reads the dead pid from it (`kill(pid, 0)` confirms that no such process
//! exists) and says that it took over a stale lock. A lock file is removed by its owner when
//! the run ends; as a file may be unlinked between another process's `open` and its `flock`,
//! a lock is only held once the locked file is still the one at the path (same device and
//! inode), otherwise the attempt starts again.
//!
//! On other platforms than Unix no lock is taken.

use std::fs::File;
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

/// Another process holds the lock: the run is refused (exit status 3).
#[derive(Debug, thiserror::Error)]
#[error(
    "another hunting process (pid {pid}) is writing these outputs (lock {path}); wait for it to finish or stop it, then rerun"
)]
pub struct Locked {
    /// The owner's process id, as its lock file says (0 when unreadable).
    pub pid: u32,
    /// The lock file.
    pub path: PathBuf,
}

/// A held lock; released (and its file removed) when dropped.
#[derive(Debug)]
pub struct OutputLock {
    path: PathBuf,
    /// Keeps the `flock` while open.
    _file: File,
    /// The pid of the dead process whose stale lock this run took over, if any.
    pub took_over: Option<u32>,
}

/// The lock file of `guarded` (a journal): `<guarded>.lock`.
pub fn lock_path(guarded: &Path) -> PathBuf {
    let mut name = guarded.file_name().unwrap_or_default().to_os_string();
    name.push(".lock");
    guarded.with_file_name(name)
}

impl OutputLock {
    /// Locks `guarded`'s lock file, or fails at once when another live process holds it.
    ///
    /// # Errors
    /// [`Locked`] when another process holds the lock; an I/O error when the lock file
    /// cannot be created or written.
    pub fn acquire(guarded: &Path) -> anyhow::Result<Self> {
        let path = lock_path(guarded);
        for _ in 0..16 {
            let mut file = std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| anyhow::anyhow!("cannot create the lock {}: {e}", path.display()))?;
            let previous = read_pid(&mut file);
            if !sys::try_lock(&file) {
                return Err(Locked {
                    pid: previous.unwrap_or(0),
                    path,
                }
                .into());
            }
            if !sys::same_file(&file, &path) {
                continue;
            }
            let took_over = previous.filter(|&p| p != std::process::id() && !sys::alive(p));
            file.set_len(0)?;
            file.rewind()?;
            writeln!(file, "{}", std::process::id())?;
            file.sync_all()?;
            return Ok(Self {
                path,
                _file: file,
                took_over,
            });
        }
        anyhow::bail!(
            "cannot take the lock {}: it keeps being replaced",
            path.display()
        )
    }

    /// [`OutputLock::acquire`], saying through `ctx` (stderr and the `--json` summary) when
    /// the lock of a dead process was taken over.
    pub fn acquire_for(guarded: &Path, ctx: &mut crate::cmd::Ctx) -> anyhow::Result<Self> {
        let lock = Self::acquire(guarded)?;
        if let Some(note) = lock.note() {
            ctx.warn(note);
        }
        Ok(lock)
    }

    /// A sentence for stderr when this run took over a dead process's lock.
    pub fn note(&self) -> Option<String> {
        self.took_over.map(|pid| {
            format!(
                "took over the stale lock {} of process {pid}, which is no longer running",
                self.path.display()
            )
        })
    }
}

impl Drop for OutputLock {
    fn drop(&mut self) {
        // Unlinked while still locked: a process that opened the old file re-checks the path.
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The pid written in a lock file, if it holds one.
fn read_pid(file: &mut File) -> Option<u32> {
    let mut text = String::new();
    file.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

#[cfg(unix)]
#[allow(unsafe_code)]
mod sys {
    use std::fs::File;
    use std::os::unix::fs::MetadataExt;
    use std::os::unix::io::AsRawFd;
    use std::path::Path;

    /// `flock(LOCK_EX | LOCK_NB)`: true when this process now holds the lock.
    pub fn try_lock(file: &File) -> bool {
        // SAFETY: the descriptor is open for the duration of the call (borrowed from `file`).
        unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) == 0 }
    }

    /// Whether `file` is still the file at `path`.
    pub fn same_file(file: &File, path: &Path) -> bool {
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }

    /// Whether process `pid` exists (`kill(pid, 0)`; a process of another user counts).
    pub fn alive(pid: u32) -> bool {
        let Ok(pid) = libc::pid_t::try_from(pid) else {
            return false;
        };
        if pid <= 0 {
            return false;
        }
        // SAFETY: signal 0 performs the permission and existence checks only.
        let r = unsafe { libc::kill(pid, 0) };
        r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
    }
}

#[cfg(not(unix))]
mod sys {
    use std::fs::File;
    use std::path::Path;

    pub fn try_lock(_: &File) -> bool {
        true
    }
    pub fn same_file(_: &File, _: &Path) -> bool {
        true
    }
    pub fn alive(_: u32) -> bool {
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_and_a_released_one_taken() {
        let dir = std::env::temp_dir().join(format!("hunting-lock-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let j = dir.join("a.journal");
        let first = OutputLock::acquire(&j).unwrap();
        // flock locks belong to the open file description: a second open in the same
        // process conflicts as another process would.
        let e = OutputLock::acquire(&j).unwrap_err();
        let locked = e.downcast_ref::<Locked>().expect("a Locked error");
        assert_eq!(locked.pid, std::process::id());
        drop(first);
        assert!(!lock_path(&j).exists());
        // A stale file naming a dead process is taken over.
        std::fs::write(lock_path(&j), "4194304\n").unwrap();
        let again = OutputLock::acquire(&j).unwrap();
        assert_eq!(again.took_over, Some(4_194_304));
        assert!(again.note().unwrap().contains("4194304"));
    }
}
