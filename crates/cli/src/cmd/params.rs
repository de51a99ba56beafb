//! `hunting params`: print the parameter set (defaults of table 1, or a file with overrides)
//! as a commented TOML file that loads back unchanged; or check a file.

use std::io::Write as _;

use super::{Ctx, StageOutput};
use anyhow::Result;

use crate::model_args::ModelArgs;

/// Arguments of `hunting params`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Only validate the parameters (file and overrides) and report.
    #[arg(long)]
    check: bool,
    /// Print as JSON instead of TOML.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    let p = a.model.params(None)?;
    if a.check {
        writeln!(ctx.out, "parameters valid")?;
        return Ok(StageOutput::Files);
    }
    if a.json {
        ctx.json(&p)?;
        return Ok(StageOutput::Files);
    }
    write!(ctx.out, "{}", p.to_commented_toml())?;
    Ok(StageOutput::Files)
}
