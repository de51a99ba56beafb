//! The model layer from the command line: every model command runs with `--model bogie`
//! (short runs), names the bogie's coordinates in its headers and says that the bogie is a
//! reconstruction; `--x0` is read against the model's coordinates; `--creep linear` and
//! `--set-name` choose the laws and the parameter set.
//!
//! The wheelset's outputs unchanged by the model layer are checked outside the test suite by
//! diffing `hunting reproduce --quick` before and after (see the report of the change).

mod common;

use common::{fails_with, ok, temp_in, words};

fn temp(name: &str) -> String {
    temp_in("model-cli", name).to_str().unwrap().to_string()
}

/// The first line of a file.
fn header(path: &str) -> String {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .next()
        .unwrap_or_default()
        .to_string()
}

/// The provenance sidecar of `path` says that the bogie is a reconstruction and names its set.
fn says_reconstruction(path: &str, set: &str) {
    let text = std::fs::read_to_string(format!("{path}.json")).unwrap();
    assert!(text.contains("reconstruction"), "{path}.json: {text}");
    assert!(
        text.contains(&format!("parameter set {set}")),
        "{path}.json"
    );
    assert!(text.contains("\"model\": \"bogie\""), "{path}.json");
}

const BOGIE_STATES: &str = "q1,q2,q3,q4,q5,q6,q7,dq1,dq2,dq3,dq4,dq5,dq6,dq7";

#[test]
fn params_prints_each_set_and_says_reconstruction() {
    let l = ok(&["params", "--model", "bogie"]);
    assert!(
        l.contains("reconstruction") && l.contains("parameter set L"),
        "{l}"
    );
    let s = ok(&["params", "--model", "bogie", "--set-name", "S"]);
    assert!(s.contains("parameter set S"), "{s}");
    assert_ne!(l, s);
    // The printed file reads back, onto any set, to the same values.
    let file = temp("bogie_S.toml");
    std::fs::write(&file, &s).unwrap();
    let back = ok(&["params", "--model", "bogie", "--params", &file]);
    assert_eq!(back, s);
    let json = ok(&["params", "--model", "bogie", "--set", "k_py=4e5", "--json"]);
    assert!(
        json.contains("k_py changed") && json.contains("400000"),
        "{json}"
    );
    fails_with(
        &["params", "--model", "bogie", "--set-name", "Q"],
        "L, M and S",
    );
    fails_with(&["params", "--set-name", "L"], "no named parameter sets");
}

#[test]
fn eigen_and_hopf_run_for_the_bogie() {
    let e = ok(&["eigen", "--model", "bogie", "--speed", "30"]);
    assert_eq!(e.matches("[1/s]").count(), 14, "{e}");
    assert!(e.contains("reconstruction"), "{e}");
    let h = ok(&[
        "hopf", "--model", "bogie", "--from", "10", "--to", "60", "--tol", "1e-6",
    ]);
    assert!(h.contains("Hopf point: V = ") && h.contains("mph"), "{h}");
    // The linear creep law is the linearisation of Vermeulen-Johnson at zero creepage: the
    // same Hopf point.
    let lin = ok(&[
        "hopf", "--model", "bogie", "--creep", "linear", "--from", "10", "--to", "60", "--tol",
        "1e-6",
    ]);
    assert!(lin.contains("creep law: linear"), "{lin}");
    let v = |s: &str| {
        s.split("V = ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .to_string()
    };
    assert_eq!(v(&h), v(&lin));
}

#[test]
fn simulate_names_the_bogie_coordinates() {
    let out = temp("sim.csv");
    let s = ok(&[
        "simulate",
        "--model",
        "bogie",
        "--duration",
        "0.5",
        "--x0",
        "q1=0.005",
        "--out",
        &out,
    ]);
    assert!(s.contains("reconstruction"), "{s}");
    assert_eq!(header(&out), format!("t,{BOGIE_STATES}"));
    says_reconstruction(&out, "L");
    let second = std::fs::read_to_string(&out).unwrap();
    let first_row = second.lines().nth(1).unwrap();
    assert_eq!(first_row, "0,0.005,0,0,0,0,0,0,0,0,0,0,0,0,0");
    // Fourteen numbers work too, and give the same run.
    let out2 = temp("sim2.csv");
    ok(&[
        "simulate",
        "--model",
        "bogie",
        "--set-name",
        "M",
        "--duration",
        "0.5",
        "--x0",
        "0.005,0,0,0,0,0,0,0,0,0,0,0,0,0",
        "--out",
        &out2,
    ]);
    says_reconstruction(&out2, "M");
    // The wheelset keeps its header.
    let w = temp("simw.csv");
    ok(&[
        "simulate",
        "--duration",
        "0.5",
        "--x0",
        "x1=0.001",
        "--out",
        &w,
    ]);
    assert_eq!(header(&w), "t,x1,x2,x3,x4");
}

#[test]
fn simulate_plot_legend_names_the_coordinate() {
    let (bogie, wheelset) = (temp("legend-bogie.svg"), temp("legend-wheelset.svg"));
    let run = |model: &str, x0: &str, plot: &str| {
        let args = [
            "simulate",
            "--model",
            model,
            "--duration",
            "0.5",
            "--x0",
            x0,
        ];
        ok(&[&args[..], &["--plot", plot]].concat());
        std::fs::read_to_string(plot).unwrap()
    };
    let b = run("bogie", "q1=0.005", &bogie);
    assert!(b.contains("q1(t)") && !b.contains("x₁(t)"));
    let w = run("wheelset", "x1=0.001", &wheelset);
    assert!(w.contains("x₁(t)"));
}

#[test]
fn wrong_start_states_are_clear_errors() {
    fails_with(
        &["simulate", "--model", "bogie", "--x0", "0.001,0,0,0"],
        &format!("the bogie has 14 states ({BOGIE_STATES}); expected 14"),
    );
    fails_with(
        &["simulate", "--x0", "0.001,0,0"],
        "the wheelset has 4 states (x1,x2,x3,x4)",
    );
    fails_with(
        &["simulate", "--model", "bogie", "--x0", "x1=0.001"],
        &format!("no coordinate 'x1'; its coordinates are {BOGIE_STATES}"),
    );
    fails_with(&["simulate", "--x0", "x1=1,x1=2"], "given twice");
    fails_with(&["simulate", "--x0", "x1=abc"], "not a number");
    fails_with(&["symbolic", "--model", "bogie"], "only the wheelset");
}

#[test]
fn section_and_return_map_use_the_leading_wheelset() {
    let sec = temp("sec.csv");
    ok(&words(
        "section --model bogie --speed 60 --points 10 --transient 10 --out",
        &[&sec],
    ));
    let h = header(&sec);
    assert!(h.starts_with("q1,q2,q3,q4,q5,q6,q7,dq2,"), "{h}");
    assert!(
        !h.contains("dq1"),
        "the section coordinate is not a column: {h}"
    );
    says_reconstruction(&sec, "L");
    let side = std::fs::read_to_string(format!("{sec}.json")).unwrap();
    assert!(side.contains("section dq1 = 0"), "{side}");
    let rm = temp("rm.csv");
    ok(&words(
        "return-map --model bogie --speed 60 --points 10 --transient 10 --out",
        &[&rm],
    ));
    assert_eq!(header(&rm), "q1_n,q1_next,contacts,interval,n,t_n");
    says_reconstruction(&rm, "L");
    fails_with(
        &[
            "section", "--model", "bogie", "--speed", "60", "--y", "x3", "--out", &sec,
        ],
        "no coordinate 'x3'",
    );
}

#[test]
fn sweep_runs_for_the_bogie() {
    let out = temp("sweep.csv");
    ok(&[
        "sweep",
        "--model",
        "bogie",
        "--speed",
        "58:60",
        "--points",
        "2",
        "--transient",
        "5",
        "--record",
        "4",
        "--quiet",
        "--out",
        &out,
    ]);
    assert!(header(&out).starts_with("speed,q1,q2,"));
    let classes = temp("sweep.classes.csv");
    assert!(header(&classes).contains("min_q1,max_q1"));
    says_reconstruction(&out, "L");
}

/// Set S hunts at 33.5 and 34 m/s on periodic orbits whose maxima repeat to 1e-13; the classifier
/// must leave out the bogie's section component `dq1` (index 7), whose round-off on the
/// section made the orbit at 34 m/s "not-periodic" while the wheelset's index 1 was left out instead.
#[test]
fn sweep_classifies_the_bogies_hunting_orbit_as_periodic() {
    let out = temp("sweep-S34.csv");
    ok(&[
        "sweep",
        "--model",
        "bogie",
        "--set-name",
        "S",
        "--speed",
        "33.5:34",
        "--points",
        "2",
        "--mode",
        "fresh",
        "--x0",
        "q1=0.005",
        "--transient",
        "1000",
        "--record",
        "300",
        "--quiet",
        "--out",
        &out,
    ]);
    let classes = std::fs::read_to_string(temp("sweep-S34.classes.csv")).unwrap();
    assert_eq!(classes.lines().count(), 3, "{classes}");
    for line in classes.lines().skip(1) {
        let row: Vec<&str> = line.split(',').collect();
        assert_eq!((row[2], row[3]), ("periodic", "1"), "{classes}");
    }
}

#[test]
fn lyapunov_runs_for_the_bogie() {
    // Below the fold of the periodic branch (about 52.9 m/s for set L): the equilibrium
    // attracts and no flange kink is crossed, so the short runs are well conditioned.
    let short = "lyapunov --model bogie --transient 1 --duration 2 --interval 0.02 --align 1";
    let s = ok(&words(&format!("{short} --speed 50"), &[]));
    assert!(s.contains("lambda14 = "), "{s}");
    let out = temp("ly.csv");
    ok(&words(
        &format!("{short} --speed 48:50 --points 2 --quiet --out"),
        &[&out],
    ));
    assert!(header(&out).contains("lambda14,stderr1,"));
    says_reconstruction(&out, "L");
}

/// The sum of the exponents of `hunting lyapunov --json` with `extra` arguments.
fn lyapunov_sum(extra: &[&str]) -> f64 {
    let mut args = vec!["lyapunov", "--model", "bogie", "--json", "--quiet"];
    args.extend_from_slice(extra);
    let v: serde_json::Value = serde_json::from_str(&ok(&args)).unwrap();
    v["result"]["spectrum"]["sum"]
        .as_f64()
        .or_else(|| v["result"]["sum"].as_f64())
        .unwrap_or_else(|| panic!("no sum in {v}"))
}

/// Regression: the default re-orthonormalisation interval was the wheelset's 1 s, over which
/// the bogie's exponents (down to about -23600/V 1/s) make the tangent vectors dependent: at
/// 60 m/s the first re-orthonormalisation failed, and with a fixed 0.02 s so did 10 m/s. The
/// default is now the model's, `0.02 min(1, V / 30)` s for the bogie.
#[test]
fn lyapunov_default_interval_suits_the_bogie_at_60_and_10() {
    for speed in ["60", "10"] {
        let s = ok(&[
            "lyapunov",
            "--model",
            "bogie",
            "--set-name",
            "S",
            "--speed",
            speed,
            "--transient",
            "1",
            "--align",
            "0.5",
            "--duration",
            "1",
            "--segments",
            "2",
        ]);
        assert!(s.contains("lambda14 = "), "{s}");
    }
}

/// Regression: `--method stiff` spent a 210 x 210 LU and a 210-column difference Jacobian on
/// every step (about a minute for these 4 s of motion); with the block-triangular solve it
/// agrees with Verner 6(5) on the sum of the exponents (Liouville: the trajectory's mean
/// divergence, the same for both to the tolerances).
#[test]
fn stiff_lyapunov_agrees_with_verner_for_the_bogie() {
    let common = [
        "--speed",
        "50",
        "--transient",
        "1",
        "--align",
        "1",
        "--duration",
        "2",
    ];
    let verner = lyapunov_sum(&common);
    let mut stiff_args = common.to_vec();
    stiff_args.extend_from_slice(&["--method", "stiff"]);
    let stiff = lyapunov_sum(&stiff_args);
    assert!(
        (stiff / verner - 1.0).abs() < 1e-6,
        "stiff {stiff} against verner65 {verner}"
    );
}

#[test]
fn follow_runs_for_the_bogie() {
    let out = temp("follow.json");
    let csv = temp("follow-csv");
    let s = ok(&[
        "follow", "--model", "bogie", "--to", "56.5", "--out", &out, "--csv", &csv,
    ]);
    assert!(s.contains("hopf") && s.contains("max q1"), "{s}");
    assert!(header(&format!("{csv}/branch_00.csv")).starts_with("speed,period,max_q1,min_q1"));
    says_reconstruction(&out, "L");
    let auto = temp("follow-auto.json");
    ok(&[
        "follow", "--model", "bogie", "--auto", "--depth", "0", "--to", "56.5", "--out", &auto,
    ]);
    says_reconstruction(&auto, "L");
    fails_with(
        &[
            "follow",
            "--model",
            "bogie",
            "--to",
            "56.5",
            "--out",
            &out,
            "--validation",
            &temp("v.md"),
        ],
        "only for --model wheelset",
    );
}

#[test]
fn critical_runs_for_the_bogie() {
    let out = temp("critical.json");
    let s = ok(&[
        "critical",
        "--model",
        "bogie",
        "--creep",
        "linear",
        "--no-search",
        "--no-ramp",
        "--no-convergence",
        "--out",
        &out,
    ]);
    assert!(s.contains("V_L  = "), "{s}");
    let side = std::fs::read_to_string(format!("{out}.json")).unwrap();
    assert!(
        side.contains("\"creep\": \"linear\"") && side.contains("reconstruction"),
        "{side}"
    );
}
