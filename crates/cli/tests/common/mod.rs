//! Helpers shared by the binary tests: run the real `hunting`, expect a clear failure, make a
//! scratch path.
// Each test crate uses its own subset of these helpers.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::fmt::Debug;
use std::process::{Command, Output};

/// Runs the real binary with `args`.
pub fn hunting<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hunting"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Asserts that `args` fail with a message containing `needle` and without a panic.
pub fn fails_with<S: AsRef<OsStr> + Debug>(args: &[S], needle: &str) {
    let out = hunting(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(
        err.contains(needle),
        "{args:?}: expected '{needle}' in: {err}"
    );
    said_once(args, &err);
}

/// Asserts that no part of an error line is printed twice: an error whose message includes
/// its cause and also returns it as `source()` reads "a: b: b" through a chain printer.
pub fn said_once<S: Debug>(args: &[S], err: &str) {
    for line in err.lines().filter(|l| l.starts_with("error: ")) {
        let parts: Vec<&str> = line.split(": ").map(str::trim).collect();
        for (i, a) in parts.iter().enumerate() {
            let repeated = parts[i + 1..]
                .iter()
                .any(|b| a.len() >= 12 && (b.contains(a) || a.contains(b) && b.len() >= 12));
            assert!(!repeated, "{args:?}: `{a}` is said twice in: {line}");
        }
    }
}

/// A path `name` in a scratch folder of this test process, one folder per `group`.
pub fn temp_in(group: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hunting-{group}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The real binary, to be given arguments.
pub fn bin() -> std::process::Command {
    Command::new(env!("CARGO_BIN_EXE_hunting"))
}

/// An empty scratch folder `hunting-{group}-{pid}-{name}` (emptied if it exists).
pub fn scratch(group: &str, name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("hunting-{group}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs `args`, asserts success and returns stdout.
pub fn ok<S: AsRef<OsStr> + Debug>(args: &[S]) -> String {
    let o = hunting(args);
    assert!(
        o.status.success(),
        "{args:?} failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// A command line written as one string: the words of `line` (split at blanks), then `tail`
/// (paths, which may hold blanks).
pub fn words(line: &str, tail: &[&str]) -> Vec<String> {
    line.split_whitespace()
        .chain(tail.iter().copied())
        .map(str::to_string)
        .collect()
}

/// `args` as owned strings.
pub fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}
