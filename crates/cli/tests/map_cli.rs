//! The real `hunting map` binary: a tiny map with its files, the same CSV on 1 and 2 threads,
//! a resume from a partial journal, curves overlaid, and bad input (a clear message and a
//! non-zero exit; the valid cells of a partly invalid range kept and the others labelled).

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{hunting as run, words};

/// A fresh scratch folder of this test file.
fn scratch(name: &str) -> PathBuf {
    common::scratch("cli-map", name)
}

/// A 3 x 3 map over V in [9, 10.6] and k2 in [0, 2000] N/m, 60 s transient, into `out`.
fn tiny(out: &Path, extra: &[&str]) -> Output {
    let mut a = words(
        "map --speed 9:10.6 --points 3 --vary k2=0:2000 --vary-points 3 --transient 60 \
         --window 12 --quiet --out",
        &[out.to_str().unwrap()],
    );
    a.extend(extra.iter().map(|s| s.to_string()));
    run(&a)
}

fn ok(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "failed:\n{err}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn fails_with(o: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "succeeded");
    assert!(
        err.contains(needle),
        "stderr does not mention {needle:?}:\n{err}"
    );
    assert!(!err.contains("panicked"), "panicked:\n{err}");
}

#[test]
fn tiny_map_files_threads_and_resume() {
    let dir = scratch("tiny");
    let (a, b, c) = (dir.join("one"), dir.join("two"), dir.join("resumed"));
    let out = ok(&tiny(&a, &["--threads", "1"]));
    assert!(out.contains("9 cells (9 computed, 0 resumed)"), "{out}");
    ok(&tiny(&b, &["--threads", "2"]));
    let csv = |d: &Path| std::fs::read(d.join("map.csv")).unwrap();
    assert_eq!(csv(&a), csv(&b), "the CSV depends on the thread count");
    for f in [
        "map.csv.json",
        "summary.json",
        "map.png",
        "map.svg",
        "map.svg.json",
    ] {
        assert!(a.join(f).exists(), "{f} missing");
    }
    assert!(
        !a.join("map.journal").exists(),
        "the journal was not removed"
    );
    let text = String::from_utf8(csv(&a)).unwrap();
    let first = text.lines().nth(1).unwrap();
    assert!(first.starts_with("9,0,trivial,"), "{first}");

    // A partial journal (4 of 9 cells and a line cut short by a kill): the rest is computed.
    let journal = journal_of(&dir, 4);
    std::fs::create_dir_all(&c).unwrap();
    std::fs::write(c.join("map.journal"), journal).unwrap();
    let o = tiny(&c, &["--threads", "2"]);
    let out = ok(&o);
    assert!(out.contains("9 cells (5 computed, 4 resumed)"), "{out}");
    assert_eq!(csv(&a), csv(&c), "the resumed map differs");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The header and the first `n` cells of the tiny map's journal, then a line cut short. The
/// journal comes from a complete run whose CSV cannot be written (a folder stands where
/// map.csv goes), so that the run fails after the cells and leaves its journal behind.
fn journal_of(dir: &Path, n: usize) -> String {
    let d = dir.join("journal-source");
    std::fs::create_dir_all(&d).unwrap();
    std::fs::create_dir_all(d.join("map.csv")).unwrap();
    let o = tiny(&d, &["--threads", "1"]);
    assert!(!o.status.success());
    let text = std::fs::read_to_string(d.join("map.journal")).unwrap();
    let mut lines = text.split_inclusive('\n');
    let mut out: String = lines.by_ref().take(2).collect();
    out.extend(lines.take(n));
    // A line cut short by the kill.
    out.push_str("C 1 2 4");
    out
}

#[test]
fn bad_input_is_refused_or_labelled() {
    let dir = scratch("bad");
    let out = dir.join("m");
    let o = out.to_str().unwrap();
    let base = [
        "map",
        "--speed",
        "9:10",
        "--points",
        "2",
        "--vary-points",
        "2",
        "--transient",
        "10",
        "--quiet",
        "--out",
        o,
    ];
    let with = |vary: &str| {
        let mut a: Vec<&str> = base.to_vec();
        a.extend(["--vary", vary]);
        run(&a)
    };
    fails_with(&with("k9=0:1"), "unknown parameter `k9`");
    fails_with(&with("k2=5:5"), "empty");
    fails_with(&with("k2"), "NAME=LO:HI");
    let mut a: Vec<&str> = base.to_vec();
    a.extend(["--vary", "k2=0:1", "--curves", "/nonexistent-hunting-dir"]);
    fails_with(&run(&a), "none of hopf_curve.csv");
    // A mass range through zero: an error after the files, the invalid cells labelled.
    fails_with(&with("m=-1000:1022"), "2 of 4 cells failed");
    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 4);
    assert!(
        rows[0].contains(",failed,") && rows[0].contains("`m`"),
        "{}",
        rows[0]
    );
    assert!(rows[2].starts_with("9,1022,trivial,"), "{}", rows[2]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn curves_are_read_and_compared() {
    let dir = scratch("curves");
    let cdir = dir.join("curves");
    std::fs::create_dir_all(&cdir).unwrap();
    // A made-up Hopf curve at V = 10.05 m/s (about the default's) over the k2 range.
    std::fs::write(
        cdir.join("hopf_curve.csv"),
        "parameter,V_L,omega\n0,10.05,4.1\n2000,10.06,4.1\n",
    )
    .unwrap();
    let out = dir.join("m");
    let text = ok(&tiny(&out, &["--curves", cdir.to_str().unwrap(), "--json"]));
    let v: serde_json::Value =
        serde_json::from_str::<serde_json::Value>(&text).unwrap()["result"].clone();
    let g = &v["agreement"][0];
    assert_eq!(g["disturbance"], "small");
    assert!(g["boundary_cells"].as_u64().unwrap() > 0, "{g}");
    let svg = std::fs::read_to_string(out.join("map.svg")).unwrap();
    assert!(svg.contains("V_L (Hopf curve)"));
    let _ = std::fs::remove_dir_all(&dir);
}
