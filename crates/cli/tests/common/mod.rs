//! Helpers shared by the binary tests: run the real `hunting`, expect a clear failure, make a
//! scratch path.
// Each test crate uses its own subset of these helpers.
#![allow(dead_code)]

use std::process::{Command, Output};

/// Runs the real binary with `args`.
pub fn hunting(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hunting"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Asserts that `args` fail with a message containing `needle` and without a panic.
pub fn fails_with(args: &[&str], needle: &str) {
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
pub fn said_once(args: &[&str], err: &str) {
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
