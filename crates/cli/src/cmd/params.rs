//! `hunting params`: print a model's parameter set (defaults, or a file with overrides)
//! as a commented TOML file that loads back unchanged; or check a file.

use std::io::Write as _;

use super::{Ctx, StageOutput};
use anyhow::Result;

use crate::model::{Laws, Loaded, ModelSpec, with_model};
use crate::model_args::ModelArgs;

/// Arguments of `hunting params`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Only validate the parameters (file and overrides) and report.
    #[arg(long)]
    check: bool,
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    with_model!(a.model, at None, print_params(a, ctx))
}

/// The parameters of the model `m` as a commented TOML file, or `parameters valid` with `--check`.
fn print_params<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    m: Loaded<M, L, N>,
    a: Args,
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let p = m.params;
    if a.check {
        writeln!(ctx.out, "parameters valid")?;
        if let Some(note) = M::note(&p) {
            writeln!(ctx.out, "model {}: {note}", M::NAME)?;
        }
        return Ok(StageOutput::Files);
    }
    if ctx.json_mode {
        ctx.json(&m.parameters_json()?)?;
        return Ok(StageOutput::Files);
    }
    write!(ctx.out, "{}", M::to_toml(&p))?;
    Ok(StageOutput::Files)
}
