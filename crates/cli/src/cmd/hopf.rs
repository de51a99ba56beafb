//! `hunting hopf`: the speed where the trivial solution loses stability (max Re lambda = 0),
//! located by bisection on the spectral abscissa, and the period 2 pi / omega there.

use anyhow::{Result, bail};
use hunting_analysis::equilibrium::locate_hopf;
use std::io::Write as _;

use hunting_paper::claims::{HOPF_PERIOD_TEXT, HOPF_SPEED_TEXT};

use super::{Ctx, StageOutput};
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
    /// Upper end of the search range [m/s].
    #[arg(long, default_value_t = 50.0, value_parser = positive)]
    to: f64,
    /// Tolerance on the speed [m/s].
    #[arg(long, default_value_t = 1e-9, value_parser = positive)]
    tol: f64,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    if a.from >= a.to {
        bail!("--from {} must be below --to {}", a.from, a.to);
    }
    let model = a.model.model(None)?;
    let h = locate_hopf(&model, &[0.0; 4], "V", a.from, a.to, a.tol)?;
    if a.json {
        ctx.json(&h)?;
        return Ok(StageOutput::Hopf(h));
    }
    writeln!(
        ctx.out,
        "Hopf point: V = {:.9} m/s (+- {:.1e}), omega = {:.9} rad/s, period = {:.9} s",
        h.value, h.bracket, h.omega, h.period
    )?;
    writeln!(
        ctx.out,
        "transversality d(Re lambda)/dV = {:.6e} 1/m; paper: V = {HOPF_SPEED_TEXT} m/s, period {HOPF_PERIOD_TEXT} s",
        h.transversality
    )?;
    Ok(StageOutput::Hopf(h))
}
