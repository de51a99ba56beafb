//! `hunting symbolic`: symbolic dynamics of a subshift of finite type given by its 0/1
//! transition matrix (Knudsen et al. 1992, section 6): traces tr(A^k), prime periodic orbit
//! counts N(k) (table 2), the trace recursion, the topological entropy.

use anyhow::{Context, Result};
use hunting_analysis::symbolic::{PAPER_MATRIX, TransitionMatrix};
use std::path::PathBuf;

/// Arguments of `hunting symbolic`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Transition matrix, rows separated by commas (default: the paper's matrix A).
    #[arg(long, default_value = PAPER_MATRIX)]
    matrix: String,
    /// Largest period k of the table.
    #[arg(long, default_value_t = 20)]
    up_to: usize,
    /// Also write the table as CSV (k,trace,prime_orbits).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Print as JSON.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    let m =
        TransitionMatrix::parse(&a.matrix).with_context(|| format!("in --matrix {}", a.matrix))?;
    let report = m.report(a.up_to)?;
    if let Some(path) = &a.csv {
        hunting_report::write::atomic_write(path, report.table_csv().as_bytes())?;
    }
    if a.json {
        return super::print_json(&report);
    }
    print!("{report}");
    Ok(())
}
