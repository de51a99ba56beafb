//! Each integrating command's default method and tolerance is the one its `--help` names
//! (issue 25: the defaults chosen from the work-precision diagrams, docs/benchmarks.md
//! "Work-precision"): the help's "Default `METHOD` at rtol R" against the defaults clap applies
//! (its `[default: ...]` of `--method` and `--rtol`) and, for `simulate`, against the method
//! and tolerance the run itself reports.

mod common;
use common::hunting;

/// The help block of option `--name` of `hunting cmd --help`, whitespace collapsed.
fn option_help(cmd: &str, name: &str) -> String {
    let out = hunting(&[cmd, "--help"]);
    assert!(out.status.success(), "hunting {cmd} --help failed");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let mut block = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        let t = line.trim_start();
        let starts_option = t.starts_with("--") || t.starts_with("-h") || t.starts_with("-V");
        if starts_option {
            inside = t.starts_with(&format!("--{name} ")) || t == format!("--{name}");
        }
        if inside {
            block.push(t);
        }
    }
    assert!(!block.is_empty(), "hunting {cmd} --help has no --{name}");
    block
        .join(" ")
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
}

/// The value of clap's `[default: ...]` in a help block.
fn clap_default(help: &str) -> &str {
    let start = help.find("[default: ").expect("a default") + "[default: ".len();
    let end = help[start..].find(']').expect("closing bracket") + start;
    &help[start..end]
}

/// The method and rtol that the help names: "Default `METHOD` at rtol R".
fn named_default(help: &str) -> (String, f64) {
    let start = help.find("Default `").expect("the help names its default") + "Default `".len();
    let end = help[start..].find('`').expect("closing backquote") + start;
    let rest = &help[end..];
    let r = rest.find("at rtol ").expect("the help names the tolerance") + "at rtol ".len();
    let rtol: String = rest[r..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | 'e' | '-'))
        .collect();
    (
        help[start..end].to_string(),
        rtol.parse().expect("a number"),
    )
}

#[test]
fn every_command_uses_the_default_its_help_names() {
    for cmd in [
        "simulate",
        "lyapunov",
        "section",
        "return-map",
        "follow",
        "sweep",
    ] {
        let method_help = option_help(cmd, "method");
        let (method, rtol) = named_default(&method_help);
        assert_eq!(
            clap_default(&method_help),
            method,
            "hunting {cmd}: --method help says {method}"
        );
        assert!(
            method_help.contains("verner65"),
            "hunting {cmd}: the paper's RK 6(5) is named"
        );
        let rtol_default: f64 = clap_default(&option_help(cmd, "rtol"))
            .parse()
            .expect("a number");
        assert_eq!(
            rtol_default, rtol,
            "hunting {cmd}: --method help says rtol {rtol}"
        );
    }
}

#[test]
fn simulate_runs_with_the_default_its_help_names() {
    let (method, rtol) = named_default(&option_help("simulate", "method"));
    let out = hunting(&["simulate", "--speed", "12", "--duration", "1", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    let r = &v["result"];
    assert_eq!(r["method"].as_str(), Some(method.as_str()), "{v}");
    assert_eq!(r["rtol"].as_f64(), Some(rtol), "{v}");
    // The paper's RK 6(5) stays available by name.
    let out = hunting(&[
        "simulate",
        "--speed",
        "12",
        "--duration",
        "1",
        "--method",
        "verner65",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON summary");
    assert_eq!(v["result"]["method"].as_str(), Some("verner65"), "{v}");
}
