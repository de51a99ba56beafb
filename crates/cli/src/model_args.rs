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
