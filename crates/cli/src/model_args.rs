//! Model parameters from the command line: defaults (table 1), an optional TOML file, then
//! `--set NAME=VALUE` overrides, then a command's own `--speed`; validated into a
//! [`Wheelset`] before any computation sees them.

use std::path::PathBuf;

use anyhow::{Context, Result};
use hunting_models::{Params, Wheelset};

/// Parameter options shared by every command that builds a model.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// TOML parameter file (see `hunting params`); missing keys keep the defaults of table 1.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one parameter, e.g. `--set G=8.08e10` (repeatable; applied after --params).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}

impl ModelArgs {
    /// The validated parameters, with the speed overridden by `speed` when given.
    pub fn params(&self, speed: Option<f64>) -> Result<Params> {
        let mut p = match &self.params {
            Some(path) => {
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("cannot read parameter file {}", path.display()))?;
                Params::from_toml_str(&text)
                    .with_context(|| format!("in parameter file {}", path.display()))?
            }
            None => Params::default(),
        };
        for s in &self.set {
            p.apply_override(s)
                .with_context(|| format!("in --set {s}"))?;
        }
        if let Some(v) = speed {
            p.apply_override(&format!("V={v}")).context("in --speed")?;
        }
        Ok(p)
    }

    /// The validated model.
    pub fn model(&self, speed: Option<f64>) -> Result<Wheelset> {
        Ok(Wheelset::new(self.params(speed)?)?)
    }
}

/// Parses a comma-separated state `x1,x2,x3,x4`.
pub fn parse_state(s: &str) -> Result<[f64; 4], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 4 {
        return Err(format!(
            "expected 4 comma-separated numbers x1,x2,x3,x4, got {}",
            parts.len()
        ));
    }
    let mut x = [0.0; 4];
    for (i, p) in parts.iter().enumerate() {
        let v: f64 = p
            .parse()
            .map_err(|_| format!("x{} = '{p}' is not a number", i + 1))?;
        if !v.is_finite() {
            return Err(format!("x{} = {p} is not finite", i + 1));
        }
        x[i] = v;
    }
    Ok(x)
}

/// Parses a strictly positive finite number.
pub fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} must be positive and finite"))
    }
}

/// Parses the relative tolerance of an integration: positive and below 1 (at 1 or above a step
/// may be wrong by as much as the solution itself).
pub fn relative_tolerance(s: &str) -> Result<f64, String> {
    let v = positive(s)?;
    if v < 1.0 {
        Ok(v)
    } else {
        Err(format!(
            "{s} must be below 1: a relative tolerance of 1 or more allows errors as large as the solution"
        ))
    }
}

/// Parses a non-negative finite number.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} must be non-negative and finite"))
    }
}
