//! `hunting slurm`: runs a shardable command (`sweep`, `map`, a `lyapunov` scan) as a Slurm job
//! array. It writes
//! into a job folder `DIR`:
//!
//! - `array.sbatch`: a job array of N tasks (`--array=0-(N-1)`, `--requeue`, one log per task
//!   `logs/shard-<k>.out`, appended to when a task runs again), task `t` running
//!   `hunting <command> ... --shard $((t+1))/N --threads $SLURM_CPUS_PER_TASK` in the folder
//!   `hunting slurm` ran in, each shard writing its resumable part `<out>.part-K-of-N`;
//! - `merge.sbatch`: `hunting merge` of the N parts, submitted with
//!   `--dependency=afterok:<array>`, log `logs/merge.out`;
//! - `submit.sh`: the two `sbatch` calls, for submitting by hand;
//! - `job.json`: the command, the shard count, the parts and (once submitted) the job ids.
//!
//! With `--submit` it submits both jobs itself. `hunting slurm-status DIR` says which shards
//! are done (the part ends with its completion line), running or pending (`squeue`), failed
//! (Slurm's last state, from `scontrol show job`, while it remembers the task) or missing,
//! and with `--resubmit` submits the failed and missing shards again (a shard resumes from
//! its part) and sets the merge job's dependency to the tasks still to finish, task by task:
//! Slurm's `afterok` on a whole array never recovers from one failed task, and Slurm's own
//! `--requeue` retries only tasks lost with their node (tools/slurm/README.md, facts 7, 8).
//! Nothing but the `hunting` binary is needed on the cluster.

mod status;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command as Process;

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use super::{Ctx, StageOutput};
use crate::Command;
use crate::shard::{ShardSpec, Shardable};

pub use status::{StatusArgs, run_status};

/// Arguments of `hunting slurm`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Number of shards (array tasks).
    #[arg(long)]
    shards: usize,
    /// The job folder: the scripts, job.json and logs/.
    #[arg(long, value_name = "DIR", default_value = "slurm")]
    out: PathBuf,
    /// Slurm partition (sbatch --partition).
    #[arg(long)]
    partition: Option<String>,
    /// Time limit of one task and of the merge job (sbatch --time, e.g. 2:00:00).
    #[arg(long)]
    time: Option<String>,
    /// Memory of one task and of the merge job (sbatch --mem, e.g. 2G).
    #[arg(long)]
    mem: Option<String>,
    /// Cores per task (sbatch --cpus-per-task); each shard runs on that many threads.
    #[arg(long, default_value_t = 1)]
    cpus_per_task: usize,
    /// At most this many tasks at once (the array's %M throttle).
    #[arg(long)]
    max_running: Option<usize>,
    /// Another sbatch option for both jobs, e.g. --sbatch=--account=proj (repeatable).
    #[arg(long, value_name = "OPTION")]
    sbatch: Vec<String>,
    /// The hunting binary as the compute nodes see it (default: this program's own path).
    #[arg(long, value_name = "PATH")]
    hunting: Option<PathBuf>,
    /// Submit the array and the merge job (sbatch must be on the PATH).
    #[arg(long)]
    submit: bool,
    /// The command to shard, as after `hunting` (e.g. sweep --speed 10:10.7 --points 140
    /// --out s.csv), or a study spec FILE.toml (for `hunting study FILE.toml`).
    #[arg(
        required = true,
        trailing_var_arg = true,
        allow_hyphen_values = true,
        value_name = "COMMAND"
    )]
    command: Vec<String>,
}

/// What `job.json` records of a Slurm run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Job {
    /// The subcommand.
    pub command: String,
    /// Its arguments, subcommand first, without `--shard`.
    pub args: Vec<String>,
    /// Number of shards.
    pub shards: usize,
    /// The part of shard `k` at index `k - 1` (relative to `workdir` when relative).
    pub parts: Vec<PathBuf>,
    /// The folder the tasks run in.
    pub workdir: PathBuf,
    /// The array job's id, once submitted.
    pub array: Option<String>,
    /// The merge job's id, once submitted.
    pub merge: Option<String>,
    /// Shards submitted again: `(k, job id of a one-task array whose task is k - 1)`.
    pub resubmitted: Vec<(usize, String)>,
}

impl Job {
    /// Reads `DIR/job.json`.
    ///
    /// # Errors
    /// It cannot be read or parsed.
    pub fn read(dir: &Path) -> Result<Self> {
        let path = dir.join("job.json");
        let text = std::fs::read_to_string(&path).with_context(|| {
            format!(
                "cannot read {} (is {} a folder written by `hunting slurm`?)",
                path.display(),
                dir.display()
            )
        })?;
        serde_json::from_str(&text)
            .with_context(|| format!("{} is not a job record", path.display()))
    }

    /// Writes `DIR/job.json`.
    ///
    /// # Errors
    /// It cannot be written.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let path = dir.join("job.json");
        std::fs::write(&path, serde_json::to_string_pretty(self)? + "\n")
            .with_context(|| format!("cannot write {}", path.display()))
    }

    /// The part of shard `k` as seen from the current folder.
    pub fn part(&self, k: usize) -> PathBuf {
        self.workdir.join(&self.parts[k - 1])
    }

    /// The job whose task `k - 1` runs shard `k` now: the latest resubmission, else the array.
    pub fn job_of(&self, k: usize) -> Option<&str> {
        self.resubmitted
            .iter()
            .rev()
            .find(|(s, _)| *s == k)
            .map(|(_, id)| id.as_str())
            .or(self.array.as_deref())
    }
}

/// The name and the output of a shardable command, or an error naming those that are.
fn describe(command: &Command) -> Result<(&'static str, PathBuf)> {
    match command {
        Command::Sweep(a) => Ok((super::sweep::Args::NAME, a.output())),
        Command::Map(a) => Ok((super::map::Args::NAME, a.output())),
        Command::Lyapunov(a) => Ok((super::lyapunov::Args::NAME, a.output())),
        Command::Study(a) => Ok((super::study::Args::NAME, a.output())),
        _ => {
            bail!(
                "hunting slurm runs a shardable command: sweep, map or lyapunov (a scan), or study"
            )
        }
    }
}

/// `word` quoted for bash.
pub(crate) fn quote(word: &str) -> String {
    format!("'{}'", word.replace('\'', r"'\''"))
}

/// The `#SBATCH` lines both jobs share.
fn common_options(a: &Args) -> String {
    let mut s = String::new();
    for (opt, v) in [
        ("partition", &a.partition),
        ("time", &a.time),
        ("mem", &a.mem),
    ] {
        if let Some(v) = v {
            s += &format!("#SBATCH --{opt}={v}\n");
        }
    }
    for o in &a.sbatch {
        s += &format!("#SBATCH {o}\n");
    }
    s
}

/// The array script.
fn array_script(a: &Args, job: &Job, hunting: &str, logs: &Path) -> String {
    let n = job.shards;
    let throttle = a.max_running.map(|m| format!("%{m}")).unwrap_or_default();
    // The commands with a --threads option (the others read RAYON_NUM_THREADS).
    let threads = if matches!(job.command.as_str(), "sweep" | "map" | "study") {
        format!(
            " --threads \"${{SLURM_CPUS_PER_TASK:-{}}}\"",
            a.cpus_per_task
        )
    } else {
        String::new()
    };
    let args: Vec<String> = job.args.iter().map(|w| quote(w)).collect();
    format!(
        "#!/bin/bash\n# Written by `hunting slurm`: shard K = SLURM_ARRAY_TASK_ID + 1 of {n} of `hunting {cmd}`.\n\
#SBATCH --job-name=hunting-{cmd}\n#SBATCH --array=0-{last}{throttle}\n#SBATCH --requeue\n\
#SBATCH --ntasks=1\n#SBATCH --cpus-per-task={cpus}\n{common}\
#SBATCH --chdir={wd}\n#SBATCH --output={log}/shard-%a.out\n#SBATCH --open-mode=append\n\
K=$((SLURM_ARRAY_TASK_ID + 1))\n\
export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{cpus}}}\"\n\
echo \"hunting-slurm: shard $K/{n} start $(date +%s.%N) job ${{SLURM_JOB_ID}} restart ${{SLURM_RESTART_COUNT:-0}} on $(hostname)\"\n\
{hunting} {args} --shard \"$K/{n}\"{threads}\n\
rc=$?\n\
echo \"hunting-slurm: shard $K/{n} end $(date +%s.%N) exit $rc\"\n\
exit $rc\n",
        cmd = job.command,
        last = n - 1,
        cpus = a.cpus_per_task,
        common = common_options(a),
        wd = job.workdir.display(),
        log = logs.display(),
        args = args.join(" "),
    )
}

/// The merge script.
fn merge_script(a: &Args, job: &Job, hunting: &str, logs: &Path) -> String {
    let parts: Vec<String> = job
        .parts
        .iter()
        .map(|p| quote(&p.to_string_lossy()))
        .collect();
    format!(
        "#!/bin/bash\n# Written by `hunting slurm`: the merge of the {n} parts of `hunting {cmd}`.\n\
#SBATCH --job-name=hunting-{cmd}-merge\n#SBATCH --ntasks=1\n{common}\
#SBATCH --chdir={wd}\n#SBATCH --output={log}/merge.out\n#SBATCH --open-mode=append\n\
echo \"hunting-slurm: merge start $(date +%s.%N) job ${{SLURM_JOB_ID}}\"\n\
{hunting} merge {parts}\n\
rc=$?\n\
echo \"hunting-slurm: merge end $(date +%s.%N) exit $rc\"\n\
exit $rc\n",
        n = job.shards,
        cmd = job.command,
        common = common_options(a),
        wd = job.workdir.display(),
        log = logs.display(),
        parts = parts.join(" "),
    )
}

/// The hand-submission script.
const SUBMIT_SH: &str = "#!/bin/bash\n# Written by `hunting slurm`: submits the array, then the merge job after it.\nset -euo pipefail\ncd \"$(dirname \"$0\")\"\nA=$(sbatch --parsable array.sbatch); A=${A%%;*}\nM=$(sbatch --parsable --dependency=afterok:$A merge.sbatch); M=${M%%;*}\necho \"array job $A, merge job $M (afterok:$A); hunting slurm-status $(pwd) says how it goes\"\n";

/// Runs `sbatch --parsable ARGS` and returns the job id.
///
/// # Errors
/// sbatch cannot be run or fails.
pub(crate) fn sbatch(args: &[&str]) -> Result<String> {
    let out = Process::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .context("cannot run sbatch (is Slurm's client on the PATH?)")?;
    if !out.status.success() {
        bail!(
            "sbatch {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        bail!(
            "sbatch {} gave no job id: '{}'",
            args.join(" "),
            text.trim()
        );
    }
    Ok(id)
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    if a.shards == 0 {
        bail!("--shards must be at least 1");
    }
    if a.cpus_per_task == 0 {
        bail!("--cpus-per-task must be at least 1");
    }
    let mut args = a.command.clone();
    if args.first().is_some_and(|w| w.ends_with(".toml")) {
        args.insert(0, "study".into());
    }
    args = crate::shard::result_args(args);
    let parsed = crate::parse(args.clone()).map_err(|e| {
        anyhow::anyhow!(
            "the command to shard does not parse: {}",
            e.to_string().trim()
        )
    })?;
    let (name, output) = describe(&parsed)?;
    if output.as_os_str().is_empty() {
        bail!("the command to shard needs --out (its parts are written beside it)");
    }
    let workdir = std::env::current_dir().context("cannot read the current folder")?;
    let hunting = match &a.hunting {
        Some(p) => p.clone(),
        None => {
            std::env::current_exe().context("cannot find this program's path (give --hunting)")?
        }
    };
    let parts = (1..=a.shards)
        .map(|k| {
            ShardSpec {
                index: k,
                count: a.shards,
            }
            .part_path(&output)
        })
        .collect();
    let mut job = Job {
        command: name.to_string(),
        args,
        shards: a.shards,
        parts,
        workdir: workdir.clone(),
        array: None,
        merge: None,
        resubmitted: Vec::new(),
    };
    let dir = workdir.join(&a.out);
    let logs = dir.join("logs");
    std::fs::create_dir_all(&logs)
        .with_context(|| format!("cannot create the job folder {}", logs.display()))?;
    let hunting = quote(&hunting.to_string_lossy());
    let write = |file: &str, text: &str| {
        let p = dir.join(file);
        std::fs::write(&p, text).with_context(|| format!("cannot write {}", p.display()))
    };
    write("array.sbatch", &array_script(&a, &job, &hunting, &logs))?;
    write("merge.sbatch", &merge_script(&a, &job, &hunting, &logs))?;
    write("submit.sh", SUBMIT_SH)?;
    job.write(&dir)?;
    writeln!(
        ctx.out,
        "wrote {0}/array.sbatch ({1} tasks of `hunting {name}`), {0}/merge.sbatch, {0}/submit.sh, {0}/job.json",
        dir.display(),
        a.shards
    )?;
    if a.submit {
        let array = sbatch(&[&dir.join("array.sbatch").to_string_lossy()])?;
        let dep = format!("--dependency=afterok:{array}");
        let merge = sbatch(&[&dep, &dir.join("merge.sbatch").to_string_lossy()])?;
        writeln!(
            ctx.out,
            "submitted array job {array} and merge job {merge} (afterok:{array}); `hunting slurm-status {}` says how it goes",
            dir.display()
        )?;
        job.array = Some(array);
        job.merge = Some(merge);
        job.write(&dir)?;
    }
    Ok(StageOutput::Files)
}
