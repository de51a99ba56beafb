//! The real `hunting` binary on `study`: a study split in 3 shards and merged (`hunting
//! merge`) gives the same bytes as one run, a killed shard resumes from its part, `merge`
//! refuses missing and duplicated parts and parts of another spec, and a spec error names its
//! field.

mod common;

use std::path::{Path, PathBuf};

use common::{fails_with, ok, words};

/// A fresh scratch folder of this test file.
fn scratch(name: &str) -> PathBuf {
    common::scratch("cli-study", name)
}

/// `hunting study SPEC --out OUT --quiet`, expected to succeed: its summary.
fn study(spec: &Path, out: &Path) -> String {
    ok(&words(
        "study",
        &[
            spec.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    ))
}

/// A Saltelli study of V_L (the Hopf point only: milliseconds per sample) in k2, lambda, G.
fn spec(dir: &Path, seed: u64) -> PathBuf {
    let text = format!(
        r#"quantities = ["V_L", "hopf_period"]
[design]
kind = "saltelli"
samples = 8
seed = {seed}
[statistics]
bootstrap = 200
[[parameter]]
name = "k2"
distribution = "uniform"
low = 0.0
high = 1.0e5
[[parameter]]
name = "lambda"
distribution = "normal"
mean = 0.05
sd = 0.005
[[parameter]]
name = "G"
distribution = "log-uniform"
low = 6.5e8
high = 1.0e9
"#
    );
    let path = dir.join(format!("spec-{seed}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

/// Every file of a folder, by name.
fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

fn part(out: &Path, k: usize, n: usize) -> PathBuf {
    PathBuf::from(format!("{}.part-{k}-of-{n}", out.display()))
}

#[test]
fn three_shards_merged_equal_one_run_byte_for_byte() {
    let dir = scratch("shards");
    let spec = spec(&dir, 7);
    let s = spec.to_str().unwrap();
    let one = dir.join("one");
    ok(&["study", s, "--out", one.to_str().unwrap(), "--quiet"]);
    assert!(
        !part(&one, 1, 1).exists(),
        "the single run's part is removed"
    );
    let split = dir.join("split");
    let sp = split.to_str().unwrap();
    for k in 1..=3 {
        ok(&[
            "study",
            s,
            "--out",
            sp,
            "--shard",
            &format!("{k}/3"),
            "--quiet",
            "--threads",
            "1",
        ]);
    }
    // A killed shard: its part cut inside its last row, then resumed, gives the same rows.
    let p2 = part(&split, 2, 3);
    let whole = std::fs::read_to_string(&p2).unwrap();
    let rows = |t: &str| {
        let mut r: Vec<String> = t
            .lines()
            .filter(|l| l.starts_with("R "))
            .map(String::from)
            .collect();
        r.sort();
        r
    };
    let last_row = whole.rfind("\nR ").unwrap() + 1;
    std::fs::write(&p2, &whole[..last_row + 20]).unwrap();
    ok(&["study", s, "--out", sp, "--shard", "2/3", "--quiet"]);
    assert_eq!(rows(&std::fs::read_to_string(&p2).unwrap()), rows(&whole));
    let parts: Vec<String> = (1..=3)
        .map(|k| part(&split, k, 3).display().to_string())
        .collect();
    ok(&["merge", &parts[2], &parts[0], &parts[1]]);
    let (a, b) = (files(&one), files(&split));
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (fa, fb) in a.iter().zip(&b) {
        assert!(
            fa.1 == fb.1,
            "{} differs between the single run and the merged shards",
            fa.0
        );
    }
    let names: Vec<&str> = a.iter().map(|f| f.0.as_str()).collect();
    for want in [
        "samples.csv",
        "summary.json",
        "summary.md",
        "sobol.csv",
        "histogram-V_L.svg",
        "sobol-V_L.svg",
        "scatter-V_L-k2.svg",
    ] {
        assert!(names.contains(&want), "{want} not in {names:?}");
    }
    let csv =
        String::from_utf8_lossy(&a.iter().find(|f| f.0 == "samples.csv").unwrap().1).into_owned();
    assert_eq!(csv.lines().count(), 1 + 8 * 5);
    assert!(
        csv.starts_with("index,block,k2,lambda,G,V_L,hopf_period,status,reason\n"),
        "{csv}"
    );
    assert!(csv.lines().skip(1).all(|l| l.contains(",ok,")), "{csv}");
}

#[test]
fn merge_refuses_missing_duplicated_and_foreign_parts() {
    let dir = scratch("refuse");
    let s7 = spec(&dir, 7);
    let s8 = spec(&dir, 8);
    let (st, st8) = (dir.join("st"), dir.join("st8"));
    let o = st.to_str().unwrap();
    ok(&[
        "study",
        s7.to_str().unwrap(),
        "--out",
        o,
        "--shard",
        "1/3",
        "--quiet",
    ]);
    let p1 = part(&st, 1, 3).display().to_string();
    fails_with(&["merge", &p1], "2 of 3 shards missing");
    fails_with(&["merge", &p1], "st.part-3-of-3");
    fails_with(&["merge", &p1, &p1], "both shard 1/3");
    // Parts of another spec (another seed) are not merged with these, nor resumed.
    for k in [2, 3] {
        ok(&[
            "study",
            s8.to_str().unwrap(),
            "--out",
            st8.to_str().unwrap(),
            "--shard",
            &format!("{k}/3"),
            "--quiet",
        ]);
    }
    let (q2, q3) = (
        part(&st8, 2, 3).display().to_string(),
        part(&st8, 3, 3).display().to_string(),
    );
    fails_with(&["merge", &p1, &q2, &q3], "different inputs");
    fails_with(
        &[
            "study",
            s8.to_str().unwrap(),
            "--out",
            o,
            "--shard",
            "1/3",
            "--quiet",
        ],
        "other arguments",
    );
    fails_with(
        &["study", s7.to_str().unwrap(), "--out", o, "--shard", "0/3"],
        "between 1 and N",
    );
    let bad = dir.join("bad.toml");
    let spoilt = |from: &str, to: &str| {
        let text = std::fs::read_to_string(&s7).unwrap().replace(from, to);
        std::fs::write(&bad, text).unwrap();
    };
    spoilt("high = 1.0e9", "high = 1.0e8");
    fails_with(
        &["study", bad.to_str().unwrap(), "--out", o],
        "parameter[2] (G).high",
    );
    spoilt("\"k2\"", "\"k22\"");
    fails_with(
        &["study", bad.to_str().unwrap(), "--out", o],
        "parameter[0].name",
    );
}

#[test]
fn a_study_of_the_nonlinear_critical_speed() {
    // Four Sobol points of V_NL (the periodic branch of each: about a second each).
    let dir = scratch("vnl");
    let spec = dir.join("vnl.toml");
    std::fs::write(
        &spec,
        "quantities = [\"V_L\", \"V_NL\", \"width\"]\n[design]\nkind = \"sobol\"\nsamples = 4\n[[parameter]]\nname = \"k2\"\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 1.0e5\n",
    )
    .unwrap();
    let out = dir.join("out");
    let summary = study(&spec, &out);
    assert!(summary.contains("| V_NL [m/s] | 4 |"), "{summary}");
    let csv = std::fs::read_to_string(out.join("samples.csv")).unwrap();
    for l in csv.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        assert_eq!(f[6], "ok", "{l}");
        let (vl, vnl, w): (f64, f64, f64) = (
            f[3].parse().unwrap(),
            f[4].parse().unwrap(),
            f[5].parse().unwrap(),
        );
        assert!(vnl <= vl && w == vl - vnl, "{l}");
    }
    assert!(out.join("histogram-V_NL.svg").exists() && out.join("scatter-V_NL-k2.svg").exists());
}

/// The acceptance study: examples/study-k2-lambda-G.toml, 320 evaluations of V_L and V_NL.
/// Run with `cargo test -p hunting-cli --test study_cli -- --ignored` (minutes).
#[test]
#[ignore]
fn the_example_study_runs() {
    let dir = scratch("example");
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/study-k2-lambda-G.toml");
    let out = dir.join("out");
    let summary = study(&spec, &out);
    println!("{summary}");
    assert!(out.join("sobol.csv").exists());
}
