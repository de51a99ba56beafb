//! `hunting reproduce`: the whole paper in one command.
//!
//! The pipeline is the stage list of `hunting_paper::reproduce` (each stage a `hunting`
//! command line, so that every figure comes with the command that makes it alone), run in
//! this process inside the report folder: each stage's arguments are parsed as the program
//! parses its own and the command runs with its summary discarded; a stage that fails is
//! reported with its reason and the others still run. The typed results are then assembled
//! by `hunting_paper::reproduce::document` into `index.html` and `report.md` with the
//! validation table. `--quick` runs the same pipeline at lower resolution.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hunting_paper::reproduce::{FULL, QUICK, Stage, StageRun, document, stages};

use super::Ctx;

/// Arguments of `hunting reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Report folder (created if missing).
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Low resolution, for a smoke test (well under two minutes on two cores).
    #[arg(long)]
    quick: bool,
}

/// The Ctrl-C message of `hunting reproduce`.
const INTERRUPTED: &str = "\ninterrupted: the report folder holds the stages finished so far (each file complete); the report documents (index.html, report.md) are written last and may be missing or stale. Run the same command again: an interrupted sweep resumes from its journal, every other stage starts over.\n";

/// Runs one stage in process: its arguments parsed as a command line, its summary discarded,
/// its error as the program would print it.
fn run_stage(s: &Stage) -> StageRun {
    let start = Instant::now();
    let command = format!("hunting {}", s.args.join(" "));
    let result = match crate::parse(s.args.iter().cloned()) {
        Ok(crate::Command::Reproduce(_)) => Err("error: a stage cannot be a reproduction".into()),
        Ok(c) => crate::dispatch(c, &mut Ctx::silent(command)).map_err(|e| format!("error: {e:#}")),
        Err(e) => Err(e.to_string().trim().to_string()),
    };
    StageRun {
        seconds: start.elapsed().as_secs_f64(),
        result,
    }
}

/// Runs the stages with the report folder as the working directory (the stages' file names
/// are relative to it, as in the commands the report shows), which is restored afterwards.
fn run_stages(dir: &Path, stages: &[Stage]) -> Result<Vec<StageRun>> {
    let back = std::env::current_dir().context("cannot read the working directory")?;
    std::env::set_current_dir(dir)
        .with_context(|| format!("cannot enter the report folder {}", dir.display()))?;
    let mut runs = Vec::new();
    for (i, s) in stages.iter().enumerate() {
        eprint!("[{}/{}] {} ... ", i + 1, stages.len(), s.id);
        let o = run_stage(s);
        match &o.result {
            Ok(_) => eprintln!("done in {:.1} s", o.seconds),
            Err(e) => eprintln!("FAILED after {:.1} s: {e}", o.seconds),
        }
        runs.push(o);
    }
    std::env::set_current_dir(&back)
        .with_context(|| format!("cannot return to {}", back.display()))?;
    Ok(runs)
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the report folder {}", a.out.display()))?;
    let res = if a.quick { &QUICK } else { &FULL };
    let stages = stages(res);
    let total = Instant::now();
    crate::progress::quiet();
    let _busy = crate::progress::Busy::new("", INTERRUPTED);
    let runs = run_stages(&a.out, &stages)?;
    let doc = document(&stages, &runs, a.quick, res, env!("CARGO_PKG_VERSION"));
    doc.write(&a.out)?;
    eprintln!("stage times:");
    for (s, o) in stages.iter().zip(&runs) {
        let status = if o.ok() { "ok" } else { "failed" };
        eprintln!("  {:8} {:7.1} s  {status}", s.id, o.seconds);
    }
    eprintln!(
        "total {:.1} s; report in {}",
        total.elapsed().as_secs_f64(),
        a.out.join("index.html").display()
    );
    let failed: Vec<&str> = stages
        .iter()
        .zip(&runs)
        .filter(|(_, o)| !o.ok())
        .map(|(s, _)| s.id)
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} stage(s) failed: {} (the report holds what the others made)",
            failed.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
