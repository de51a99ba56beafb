//! The real `hunting` binary on bad input for `sweep`, `section` and `return-map` (a clear
//! message and a non-zero exit) and a sweep killed mid-run and restarted (the same CSV as an
//! uninterrupted run).

mod common;

use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};

use common::{bin, fails_with, hunting as run, words};

/// A fresh scratch folder of this test file.
fn scratch(name: &str) -> PathBuf {
    common::scratch("cli-sweep", name)
}

#[test]
fn sweep_rejects_bad_input() {
    let dir = scratch("bad");
    let out = dir.join("s.csv");
    let out = out.to_str().unwrap();
    let base = |speed: &'static str, points: &'static str| {
        vec!["sweep", "--speed", speed, "--points", points, "--quiet"]
    };
    let with = |mut v: Vec<&'static str>, extra: &[&str]| -> Vec<String> {
        v.push("--out");
        let mut v: Vec<String> = v.into_iter().map(String::from).collect();
        v.push(out.to_string());
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let check = |args: Vec<String>, needle: &str| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        fails_with(&a, needle);
    };
    check(with(base("10.7:10.0", "5"), &[]), "reversed");
    check(with(base("10.0:10.0", "5"), &[]), "empty");
    check(with(base("10.0:10.7", "0"), &[]), "at least 1");
    check(with(base("10.0", "5"), &[]), "not a range");
    check(with(base("10.0:abc", "5"), &[]), "not a number");
    check(
        with(base("10.0:10.7", "5"), &["--transient", "-5"]),
        "not negative",
    );
    check(
        with(base("10.0:10.7", "5"), &["--record", "0"]),
        "at least 1",
    );
    // A negative number as a separate argument reaches the value check (not "unexpected
    // argument"); a missing value is still reported as missing.
    check(with(base("10.0:10.7", "-5"), &[]), "invalid digit");
    check(
        with(base("10.0:10.7", "5"), &["--record", "-5"]),
        "invalid digit",
    );
    fails_with(
        &["sweep", "--speed", "--points", "5", "--out", out],
        "a value is required for '--speed",
    );
    check(
        with(base("10.0:10.7", "5"), &["--threads", "100000"]),
        "at most 1024",
    );
    // A relative tolerance of 1 or more allows errors as large as the solution.
    for rtol in ["1", "2.5"] {
        check(
            with(base("10.0:10.7", "5"), &["--rtol", rtol]),
            "must be below 1",
        );
    }
    check(
        with(base("10.0:10.7", "5"), &["--plot", "x.pdf"]),
        ".png or .svg",
    );
    check(
        with(base("10.0:10.7", "5"), &["--direction", "sideways"]),
        "up, down or both",
    );
    // Unwritable output paths: a missing folder, and a file used as a folder.
    let tiny = |out: &Path| {
        words(
            "sweep --speed 10:10.1 --points 2 --quiet --out",
            &[out.to_str().unwrap()],
        )
    };
    let missing = dir.join("no-such-folder").join("s.csv");
    fails_with(&tiny(&missing), "does not exist");
    let blocker = dir.join("file");
    std::fs::write(&blocker, b"x").unwrap();
    let under = blocker.join("s.csv");
    fails_with(&tiny(&under), "s.csv");
    fails_with(&tiny(&dir), "is a folder");
    // Nothing was computed or left behind.
    assert!(!Path::new(out).exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Speeds whose integration fails are written as `failed` and counted in the summary line; a
/// sweep in which every speed failed exits non-zero with the first reason.
#[test]
fn failed_speeds_are_counted_in_the_summary() {
    let dir = scratch("failed");
    let out = dir.join("f.csv");
    let o = run(&words(
        "sweep --speed 10:11 --points 2 --max-steps 10 --quiet --out",
        &[out.to_str().unwrap()],
    ));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && stderr.contains("every one of the 2 speeds failed; the first, at V = 10 m/s:")
            && stderr.contains("maximum number of steps (10) reached"),
        "{stderr}"
    );
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("2 speeds (2 computed, 0 resumed)")
            && stdout.contains(" threads: 2 failed (see the classes file)"),
        "{stdout}"
    );
    let classes = std::fs::read_to_string(dir.join("f.classes.csv")).unwrap();
    assert_eq!(classes.matches(",failed,").count(), 2, "{classes}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn section_and_return_map_reject_bad_input() {
    let dir = scratch("bad-section");
    let out = dir.join("x.csv");
    let out = out.to_str().unwrap();
    for cmd in ["section", "return-map"] {
        fails_with(
            &[cmd, "--speed", "37", "--points", "0", "--out", out],
            "at least 1",
        );
        fails_with(
            &[cmd, "--speed", "37", "--transient", "-1", "--out", out],
            "not negative",
        );
        fails_with(&[cmd, "--speed=-3", "--out", out], "positive");
        fails_with(&[cmd, "--speed", "-3", "--out", out], "positive");
        fails_with(
            &[cmd, "--speed", "37", "--rtol", "1", "--out", out],
            "must be below 1",
        );
        fails_with(
            &[
                cmd,
                "--speed",
                "37",
                "--out",
                "/nonexistent-folder-hunting/x.csv",
            ],
            "does not exist",
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn section_and_return_map_write_their_columns() {
    let dir = scratch("section");
    let sec = dir.join("sec.csv");
    let o = run(&words(
        "section --speed 25 --points 20 --transient 100 --out",
        &[sec.to_str().unwrap()],
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&sec).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x1,x3,x4,direction,t,n,contacts"));
    let rows: Vec<&str> = lines.collect();
    assert!(rows.iter().any(|l| l.contains(",max,")) && rows.iter().any(|l| l.contains(",min,")));
    let map = dir.join("map.csv");
    let o = run(&words(
        "return-map --speed 10.125 --points 50 --transient 300 --out",
        &[map.to_str().unwrap()],
    ));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&map).unwrap();
    assert!(text.starts_with("x1_n,x1_next,contacts,interval,n,t_n\n"));
    assert_eq!(text.lines().count(), 51);
    assert!(text.contains(",I5,") || text.contains(",I3,"));
    let _ = std::fs::remove_dir_all(&dir);
}

fn sweep_args(out: &Path) -> Vec<String> {
    words(
        "sweep --speed 10.3:10.7 --points 24 --transient 150 --record 40 --direction both \
         --chunk-len 4 --threads 1 --quiet --out",
        &[out.to_str().unwrap()],
    )
}

/// Complete result lines in the journal (a line being written may be cut short).
fn journal_lines(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .map(|t| {
            t.split_inclusive('\n')
                .filter(|l| (l.starts_with("S ") || l.starts_with("F ")) && l.ends_with(" E\n"))
                .count()
        })
        .unwrap_or(0)
}

/// A sweep killed (SIGKILL) after a few speeds and run again with the same arguments resumes
/// from its journal and writes the same CSV files, byte for byte, as an uninterrupted run.
#[test]
fn killed_sweep_resumes_to_the_same_csv() {
    let dir = scratch("kill");
    let whole = dir.join("whole.csv");
    let o = bin().args(sweep_args(&whole)).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let cut = dir.join("cut.csv");
    let journal = dir.join("cut.csv.journal");
    let mut child = bin()
        .args(sweep_args(&cut))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    while journal_lines(&journal) < 3 {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no progress in the journal"
        );
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the sweep ended ({status}) before it could be killed; make it longer");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let done = journal_lines(&journal);
    assert!((3..48).contains(&done), "{done} speeds in the journal");
    assert!(
        !cut.exists(),
        "the CSV must appear only when the sweep is complete"
    );

    let o = bin().args(sweep_args(&cut)).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains(&format!("{} resumed", done)), "{stdout}");
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&cut).unwrap(),
        "returns differ"
    );
    assert_eq!(
        std::fs::read(dir.join("whole.classes.csv")).unwrap(),
        std::fs::read(dir.join("cut.classes.csv")).unwrap(),
        "classifications differ"
    );
    assert!(!journal.exists(), "journal left after completion");
    let _ = std::fs::remove_dir_all(&dir);
}
