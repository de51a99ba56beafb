//! `hunting hopf`: the speed where the trivial solution loses stability (max Re lambda = 0),
//! located by bisection on the spectral abscissa, and the period 2 pi / omega there.

use anyhow::{Result, bail};
use hunting_analysis::equilibrium::locate_hopf;
use std::io::Write as _;

use hunting_paper::claims::{HOPF_PERIOD_TEXT, HOPF_SPEED_TEXT};

use super::{Ctx, StageOutput};
use crate::model::{Laws, Loaded, ModelSpec, WheelsetSpec, with_model};
use crate::model_args::ModelArgs;
use crate::options::positive;

/// Arguments of `hunting hopf`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Lower end of the search range [m/s].
    #[arg(long, default_value_t = 1.0, value_parser = positive)]
    from: f64,
    /// Upper end of the search range [m/s] (default: the model's, 50 for the wheelset, 100 for
    /// the bogie).
    #[arg(long, value_parser = positive)]
    to: Option<f64>,
    /// Tolerance on the speed [m/s].
    #[arg(long, default_value_t = 1e-9, value_parser = positive)]
    tol: f64,
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    with_model!(a.model, at None, hopf_point(a, ctx))
}

/// Locates the Hopf point of the trivial solution of the model `m` in `--from`..`--to`.
fn hopf_point<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    m: Loaded<M, L, N>,
    a: Args,
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let to = a.to.unwrap_or(M::HOPF_TO);
    if a.from >= to {
        bail!("--from {} must be below --to {to}", a.from);
    }
    let h = locate_hopf(&m.model, &[0.0; N], "V", a.from, to, a.tol)?;
    if ctx.json_mode {
        ctx.json(&h)?;
        return Ok(StageOutput::Hopf(h));
    }
    m.print_banner(&mut ctx.out)?;
    writeln!(
        ctx.out,
        "Hopf point: V = {:.9} m/s (+- {:.1e}), omega = {:.9} rad/s, period = {:.9} s",
        h.value, h.bracket, h.omega, h.period
    )?;
    let paper = if M::NAME == WheelsetSpec::NAME {
        format!("; paper: V = {HOPF_SPEED_TEXT} m/s, period {HOPF_PERIOD_TEXT} s")
    } else {
        format!("; V = {:.6} mph", h.value / hunting_models::MPH)
    };
    writeln!(
        ctx.out,
        "transversality d(Re lambda)/dV = {:.6e} 1/m{paper}",
        h.transversality
    )?;
    Ok(StageOutput::Hopf(h))
}
