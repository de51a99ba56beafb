//! Model options from the command line: `--model` (the vehicle), `--creep` and `--flange` (the
//! force laws), `--set-name` (a built-in parameter set), `--params FILE.toml` and
//! `--set NAME=VALUE`. The model's [`crate::model::ModelSpec`] reads them: defaults (or the
//! named set), then the file, then the overrides, then a command's own `--speed`; validated
//! before any computation sees them.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use hunting_models::{Params, Wheelset};

use crate::model::{CreepKind, FlangeKind, ModelKind};

/// Model options shared by every command that builds a model.
#[derive(Debug, Clone, clap::Args)]
pub struct ModelArgs {
    /// The vehicle: the 1992 wheelset (4 states) or the two-axle bogie (14 states, a
    /// reconstruction).
    #[arg(long, value_enum, default_value_t = ModelKind::Wheelset)]
    pub model: ModelKind,
    /// Built-in parameter set of the model (the bogie: L, M or S; default L).
    #[arg(long, value_name = "NAME")]
    pub set_name: Option<String>,
    /// The creep force law of every wheel.
    #[arg(long, value_enum, default_value_t = CreepKind::VermeulenJohnson)]
    pub creep: CreepKind,
    /// The flange force law of every wheelset.
    #[arg(long, value_enum, default_value_t = FlangeKind::DeadBand)]
    pub flange: FlangeKind,
    /// TOML parameter file (see `hunting params`); missing keys keep the model's defaults
    /// (the wheelset: table 1; the bogie: the set of --set-name).
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Override one parameter, e.g. `--set G=8.08e10` (repeatable; applied after --params).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}

/// The model and one speed: the options of the commands that study the model at a single
/// speed (`eigen`, `simulate`).
#[derive(Debug, Clone, clap::Args)]
pub struct ModelAtSpeed {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Speed V [m/s] (default: the parameter set's V).
    #[arg(long, value_parser = crate::options::positive)]
    pub speed: Option<f64>,
}

impl ModelArgs {
    /// The text of a parameter file.
    ///
    /// # Errors
    /// A file that cannot be read.
    pub fn read_params_file(&self, path: &Path) -> Result<String> {
        std::fs::read_to_string(path)
            .with_context(|| format!("cannot read parameter file {}", path.display()))
    }

    /// The wheelset with the paper's laws, for the commands that know no other model
    /// (`symbolic`); another `--model`, `--creep` or `--set-name` is an error.
    ///
    /// # Errors
    /// Another model or law, or invalid parameters.
    pub fn wheelset_only(&self, command: &str, speed: Option<f64>) -> Result<Wheelset> {
        self.require_wheelset(command)?;
        let p: Params =
            <crate::model::WheelsetSpec as crate::model::ModelSpec<4>>::params(self, speed)?;
        Ok(Wheelset::new(p)?)
    }

    /// Fails unless the options choose the wheelset with the paper's laws.
    ///
    /// # Errors
    /// Another `--model`, `--creep` or a `--set-name`.
    pub fn require_wheelset(&self, command: &str) -> Result<()> {
        if self.model != ModelKind::Wheelset
            || self.creep != CreepKind::VermeulenJohnson
            || self.set_name.is_some()
        {
            bail!(
                "`hunting {command}` runs only the wheelset with the paper's laws (no --model, --creep or --set-name)"
            );
        }
        Ok(())
    }
}
