//! The shard contract: `K/N` parsing, ownership, part names, the header's round trip, the
//! checks of a set of parts and the generic part's resume.

use std::path::{Path, PathBuf};

use super::*;

fn spec(s: &str) -> ShardSpec {
    s.parse().unwrap()
}

#[test]
fn parses_k_of_n_and_refuses_the_rest() {
    assert_eq!(spec("2/8"), ShardSpec { index: 2, count: 8 });
    assert_eq!(spec(" 1 / 1 ").to_string(), "1/1");
    for (bad, needle) in [
        ("0/3", "between 1 and N = 3"),
        ("4/3", "between 1 and N = 3"),
        ("1/0", "at least 1"),
        ("3", "not a shard K/N"),
        ("a/3", "K 'a'"),
        ("1/-2", "N '-2'"),
    ] {
        let e = bad.parse::<ShardSpec>().unwrap_err();
        assert!(e.contains(needle), "{bad}: {e}");
    }
}

#[test]
fn shards_partition_the_items() {
    let n = 3;
    for total in [0, 1, 2, 3, 7, 10] {
        let mut count = vec![0; total];
        for k in 1..=n {
            let s = ShardSpec { index: k, count: n };
            let owned: Vec<usize> = (0..total).filter(|&i| s.owns(i)).collect();
            assert_eq!(owned.len(), s.owned(total), "total {total}, shard {s}");
            assert!(owned.iter().all(|i| i % n == k - 1));
            for i in owned {
                count[i] += 1;
            }
        }
        assert!(count.iter().all(|&c| c == 1), "total {total}: {count:?}");
    }
}

#[test]
fn part_paths_and_siblings() {
    let s = spec("2/3");
    assert_eq!(
        s.part_path(Path::new("runs/sweep.csv")),
        PathBuf::from("runs/sweep.csv.part-2-of-3")
    );
    let h = header(s, "x");
    assert_eq!(h.sibling(3), PathBuf::from("out/a.csv.part-3-of-3"));
}

fn header(s: ShardSpec, inputs: &str) -> PartHeader {
    let args = vec!["sweep".to_string(), "--out".into(), "out/a.csv".into()];
    PartHeader::new(
        "sweep",
        inputs,
        args,
        s,
        7,
        s.part_path(Path::new("out/a.csv")),
    )
}

#[test]
fn header_round_trips_and_detects_edits() {
    let h = header(spec("2/3"), "hunting 0.1 grid=[1, 2] \"quoted\" inputs= x");
    let line = format!("# {}", h.identity());
    assert_eq!(PartHeader::parse(&h.path, &line).unwrap(), h);
    let edited = line.replace("items=7", "items=8");
    assert!(
        PartHeader::parse(&h.path, &edited)
            .unwrap_err()
            .contains("digest")
    );
    assert!(PartHeader::parse(&h.path, "# other").is_err());
}

#[test]
fn result_args_leave_out_what_changes_no_result() {
    let a = [
        "sweep",
        "--shard",
        "1/2",
        "--threads=4",
        "--quiet",
        "--points",
        "3",
        "--threads",
        "2",
        "--shard=2/2",
        "--no-fsync",
        "--restart",
    ];
    assert_eq!(
        result_args(a.iter().map(|s| s.to_string())),
        ["sweep", "--points", "3"]
    );
}

fn refusal(parts: &[PartHeader]) -> String {
    format!("{:#}", check_parts(parts).unwrap_err())
}

#[test]
fn a_set_of_parts_is_checked_and_refusals_name_the_parts() {
    let all: Vec<PartHeader> = (1..=3)
        .map(|k| header(ShardSpec { index: k, count: 3 }, "x"))
        .collect();
    check_parts(&all).unwrap();
    let e = refusal(&all[..2]);
    assert!(
        e.contains("1 of 3 shards missing: 3/3 (out/a.csv.part-3-of-3)"),
        "{e}"
    );
    let e = refusal(&[all[0].clone(), all[1].clone(), all[1].clone()]);
    assert!(e.contains("both shard 2/3"), "{e}");
    assert!(e.contains("out/a.csv.part-2-of-3"), "{e}");
    let e = refusal(&[all[0].clone(), header(spec("2/3"), "y"), all[2].clone()]);
    assert!(e.contains("different inputs"), "{e}");
    let e = refusal(&[all[0].clone(), header(spec("2/4"), "x")]);
    assert!(e.contains("different shard counts"), "{e}");
    assert!(refusal(&[]).contains("no parts"));
}

#[test]
fn generic_part_resumes_after_a_cut_short_line() {
    let dir = std::env::temp_dir().join(format!("hunting-shard-unit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let s = spec("1/2");
    let out = dir.join("study.csv");
    let h = PartHeader::new("study", "x", vec!["study".into()], s, 4, s.part_path(&out));
    let p = PartFile::open(&h, true, false).unwrap();
    let mut row = String::from("a");
    push_f64(&mut row, 0.1);
    p.append(0, &row).unwrap();
    drop(p);
    // A kill in the middle of a line.
    let mut f = OpenOptions::new().append(true).open(&h.path).unwrap();
    f.write_all(b"R 2 b 3fb9").unwrap();
    drop(f);
    let p = PartFile::open(&h, false, false).unwrap();
    assert_eq!(p.rows().len(), 1);
    let v = p.rows()[&0].split(' ').nth(1).unwrap();
    assert_eq!(parse_f64(v).unwrap(), 0.1);
    p.append(2, "b").unwrap();
    drop(p);
    assert_eq!(PartHeader::read(&h.path).unwrap(), h);
    assert!(!is_done(&h.path));
    mark_done(&h.path, 2).unwrap();
    assert!(is_done(&h.path));
    let p = PartFile::open(&h, false, false).unwrap();
    assert_eq!(p.rows().keys().copied().collect::<Vec<_>>(), [0, 2]);
    // Another identity is refused.
    let other = PartHeader::new("study", "y", vec!["study".into()], s, 4, s.part_path(&out));
    assert!(PartFile::open(&other, false, false).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}
