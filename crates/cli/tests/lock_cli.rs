//! The advisory lock of a resumable command's outputs: a second sweep on the same `--out`
//! (other parameters, `--restart`) is refused at once naming the first one's pid, with exit
//! status 3, and the first one's result is that of an undisturbed run; the lock of a killed
//! sweep is taken over by the rerun, which resumes.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Child, Stdio};

use common::{bin, words};

/// A fresh scratch folder of this test file.
fn scratch(name: &str) -> PathBuf {
    common::scratch("lock", name)
}
use std::time::{Duration, Instant};

/// A sweep of a few seconds on one thread.
fn sweep_args(out: &Path, speed: &str) -> Vec<String> {
    words(
        &format!(
            "sweep --speed {speed} --points 16 --transient 150 --record 40 --chunk-len 4 \
             --threads 1 --quiet --out"
        ),
        &[out.to_str().unwrap()],
    )
}

/// Complete records in the journal.
fn journal_lines(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .map(|t| t.lines().filter(|l| l.ends_with(" E")).count())
        .unwrap_or(0)
}

/// Starts a sweep on `out` and waits until it has journalled `n` speeds (so it holds the
/// lock); the wait ends with a failure if the sweep ends first or makes no progress.
fn started(out: &Path, speed: &str, n: usize) -> Child {
    let mut child = bin()
        .args(sweep_args(out, speed))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let journal = PathBuf::from(format!("{}.journal", out.display()));
    let start = Instant::now();
    while journal_lines(&journal) < n {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no progress in the journal"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the sweep ended ({status}) before the test could act; make it longer");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child
}

#[test]
fn a_second_sweep_on_the_same_out_is_refused() {
    let dir = scratch("two");
    let reference = dir.join("reference.csv");
    let o = bin()
        .args(sweep_args(&reference, "10.3:10.7"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let out = dir.join("shared.csv");
    let first = started(&out, "10.3:10.7", 1);
    let mut second = sweep_args(&out, "10.0:10.2");
    second.push("--restart".into());
    let o = bin().args(&second).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(
        err.contains(&format!("pid {}", first.id())),
        "the refusal names the other process: {err}"
    );
    assert_eq!(err.matches("error:").count(), 1, "{err}");
    let o = first.wait_with_output().unwrap();
    assert!(o.status.success());
    assert_eq!(
        std::fs::read(&reference).unwrap(),
        std::fs::read(&out).unwrap(),
        "the first sweep's result was disturbed"
    );
    assert!(
        !dir.join("shared.csv.journal.lock").exists(),
        "lock left behind"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_killed_sweeps_lock_is_taken_over() {
    let dir = scratch("killed");
    let out = dir.join("s.csv");
    let mut child = started(&out, "10.3:10.7", 2);
    let pid = child.id();
    child.kill().unwrap();
    child.wait().unwrap();
    let lock = dir.join("s.csv.journal.lock");
    let text = std::fs::read_to_string(&lock).expect("the killed run's lock file is left");
    assert_eq!(text.trim(), pid.to_string());

    let o = bin().args(sweep_args(&out, "10.3:10.7")).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("took over the stale lock") && err.contains(&pid.to_string()),
        "{err}"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("resumed"));
    assert!(!lock.exists(), "lock left behind");
    let _ = std::fs::remove_dir_all(&dir);
}
