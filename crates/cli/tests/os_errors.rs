//! Operating-system errors of the commands that write files: a missing folder, a file where
//! a folder should be, a folder where a file should be, and a journal that cannot be opened
//! (a folder in its place) are each refused with one message that says the cause once, no
//! panic, and a failing exit status. The rule for missing folders (README, "Interface
//! contract"): an `--out` that names a folder (`map`, `reproduce`) is created with its parents;
//! the folder of an `--out` file must exist.

mod common;

use std::path::PathBuf;

/// A fresh folder under the system temp dir, unique to this process and test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hunting-os-errors-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The arguments of every writing command, tiny, with its output at `out`.
fn writers(out: &str) -> Vec<Vec<String>> {
    [
        "simulate --speed 12 --duration 0.1 --out",
        "section --speed 37 --points 2 --transient 0.1 --out",
        "return-map --speed 10.125 --points 3 --transient 0.1 --out",
        "sweep --speed 10:10.1 --points 2 --transient 0.1 --record 2 --out",
        "lyapunov --speed 37:38 --points 2 --transient 0.1 --duration 0.1 --out",
        "follow --to 10.06 --out",
        "map --speed 10:11 --points 2 --vary k2=0:1e5 --vary-points 2 --transient 0.1 --window 2 --out",
        "reproduce --quick --out",
    ]
    .iter()
    .map(|a| {
        a.split_whitespace()
            .map(String::from)
            .chain([out.to_string()])
            .collect()
    })
    .collect()
}

fn fails_once(args: &[String], needle: &str) {
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    common::fails_with(&args, needle);
    let err = String::from_utf8_lossy(&common::hunting(&args).stderr).into_owned();
    let os = err.matches("(os error").count();
    assert!(os <= 1, "{args:?}: the OS error is said {os} times: {err}");
}

#[test]
fn a_missing_folder_or_a_file_as_folder_is_said_once() {
    let d = scratch("paths");
    let file = d.join("plain-file");
    std::fs::write(&file, b"x").unwrap();
    let missing = d.join("no-such-folder").join("x.csv");
    let under_file = file.join("x.csv");
    for args in writers(under_file.to_str().unwrap()) {
        fails_once(&args, file.to_str().unwrap());
        if args[0] != "map" && args[0] != "reproduce" {
            fails_once(&args, "is a file, not a folder");
        }
    }
    // map and reproduce create their output folder; the others refuse a missing one.
    for args in writers(missing.to_str().unwrap())
        .into_iter()
        .filter(|a| a[0] != "map" && a[0] != "reproduce")
    {
        fails_once(&args, "does not exist");
    }
    assert!(
        !d.join("no-such-folder").exists(),
        "a command created the missing folder"
    );
}

#[test]
fn a_missing_output_folder_is_created_by_the_commands_that_write_into_one() {
    let d = scratch("create");
    let nested = d.join("no-such-folder").join("deeper");
    let map = writers(nested.to_str().unwrap())
        .into_iter()
        .find(|a| a[0] == "map")
        .unwrap();
    let args: Vec<&str> = map.iter().map(String::as_str).collect();
    let out = common::hunting(&args);
    assert!(
        out.status.success(),
        "map into a missing folder failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(nested.join("map.csv").is_file(), "map wrote no map.csv");
}

#[test]
fn a_folder_given_as_an_output_file_is_refused_once() {
    let d = scratch("folder");
    let dir = d.join("taken.csv");
    std::fs::create_dir_all(&dir).unwrap();
    // map and reproduce write into a folder: a folder is what they take.
    for args in writers(dir.to_str().unwrap())
        .into_iter()
        .filter(|a| a[0] != "map" && a[0] != "reproduce")
    {
        fails_once(&args, "is a folder");
    }
}

#[test]
fn a_journal_that_cannot_be_opened_says_its_cause_once() {
    let d = scratch("journal");
    let csv = d.join("s.csv");
    std::fs::create_dir_all(d.join("s.csv.journal")).unwrap();
    let sweep = "sweep --speed 10:10.1 --points 2 --transient 0.1 --record 2 --out";
    let mut args: Vec<String> = sweep.split_whitespace().map(String::from).collect();
    args.push(csv.to_str().unwrap().into());
    fails_once(&args, "journal");
    let map = d.join("m");
    std::fs::create_dir_all(map.join("map.journal")).unwrap();
    let args = writers(map.to_str().unwrap())
        .into_iter()
        .find(|a| a[0] == "map")
        .unwrap();
    fails_once(&args, "journal");
}
