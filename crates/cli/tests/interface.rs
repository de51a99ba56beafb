//! The interface contract of every subcommand: `--json` prints one summary of the documented
//! schema (docs/outputs.md, "The JSON summary"), on tiny inputs; the files it lists exist;
//! `--version` names the commit; completions and man pages are generated.

mod common;

use std::path::{Path, PathBuf};

use common::{hunting, words};
use serde_json::Value;

/// A fresh scratch folder of this test file.
fn scratch(name: &str) -> PathBuf {
    common::scratch("iface", name)
}

/// The subcommands `hunting --help` lists (without `help`).
fn subcommands() -> Vec<String> {
    let o = hunting(&["--help"]);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    text.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .map(String::from)
        .collect()
}

/// Tiny runs of every command except `reproduce` (minutes even with --quick; the ignored
/// test below runs it).
fn tiny_runs(d: &Path) -> Vec<(&'static str, Vec<String>)> {
    let p = |name: &str| d.join(name).to_str().unwrap().to_string();
    let s = |line: &str| words(line, &[]);
    let with = |mut v: Vec<String>, extra: Vec<String>| {
        v.extend(extra);
        v
    };
    let sharded = words(
        "--speed 10.3:10.4 --points 2 --transient 20 --quiet --no-fsync",
        &[&p("sharded.csv")],
    );
    vec![
        (
            "simulate",
            with(
                s("--speed 12 --duration 1 --every 0.1"),
                vec!["--out".into(), p("ts.csv"), "--plot".into(), p("ts.svg")],
            ),
        ),
        ("eigen", s("--speed 12")),
        ("hopf", vec![]),
        ("params", s("--set k0=1e6")),
        ("symbolic", vec![]),
        (
            "follow",
            with(s("--to 10.057 --out"), vec![p("follow.json")]),
        ),
        ("critical", s("--no-search --no-ramp --no-convergence")),
        (
            "lyapunov",
            s("--speed 37 --transient 10 --align 5 --duration 20"),
        ),
        (
            "sweep",
            with(
                s("--speed 10.3:10.4 --points 2 --transient 20 --record 10 --quiet --out"),
                vec![p("sweep.csv")],
            ),
        ),
        (
            "section",
            with(
                s("--speed 25 --points 5 --transient 10 --out"),
                vec![p("section.csv")],
            ),
        ),
        (
            "return-map",
            with(
                s("--speed 10.125 --points 5 --transient 10"),
                vec!["--out".into(), p("return.csv")],
            ),
        ),
        (
            "map",
            with(
                s(
                    "--speed 9:10.6 --points 2 --vary k2=0:2000 --vary-points 2 --transient 30 --window 12 --quiet --out",
                ),
                vec![p("map")],
            ),
        ),
        // Two shards of a sweep, then their merge: the sharded path and `merge` each give
        // one summary.
        (
            "sweep",
            with(
                sharded[..8].to_vec(),
                words("--shard 1/2 --out", &[&sharded[8]]),
            ),
        ),
        (
            "sweep",
            with(
                sharded[..8].to_vec(),
                words("--shard 2/2 --out", &[&sharded[8]]),
            ),
        ),
        (
            "merge",
            vec![
                format!("{}.part-1-of-2", sharded[8]),
                format!("{}.part-2-of-2", sharded[8]),
            ],
        ),
        (
            "slurm",
            with(
                words("--shards 2 --out", &[&p("job"), "--", "sweep"]),
                with(sharded[..8].to_vec(), words("--out", &[&sharded[8]])),
            ),
        ),
        ("slurm-status", vec![p("job")]),
        (
            "study",
            vec![study_spec(d), "--quiet".into(), "--out".into(), p("study")],
        ),
        ("completions", s("bash")),
        ("man", with(s("--out"), vec![p("man")])),
    ]
}

/// A study of four Monte Carlo samples of V_L (milliseconds), its spec written into `d`.
fn study_spec(d: &Path) -> String {
    let spec = d.join("study.toml");
    std::fs::write(
        &spec,
        "quantities = [\"V_L\"]\n[design]\nkind = \"monte-carlo\"\nsamples = 4\n[[parameter]]\nname = \"k2\"\ndistribution = \"uniform\"\nlow = 0.0\nhigh = 1.0e5\n",
    )
    .unwrap();
    spec.to_str().unwrap().to_string()
}

/// Checks `v` against the summary schema of docs/outputs.md and returns its `result`.
fn check_summary(command: &str, v: &Value) -> Value {
    let keys: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
    let mut want = vec![
        "command",
        "command_line",
        "commit",
        "inputs",
        "outputs",
        "result",
        "schema",
        "timings",
        "version",
        "warnings",
    ];
    want.sort_unstable();
    let mut keys = keys;
    keys.sort_unstable();
    assert_eq!(keys, want, "{command}: summary fields");
    assert_eq!(v["schema"], "hunting-summary/1");
    assert_eq!(v["command"], command);
    assert!(v["command_line"].as_str().unwrap().starts_with("hunting "));
    assert!(!v["commit"].as_str().unwrap().is_empty());
    let args = v["inputs"]["arguments"].as_object().unwrap();
    for (k, vals) in args {
        assert!(!k.contains('_'), "{command}: argument {k} spelt with _");
        assert!(vals.as_array().unwrap().iter().all(Value::is_string));
    }
    let model = &v["inputs"]["model"];
    if !model.is_null() {
        for k in ["name", "creep", "flange", "set", "parameters"] {
            assert!(model.get(k).is_some(), "{command}: inputs.model.{k}");
        }
        assert!(model["parameters"].is_object(), "{command}: {model}");
    }
    for f in v["outputs"].as_array().unwrap() {
        let path = Path::new(f["path"].as_str().unwrap());
        assert!(
            path.is_file(),
            "{command}: listed output {path:?} is missing"
        );
        assert_eq!(
            f["bytes"].as_u64(),
            Some(std::fs::metadata(path).unwrap().len())
        );
        assert!(f["format"].is_string());
    }
    assert!(v["timings"]["wall_s"].as_f64().unwrap() >= 0.0);
    assert!(v["timings"]["started"].as_str().unwrap().ends_with('Z'));
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .all(Value::is_string)
    );
    assert!(v["result"].is_object(), "{command}: result {}", v["result"]);
    v["result"].clone()
}

#[test]
fn every_command_prints_one_summary_with_json() {
    let d = scratch("json");
    let runs = tiny_runs(&d);
    let covered: Vec<&str> = runs.iter().map(|(c, _)| *c).chain(["reproduce"]).collect();
    for c in subcommands() {
        assert!(covered.contains(&c.as_str()), "no --json run of `{c}` here");
    }
    for (command, args) in &runs {
        // `--json` after the command's arguments, except for `slurm`, whose trailing
        // arguments are the command it shards: there it goes before the command's name.
        let mut a: Vec<&str> = vec![command];
        a.extend(args.iter().map(String::as_str));
        if *command == "slurm" {
            a.insert(0, "--json");
        } else {
            a.push("--json");
        }
        let o = hunting(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{a:?}: {err}");
        let v: Value = serde_json::from_slice(&o.stdout)
            .unwrap_or_else(|e| panic!("{a:?}: stdout is not one JSON object ({e})"));
        let result = check_summary(command, &v);
        let outputs: Vec<&str> = v["outputs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["path"].as_str().unwrap())
            .collect();
        // Every data file given as an argument is listed, with its sidecar.
        for f in [
            "ts.csv",
            "sweep.csv",
            "section.csv",
            "return.csv",
            "follow.json",
        ] {
            let path = d.join(f);
            if args.contains(&path.to_str().unwrap().to_string()) {
                assert!(
                    outputs.contains(&path.to_str().unwrap()),
                    "{command}: {outputs:?}"
                );
                let side = format!("{}.json", path.display());
                assert!(outputs.contains(&side.as_str()), "{command}: {outputs:?}");
            }
        }
        match *command {
            "hopf" => assert!(result["value"].as_f64().unwrap() > 10.0),
            // A shard's summary counts its own part, the whole sweep is the merge's.
            "sweep" if !args.iter().any(|a| a == "--shard") => {
                assert_eq!(result["speeds"], 2)
            }
            "params" => assert!(v["inputs"]["model"]["parameters"]["k0"] == 1e6),
            _ => {}
        }
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn version_names_the_commit_and_generators_work() {
    let o = hunting(&["--version"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.starts_with(&format!("hunting {} (commit ", env!("CARGO_PKG_VERSION"))),
        "{text}"
    );
    for shell in ["bash", "zsh", "fish"] {
        let o = hunting(&["completions", shell]);
        assert!(o.status.success());
        let script = String::from_utf8_lossy(&o.stdout);
        // Every command and a nested option are completed.
        assert!(
            script.contains("return-map") && script.contains("chunk-len"),
            "{shell}"
        );
    }
    let d = scratch("man");
    let o = hunting(&["man", "--out", d.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(d.join("hunting-sweep.1")).unwrap();
    assert!(page.starts_with(".ie") || page.contains(".TH"), "{page}");
    assert!(page.contains("chunk"), "the sweep page lists its options");
    assert!(d.join("hunting.1").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

/// `reproduce --quick --json`: the summary of the whole report.
/// `cargo test -p hunting-cli --test interface -- --ignored` (about two minutes).
#[test]
#[ignore = "runs the quick reproduction (minutes)"]
fn reproduce_prints_one_summary_with_json() {
    let d = scratch("reproduce");
    let o = hunting(&[
        "reproduce",
        "--quick",
        "--json",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let result = check_summary("reproduce", &v);
    assert!(result["stages"].as_array().unwrap().len() > 5);
    let _ = std::fs::remove_dir_all(&d);
}

/// The column names docs/outputs.md gives under the heading that contains `key`: the
/// backticked names in the first cell of its table rows.
fn documented_columns(doc: &str, key: &str) -> Vec<String> {
    let mut lines = doc
        .lines()
        .skip_while(|l| !(l.starts_with("### ") && l.contains(key)));
    assert!(
        lines.next().is_some(),
        "docs/outputs.md has no section for {key}"
    );
    let mut names = Vec::new();
    for l in lines.take_while(|l| !l.starts_with("## ") && !l.starts_with("### ")) {
        let Some(first) = l.strip_prefix("| ").and_then(|r| r.split(" | ").next()) else {
            continue;
        };
        names.extend(first.split('`').skip(1).step_by(2).map(String::from));
    }
    names
}

/// docs/outputs.md names every column of every CSV the commands write (the wheelset's).
#[test]
fn outputs_doc_names_every_column() {
    let doc = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/outputs.md"
    ))
    .expect("docs/outputs.md");
    let d = scratch("columns");
    let p = |name: &str| d.join(name).to_str().unwrap().to_string();
    let mut runs = tiny_runs(&d);
    runs.retain(|(c, _)| ["simulate", "sweep", "section", "return-map", "map"].contains(c));
    runs.push((
        "follow",
        vec![
            "--to".into(),
            "10.057".into(),
            "--out".into(),
            p("f.json"),
            "--csv".into(),
            p("follow"),
        ],
    ));
    runs.push(("symbolic", vec!["--csv".into(), p("table.csv")]));
    let scan = [
        "--speed",
        "37:38",
        "--points",
        "2",
        "--transient",
        "10",
        "--align",
        "5",
        "--duration",
        "20",
        "--out",
    ];
    runs.push((
        "lyapunov",
        scan.iter()
            .map(|s| s.to_string())
            .chain([p("scan.csv")])
            .collect(),
    ));
    let curve = [
        "--vary",
        "k2=0:1e4",
        "--at",
        "1e3",
        "--samples",
        "0",
        "--csv",
    ];
    runs.push((
        "critical",
        curve
            .iter()
            .map(|s| s.to_string())
            .chain([p("curve")])
            .collect(),
    ));
    for (command, args) in &runs {
        let mut a: Vec<&str> = vec![command];
        a.extend(args.iter().map(String::as_str));
        let o = hunting(&a);
        assert!(
            o.status.success(),
            "{a:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let files = [
        ("ts.csv", "hunting simulate --out"),
        ("sweep.csv", "hunting sweep --out"),
        ("sweep.classes.csv", "hunting sweep --classes"),
        ("section.csv", "hunting section --out"),
        ("return.csv", "hunting return-map --out"),
        ("map/map.csv", "hunting map --out DIR"),
        ("follow/branch_00.csv", "DIR/branch_NN.csv"),
        ("follow/special.csv", "DIR/special.csv"),
        ("table.csv", "hunting symbolic --csv"),
        ("scan.csv", "hunting lyapunov --speed A:B"),
        ("curve/hopf_curve.csv", "DIR/hopf_curve.csv"),
        ("curve/nonlinear.csv", "DIR/nonlinear.csv"),
    ];
    for (file, key) in files {
        let text = std::fs::read_to_string(d.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        let documented = documented_columns(&doc, key);
        for column in text.lines().next().unwrap().split(',') {
            assert!(
                documented.iter().any(|c| c == column),
                "{file}: column `{column}` is not in docs/outputs.md under {key} ({documented:?})"
            );
            assert_ne!(column, "return", "a Python keyword as a column name");
        }
        // One spelling of missing values, booleans as words, no yes/no.
        for row in text.lines().skip(1) {
            let cells: Vec<&str> = row.split(',').collect();
            assert!(
                !cells.iter().any(|c| *c == "yes" || *c == "no"),
                "{file}: {row}"
            );
        }
    }
    let special = std::fs::read_to_string(d.join("follow/special.csv")).unwrap();
    let rows: Vec<&str> = special.lines().skip(1).collect();
    let mut unique = rows.clone();
    unique.dedup();
    assert_eq!(rows, unique, "a special point listed twice");
    assert!(rows.iter().any(|r| r.starts_with("grazing,")), "{special}");
    let _ = std::fs::remove_dir_all(&d);
}

/// The error contract: outputs checked before any work, a suggestion for a misspelt
/// parameter, every error said once, the exit codes of the README.
#[test]
fn errors_come_first_once_and_with_a_suggestion() {
    let d = scratch("errors");
    let csv = d.join("a.csv");
    let jpg = d.join("a.jpg");
    let (c, j) = (csv.to_str().unwrap(), jpg.to_str().unwrap());
    for args in [
        vec![
            "simulate",
            "--speed",
            "12",
            "--duration",
            "1",
            "--out",
            c,
            "--plot",
            j,
        ],
        vec![
            "lyapunov", "--speed", "37:38", "--points", "2", "--out", c, "--plot", j,
        ],
        vec!["follow", "--to", "10.057", "--out", c, "--plot", j],
        vec![
            "sweep", "--speed", "10:10.1", "--points", "2", "--out", c, "--plot", j,
        ],
    ] {
        common::fails_with(&args, ".png or .svg");
        assert!(
            !csv.exists(),
            "{args:?} wrote {c} before rejecting the plot"
        );
    }
    common::fails_with(&["eigen", "--set", "k00=1"], "did you mean `k0`?");
    common::fails_with(&["hopf", "--set", "m=1e300"], "undecided");
    let o = hunting(&["hopf", "--set", "m=1e300"]);
    assert!(!String::from_utf8_lossy(&o.stderr).contains("already unstable"));
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        hunting(&["hopf", "--no-such-option"]).status.code(),
        Some(2)
    );
    let _ = std::fs::remove_dir_all(&d);
}
