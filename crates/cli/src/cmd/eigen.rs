//! `hunting eigen`: eigenvalues of the Jacobian of a model (`--model`) at the trivial
//! solution x = 0.

use std::io::Write as _;

use super::{Ctx, StageOutput};
use anyhow::{Context, Result};
use hunting_analysis::equilibrium::{backward_error, jacobian, matrix_eigenvalues};
use hunting_report::write::format_f64;
use serde_json::json;

use crate::model::{Laws, Loaded, ModelSpec, with_model};
use crate::model_args::ModelAtSpeed;

/// Arguments of `hunting eigen`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    at: ModelAtSpeed,
}

/// Runs the command.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<StageOutput> {
    with_model!(a.at.model, at a.at.speed, eigenvalues(ctx))
}

/// The eigenvalues of the Jacobian of the model `m` at the trivial solution `x = 0`.
fn eigenvalues<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    m: Loaded<M, L, N>,
    ctx: &mut Ctx,
) -> Result<StageOutput> {
    let v = m.speed();
    let speed = format_f64(v);
    let jac = jacobian(&m.model, &[0.0; N]);
    let ev =
        matrix_eigenvalues(&jac).with_context(|| format!("the Jacobian at V = {speed} m/s"))?;
    let err = backward_error(&jac);
    let abscissa = ev.first().map_or(f64::NEG_INFINITY, |e| e.re);
    // `None`: the largest real part is within the backward error of zero.
    let stable = (abscissa.abs() > err).then_some(abscissa < 0.0);
    if ctx.json_mode {
        let mut out = json!({
            "speed": v, "eigenvalues": ev, "backward_error": err,
            "asymptotically_stable": stable
        });
        if let Some(note) = M::note(&m.params) {
            out["model"] = json!({"name": M::NAME, "creep": L::CREEP, "note": note});
        }
        ctx.json(&out)?;
        return Ok(StageOutput::Files);
    }
    m.print_banner(&mut ctx.out)?;
    writeln!(ctx.out, "eigenvalues of J(0) at V = {speed} m/s:")?;
    for e in &ev {
        writeln!(ctx.out, "  {:+.10e} {:+.10e} i  [1/s]", e.re, e.im)?;
    }
    writeln!(
        ctx.out,
        "  (exact for J + E with |E| about {err:.1e} 1/s: N eps |J|_F)"
    )?;
    writeln!(
        ctx.out,
        "trivial solution {}",
        match stable {
            Some(true) => "asymptotically stable".to_string(),
            Some(false) => "unstable".to_string(),
            None => format!(
                "undecided: max Re lambda = {abscissa:.3e} 1/s is within the backward error"
            ),
        }
    )?;
    Ok(StageOutput::Files)
}
