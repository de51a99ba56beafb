//! `hunting hopf`: the speed where the trivial solution loses stability (max Re lambda = 0),
//! located by bisection on the spectral abscissa, and the period 2 pi / omega there.

use anyhow::{Result, bail};
use hunting_analysis::equilibrium::locate_hopf;

use crate::model_args::{ModelArgs, positive};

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
pub fn run(a: Args) -> Result<()> {
    if a.from >= a.to {
        bail!("--from {} must be below --to {}", a.from, a.to);
    }
    let model = a.model.model(None)?;
    let h = locate_hopf(&model, &[0.0; 4], "V", a.from, a.to, a.tol)?;
    if a.json {
        return super::print_json(&h);
    }
    println!(
        "Hopf point: V = {:.9} m/s (+- {:.1e}), omega = {:.9} rad/s, period = {:.9} s",
        h.value, h.bracket, h.omega, h.period
    );
    println!(
        "transversality d(Re lambda)/dV = {:.6e} 1/m; paper: V = 10.050 m/s, period 1.64 s",
        h.transversality
    );
    Ok(())
}
