//! `hunting reproduce --quick` through the real binary: a stage that fails (here: its output
//! path is taken by a folder) is reported by name with its reason, the other stages still
//! write their results and the report, and the exit status is non-zero.

mod common;

use common::{hunting, temp_in};

#[test]
fn a_failing_stage_is_reported_and_the_rest_is_written() {
    let out = temp_in("reproduce", "report");
    std::fs::create_dir_all(out.join("fig14.csv")).unwrap();
    let o = hunting(&["reproduce", "--quick", "--out", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains("fig14 ... FAILED"), "{err}");
    assert!(err.contains("1 stage(s) failed: fig14"), "{err}");
    for f in [
        "report.md",
        "index.html",
        "table2.csv",
        "fig05.png",
        "fig11.png",
        "orbits.csv",
    ] {
        assert!(out.join(f).is_file(), "{f} missing; {err}");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("| stage fig14 |") && report.contains("differs: the stage failed"),
        "{report}"
    );
    std::fs::remove_dir_all(out.parent().unwrap()).ok();
}
