//! `hunting eigen`: eigenvalues of the Jacobian at the trivial solution x = 0.

use anyhow::Result;
use hunting_analysis::equilibrium::eigenvalues;
use serde_json::json;

use crate::model_args::{ModelArgs, positive};

/// Arguments of `hunting eigen`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Speed V [m/s] (default: the parameter set's V).
    #[arg(long, value_parser = positive)]
    speed: Option<f64>,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let model = a.model.model(a.speed)?;
    let ev = eigenvalues(&model, &[0.0; 4]);
    let stable = ev.iter().all(|e| e.re < 0.0);
    if a.json {
        return super::print_json(&json!({
            "speed": model.params().v, "eigenvalues": ev, "asymptotically_stable": stable
        }));
    }
    println!("eigenvalues of J(0) at V = {} m/s:", model.params().v);
    for e in &ev {
        println!("  {:+.10e} {:+.10e} i  [1/s]", e.re, e.im);
    }
    println!(
        "trivial solution {}",
        if stable {
            "asymptotically stable"
        } else {
            "unstable"
        }
    );
    Ok(())
}
