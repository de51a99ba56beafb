//! `hunting slurm-status DIR`: the state of each shard of a `hunting slurm` job, judged by its
//! part first (a part ending with its completion line is done, whatever Slurm remembers) and
//! by `scontrol show job` for the rest (without accounting, Slurm forgets a finished task
//! after `MinJobAge`); `--resubmit` submits the failed and missing shards again and makes the
//! merge job wait for exactly the tasks still to finish.

use std::collections::HashMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command as Process;

use anyhow::{Context, Result, bail};

use super::{Job, sbatch};
use crate::cmd::{Ctx, StageOutput};
use crate::shard::is_done;

/// Arguments of `hunting slurm-status`.
#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    /// The job folder written by `hunting slurm`.
    #[arg(value_name = "DIR")]
    dir: PathBuf,
    /// Submit the failed and missing shards again (each resumes from its part) and set the
    /// merge job's dependency to the tasks still to finish (or submit a new merge job).
    #[arg(long)]
    resubmit: bool,
}

/// What a shard is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    /// Its part is complete.
    Done,
    /// Its task runs.
    Running,
    /// Its task waits.
    Pending,
    /// Its task ended without completing the part.
    Failed,
    /// No task and no part.
    Missing,
}

impl State {
    fn name(self) -> &'static str {
        match self {
            State::Done => "done",
            State::Running => "running",
            State::Pending => "pending",
            State::Failed => "failed",
            State::Missing => "missing",
        }
    }
}

/// Slurm's view of a job: `(state, reason)` by `jobid_task` (and by the job id alone for a
/// job that is not an array).
type SlurmView = HashMap<String, (String, String)>;

/// The value of `key=` in a line of `scontrol -o show job`.
fn field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    line.split_whitespace()
        .find_map(|w| w.strip_prefix(key).and_then(|r| r.strip_prefix('=')))
}

/// The task ids of `ArrayTaskId=` (`3`, `1-4`, `0,2-5%2`).
fn task_ids(spec: &str) -> Vec<usize> {
    let spec = spec.split('%').next().unwrap_or_default();
    let mut ids = Vec::new();
    for part in spec.split(',') {
        let (a, b) = part.split_once('-').unwrap_or((part, part));
        if let (Ok(a), Ok(b)) = (a.parse::<usize>(), b.parse::<usize>()) {
            ids.extend(a..=b.min(a + 1_000_000));
        }
    }
    ids
}

/// What `scontrol -o show job ID` says of the jobs `ids` (nothing when scontrol is absent or
/// has forgotten them).
fn slurm_view(ids: &[&str]) -> SlurmView {
    let mut view = SlurmView::new();
    for id in ids {
        let Ok(out) = Process::new("scontrol")
            .args(["-o", "show", "job", id])
            .output()
        else {
            continue;
        };
        for line in String::from_utf8_lossy(&out.stdout).lines() {
            let state = field(line, "JobState").unwrap_or("UNKNOWN").to_string();
            let reason = field(line, "Reason").unwrap_or("None").to_string();
            match (field(line, "ArrayJobId"), field(line, "ArrayTaskId")) {
                (Some(a), Some(t)) => {
                    for k in task_ids(t) {
                        view.insert(format!("{a}_{k}"), (state.clone(), reason.clone()));
                    }
                }
                _ => {
                    if let Some(j) = field(line, "JobId") {
                        view.insert(j.to_string(), (state, reason));
                    }
                }
            }
        }
    }
    view
}

/// The state of shard `k` and a detail.
fn shard_state(job: &Job, k: usize, view: &SlurmView) -> (State, String) {
    let part = job.part(k);
    if is_done(&part) {
        return (State::Done, format!("part {}", part.display()));
    }
    let task = job.job_of(k).map(|id| format!("{id}_{}", k - 1));
    let slurm = task.as_ref().and_then(|t| view.get(t));
    let has_part = part.exists();
    match (slurm, task) {
        (Some((s, r)), Some(t)) => {
            let state = match s.as_str() {
                "PENDING" | "REQUEUED" | "CONFIGURING" | "REQUEUE_HOLD" => State::Pending,
                "RUNNING" | "COMPLETING" | "SUSPENDED" | "STAGE_OUT" => State::Running,
                _ => State::Failed,
            };
            (state, format!("task {t}: {s} ({r}){}", part_note(has_part)))
        }
        (None, Some(t)) if has_part => (
            State::Failed,
            format!("task {t} is over (Slurm no longer knows it) and its part is incomplete"),
        ),
        (None, Some(t)) => (State::Missing, format!("task {t}: no part and no task")),
        (None, None) => (State::Missing, "not submitted".to_string()),
        (Some(_), None) => (State::Missing, String::new()),
    }
}

fn part_note(has_part: bool) -> &'static str {
    if has_part { "; part incomplete" } else { "" }
}

/// Whether the merge log says the merge succeeded.
fn merged(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("logs").join("merge.out")).is_ok_and(|t| {
        t.lines()
            .rev()
            .find(|l| l.starts_with("hunting-slurm: merge end"))
            .is_some_and(|l| l.ends_with("exit 0"))
    })
}

/// Runs the command.
pub fn run_status(a: StatusArgs, ctx: &mut Ctx) -> Result<StageOutput> {
    let mut job = Job::read(&a.dir)?;
    let mut ids: Vec<&str> = job.array.iter().map(String::as_str).collect();
    ids.extend(job.resubmitted.iter().map(|(_, id)| id.as_str()));
    ids.extend(job.merge.as_deref());
    let view = slurm_view(&ids);
    let states: Vec<(State, String)> = (1..=job.shards)
        .map(|k| shard_state(&job, k, &view))
        .collect();
    for (k, (s, detail)) in states.iter().enumerate() {
        writeln!(
            ctx.out,
            "shard {}/{}: {} ({detail})",
            k + 1,
            job.shards,
            s.name()
        )?;
    }
    let done = states.iter().filter(|(s, _)| *s == State::Done).count();
    let merge_state = job.merge.as_ref().and_then(|m| view.get(m).cloned());
    let merge_text = if merged(&a.dir) {
        "done".to_string()
    } else {
        match (&job.merge, &merge_state) {
            (Some(m), Some((s, r))) => format!("job {m}: {s} ({r})"),
            (Some(m), None) => format!("job {m}: over, not merged (see logs/merge.out)"),
            (None, _) => "not submitted".to_string(),
        }
    };
    writeln!(
        ctx.out,
        "{done} of {} shards done; merge: {merge_text}",
        job.shards
    )?;
    if a.resubmit {
        resubmit(&a.dir, &mut job, &states, merge_state.as_ref(), ctx)?;
    }
    Ok(StageOutput::Files)
}

/// Submits the failed and missing shards again and points the merge job at the tasks still to
/// finish (task by task: `afterok` on the whole array never recovers from a failed task).
fn resubmit(
    dir: &Path,
    job: &mut Job,
    states: &[(State, String)],
    merge_state: Option<&(String, String)>,
    ctx: &mut Ctx,
) -> Result<()> {
    if merged(dir) {
        writeln!(ctx.out, "nothing to resubmit: the merge is done")?;
        return Ok(());
    }
    let script = dir.join("array.sbatch");
    let script = script.to_string_lossy();
    for (k, (s, _)) in (1..).zip(states) {
        if matches!(s, State::Failed | State::Missing) {
            let id = sbatch(&[&format!("--array={}", k - 1), &script])?;
            writeln!(
                ctx.out,
                "resubmitted shard {k}/{} as task {id}_{}",
                job.shards,
                k - 1
            )?;
            job.resubmitted.push((k, id));
        }
    }
    let deps: Vec<String> = (1..)
        .zip(states)
        .filter(|(_, (s, _))| *s != State::Done)
        .filter_map(|(k, _)| job.job_of(k).map(|id| format!("{id}_{}", k - 1)))
        .collect();
    let dependency = if deps.is_empty() {
        String::new()
    } else {
        format!("afterok:{}", deps.join(":"))
    };
    match (&job.merge, merge_state) {
        (Some(m), Some((s, _))) if s == "PENDING" => {
            let out = Process::new("scontrol")
                .args([
                    "update",
                    &format!("jobid={m}"),
                    &format!("dependency={dependency}"),
                ])
                .output()
                .context("cannot run scontrol")?;
            if !out.status.success() {
                bail!(
                    "scontrol update of the merge job {m} failed: {}",
                    String::from_utf8_lossy(&out.stderr).trim()
                );
            }
            writeln!(
                ctx.out,
                "merge job {m} now waits for: {}",
                none_if_empty(&dependency)
            )?;
        }
        _ => {
            let merge = dir.join("merge.sbatch");
            let merge = merge.to_string_lossy();
            let dep = format!("--dependency={dependency}");
            let mut args: Vec<&str> = Vec::new();
            if !dependency.is_empty() {
                args.push(&dep);
            }
            args.push(&merge);
            let id = sbatch(&args)?;
            writeln!(
                ctx.out,
                "submitted a new merge job {id}, waiting for: {}",
                none_if_empty(&dependency)
            )?;
            job.merge = Some(id);
        }
    }
    job.write(dir)
}

fn none_if_empty(s: &str) -> &str {
    if s.is_empty() { "nothing" } else { s }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_scontrol_fields_and_task_ranges() {
        let line =
            "JobId=12 ArrayJobId=10 ArrayTaskId=1-3%2 JobState=PENDING Reason=JobArrayTaskLimit";
        assert_eq!(field(line, "JobState"), Some("PENDING"));
        assert_eq!(field(line, "JobId"), Some("12"));
        assert_eq!(task_ids("1-3%2"), [1, 2, 3]);
        assert_eq!(task_ids("0,4-5"), [0, 4, 5]);
        assert_eq!(task_ids("7"), [7]);
        assert!(task_ids("x").is_empty());
    }
}
