//! Sharding through the real binary (issue 22): `sweep`, `map` and a Lyapunov scan run as 3
//! shards and merged give byte for byte the files of the single run (figures included); a
//! shard cut off mid-line resumes from its part; `merge` refuses missing, duplicated and
//! foreign parts with messages naming them; `hunting slurm` writes a job array without Slurm.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use common::{bin, strings, words};

/// A fresh scratch folder of this test file.
fn scratch(name: &str) -> PathBuf {
    common::scratch("cli-shard", name)
}

fn run(args: &[String]) -> Output {
    bin().args(args).output().unwrap()
}

fn ok(args: &[String]) -> String {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{args:?} failed:\n{err}");
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn refused(args: &[String], needles: &[&str]) {
    let o = run(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked:\n{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: stderr lacks {n:?}:\n{err}");
    }
}

fn with(base: &[String], extra: &[&str]) -> Vec<String> {
    let mut v = base.to_vec();
    v.extend(strings(extra));
    v
}

fn path(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Asserts that files `a` and `b` are byte for byte equal.
fn same(a: &Path, b: &Path) {
    let (x, y) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(x == y, "{} and {} differ", a.display(), b.display());
}

/// Runs the 3 shards of `args` (whose output is `out`) and returns the parts.
fn shards(args: &[String], out: &Path) -> Vec<PathBuf> {
    (1..=3)
        .map(|k| {
            let s = format!("{k}/3");
            // One thread where the command has the option (lyapunov has not).
            let threads: &[&str] = if args[0] == "lyapunov" {
                &[]
            } else {
                &["--threads", "1"]
            };
            let text = ok(&with(&with(args, &["--shard", &s]), threads));
            assert!(text.contains(&format!("shard {k}/3")), "{text}");
            let mut name = out.file_name().unwrap().to_os_string();
            name.push(format!(".part-{k}-of-3"));
            let part = out.with_file_name(name);
            assert!(part.exists(), "{} missing", part.display());
            part
        })
        .collect()
}

fn merge(parts: &[PathBuf]) -> Vec<String> {
    let mut v = vec!["merge".to_string()];
    v.extend(parts.iter().map(|p| path(p).to_string()));
    v
}

/// A map over V in [9, 10.6] and k2 in [0, 2000] N/m with `(points, vary points, transient)`,
/// a window of 8 maxima, into `out`.
fn tiny_map((points, vary, transient): (&str, &str, &str), out: &Path) -> Vec<String> {
    words(
        &format!(
            "map --speed 9:10.6 --points {points} --vary k2=0:2000 --vary-points {vary} \
             --transient {transient} --window 8 --quiet --out"
        ),
        &[path(out)],
    )
}

/// A follow-mode sweep of 7 speeds in chunks of 2 (4 work units), into `out`, plot beside.
fn sweep_args(out: &Path, transient: &str) -> Vec<String> {
    let plot = out.with_extension("svg");
    words(
        &format!(
            "sweep --speed 10:10.7 --points 7 --transient {transient} --record 6 --chunk-len 2 \
             --warmup 30 --quiet --out"
        ),
        &[path(out), "--plot", path(&plot)],
    )
}

#[test]
fn sweep_in_three_shards_merges_to_the_single_run() {
    let dir = scratch("sweep");
    let single = dir.join("single.csv");
    ok(&with(&sweep_args(&single, "20"), &["--threads", "2"]));
    let out = dir.join("sharded.csv");
    let args = sweep_args(&out, "20");
    let parts = shards(&args, &out);
    // Before the merge: refusals naming the parts.
    refused(
        &merge(&parts[..2]),
        &["1 of 3 shards missing", "sharded.csv.part-3-of-3"],
    );
    refused(
        &merge(&[parts[0].clone(), parts[1].clone(), parts[1].clone()]),
        &["both shard 2/3", "sharded.csv.part-2-of-3"],
    );
    let other = dir.join("other.csv");
    let other_args = sweep_args(&other, "21");
    ok(&with(&other_args, &["--shard", "3/3"]));
    let foreign = dir.join("other.csv.part-3-of-3");
    refused(
        &merge(&[parts[0].clone(), parts[1].clone(), foreign]),
        &[
            "different inputs",
            "sharded.csv.part-1-of-3",
            "other.csv.part-3-of-3",
        ],
    );
    // A shard cut off mid-line (its completion line and half its last speed gone) resumes.
    let text = std::fs::read_to_string(&parts[0]).unwrap();
    let body = text.strip_suffix('\n').unwrap();
    let body = &body[..body.rfind('\n').unwrap()];
    let cut = &body[..body.len() - 40];
    std::fs::write(&parts[0], cut).unwrap();
    refused(
        &merge(&parts),
        &["sharded.csv.part-1-of-3", "incomplete", "rerun that shard"],
    );
    let text = ok(&with(&args, &["--shard", "1/3"]));
    assert!(
        text.contains("computed, ") && !text.contains("(0 computed"),
        "{text}"
    );
    assert!(!text.contains(" 0 resumed"), "{text}");
    let said = ok(&merge(&parts));
    assert!(said.contains("7 speeds"), "{said}");
    same(&single, &out);
    same(
        &dir.join("single.classes.csv"),
        &dir.join("sharded.classes.csv"),
    );
    same(&single.with_extension("svg"), &out.with_extension("svg"));
    assert!(parts.iter().all(|p| p.exists()), "merge removed a part");
}

#[test]
fn map_in_three_shards_merges_to_the_single_run() {
    let dir = scratch("map");
    let args = |out: &Path| tiny_map(("3", "2", "40"), out);
    let single = dir.join("single");
    ok(&args(&single));
    let out = dir.join("sharded");
    let parts = shards(&args(&out), &out);
    assert!(!out.exists(), "a shard wrote the output folder");
    ok(&merge(&parts));
    for f in ["map.csv", "map.png", "map.svg"] {
        same(&single.join(f), &out.join(f));
    }
    // The summary differs only in what it records of the run itself.
    let summary = |d: &Path| {
        let mut v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        for k in [
            "computed",
            "resumed",
            "threads",
            "wall_s",
            "thread_seconds_per_cell",
        ] {
            v.as_object_mut().unwrap().remove(k);
        }
        v
    };
    assert_eq!(summary(&single), summary(&out));
}

#[test]
fn lyapunov_scan_in_three_shards_merges_to_the_single_run() {
    let dir = scratch("lyapunov");
    let args = |out: &Path| {
        strings(&[
            "lyapunov",
            "--speed",
            "10:40",
            "--points",
            "4",
            "--transient",
            "20",
            "--align",
            "5",
            "--duration",
            "40",
            "--segments",
            "2",
            "--quiet",
            "--out",
            path(out),
            "--plot",
            path(&out.with_extension("svg")),
        ])
    };
    let single = dir.join("single.csv");
    ok(&args(&single));
    let out = dir.join("sharded.csv");
    let parts = shards(&args(&out), &out);
    ok(&merge(&parts));
    same(&single, &out);
    same(&single.with_extension("svg"), &out.with_extension("svg"));
}

#[test]
fn slurm_writes_a_job_array_and_a_merge_job() {
    let dir = scratch("slurm");
    let out = dir.join("s.csv");
    let job = dir.join("job");
    let mut a = strings(&[
        "slurm",
        "--shards",
        "4",
        "--out",
        path(&job),
        "--partition",
        "p1",
    ]);
    a.extend(strings(&[
        "--time",
        "0:10:00",
        "--mem",
        "1G",
        "--cpus-per-task",
        "2",
        "--",
    ]));
    a.extend(sweep_args(&out, "20"));
    ok(&a);
    let array = std::fs::read_to_string(job.join("array.sbatch")).unwrap();
    for needle in [
        "#SBATCH --array=0-3\n",
        "#SBATCH --requeue\n",
        "#SBATCH --partition=p1\n",
        "#SBATCH --time=0:10:00\n",
        "#SBATCH --mem=1G\n",
        "#SBATCH --cpus-per-task=2\n",
        "/logs/shard-%a.out\n",
        "K=$((SLURM_ARRAY_TASK_ID + 1))",
        "--shard \"$K/4\" --threads \"${SLURM_CPUS_PER_TASK:-2}\"",
        "'sweep' '--speed' '10:10.7'",
    ] {
        assert!(
            array.contains(needle),
            "array.sbatch lacks {needle:?}:\n{array}"
        );
    }
    assert!(!array.contains("'--quiet'"), "{array}");
    let merge = std::fs::read_to_string(job.join("merge.sbatch")).unwrap();
    assert!(
        merge.contains(" merge ") && merge.contains("s.csv.part-4-of-4'"),
        "{merge}"
    );
    let submit = std::fs::read_to_string(job.join("submit.sh")).unwrap();
    assert!(submit.contains("--dependency=afterok:$A"), "{submit}");
    // Nothing submitted yet: every shard is "not submitted".
    let status = ok(&strings(&["slurm-status", path(&job)]));
    assert!(
        status.contains("shard 4/4: missing (not submitted)"),
        "{status}"
    );
    assert!(status.contains("0 of 4 shards done"), "{status}");
    refused(
        &strings(&["slurm", "--shards", "2", "--", "params"]),
        &["sweep, map or lyapunov"],
    );
    refused(
        &strings(&["sweep", "--shard", "4/3", "--speed", "1:2", "--points", "2"]),
        &["between 1 and N = 3"],
    );
}

#[test]
fn a_shard_killed_with_sigkill_resumes_from_its_part() {
    let dir = scratch("kill");
    let args = |out: &Path| tiny_map(("4", "3", "4000"), out);
    let single = dir.join("single");
    ok(&args(&single));
    let out = dir.join("sharded");
    let part = dir.join("sharded.part-1-of-2");
    // Shard 1/2 killed with SIGKILL once its part holds a cell (or when it has finished: then
    // the rerun has nothing left to do, and the merge is checked all the same).
    let mut child = bin()
        .args(with(&args(&out), &["--shard", "1/2", "--threads", "1"]))
        .spawn()
        .unwrap();
    let rows = || {
        std::fs::read_to_string(&part)
            .map(|t| {
                t.split_inclusive('\n')
                    .filter(|l| l.starts_with("C ") && l.ends_with(" E\n"))
                    .count()
            })
            .unwrap_or(0)
    };
    while rows() == 0 && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let _ = child.kill();
    child.wait().unwrap();
    let before = rows();
    let text = ok(&with(&args(&out), &["--shard", "1/2"]));
    assert!(
        text.contains(&format!("{before} resumed")),
        "{before} cells before: {text}"
    );
    ok(&with(&args(&out), &["--shard", "2/2"]));
    let parts = [part, dir.join("sharded.part-2-of-2")];
    ok(&merge(&parts));
    for f in ["map.csv", "map.png", "map.svg"] {
        same(&single.join(f), &out.join(f));
    }
}
