//! `hunting merge`: combines the parts `<out>.part-K-of-N` written by `--shard K/N` runs of a
//! command into exactly the files a single-machine run of that command writes (see
//! `crate::shard`). The parts are checked first: one command, one set of inputs (equal
//! digests), one shard count, every shard once and complete; a refusal names the parts.
//! Then the command line stored in the parts is parsed again and the command writes its
//! outputs from the parts' rows alone, in the single run's order. The parts are kept.

use std::path::PathBuf;

use anyhow::{Result, anyhow, bail};

use super::{Ctx, StageOutput};
use crate::Command;
use crate::shard::{PartHeader, Shardable, check_parts};

/// Arguments of `hunting merge`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The part files `<out>.part-K-of-N` of all N shards, in any order.
    #[arg(required = true, value_name = "PART")]
    parts: Vec<PathBuf>,
    /// Write the outputs here instead of the `--out` the shards were run with (a file for
    /// `sweep`, a folder for `map`; outputs named after it follow it).
    #[arg(long, value_name = "PATH")]
    out: Option<PathBuf>,
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    let parts = a
        .parts
        .iter()
        .map(|p| PartHeader::read(p))
        .collect::<Result<Vec<_>>>()?;
    check_parts(&parts)?;
    let first = &parts[0];
    let mut args = first.args.clone();
    if let Some(out) = &a.out {
        replace_out(&mut args, &out.to_string_lossy());
    }
    let command = crate::parse(args).map_err(|e| {
        anyhow!(
            "the command line stored in {} does not parse with this version of hunting: {e}",
            first.path.display()
        )
    })?;
    match first.command.as_str() {
        super::sweep::Args::NAME => merge_as::<super::sweep::Args>(command, &parts, ctx),
        super::map::Args::NAME => merge_as::<super::map::Args>(command, &parts, ctx),
        super::lyapunov::Args::NAME => merge_as::<super::lyapunov::Args>(command, &parts, ctx),
        super::study::Args::NAME => merge_as::<super::study::Args>(command, &parts, ctx),
        other => bail!(
            "{}: `hunting {other}` cannot be merged (merge knows sweep, map, lyapunov and study)",
            first.path.display()
        ),
    }
}

/// The merge of a command of type `S`.
fn merge_as<S: Shardable>(
    command: Command,
    parts: &[PartHeader],
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let args = S::from_command(command).ok_or_else(|| {
        anyhow!(
            "{}: its stored command line is not `hunting {}`",
            parts[0].path.display(),
            S::NAME
        )
    })?;
    args.merge(parts, ctx)
}

/// Sets the value of `--out` in `args` to `out` (appended when absent).
fn replace_out(args: &mut Vec<String>, out: &str) {
    if let Some(k) = args.iter().position(|a| a == "--out")
        && k + 1 < args.len()
    {
        args[k + 1] = out.to_string();
    } else if let Some(a) = args.iter_mut().find(|a| a.starts_with("--out=")) {
        *a = format!("--out={out}");
    } else {
        args.extend(["--out".to_string(), out.to_string()]);
    }
}
