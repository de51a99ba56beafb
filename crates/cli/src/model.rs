//! The model layer: which vehicle and which laws a command runs, turned into types in one
//! place ([`with_model!`]).
//!
//! A vehicle is described once by a [`ModelSpec`] (its name, its state coordinates and units,
//! its parameter set and how to read it, its Poincare section, its flange contacts, its
//! provenance note) and its force laws by a [`Laws`] bundle (creep law, flange law). Every
//! model command is a generic `run_with::<M, L, N, D>` over a spec `M: ModelSpec<N>` with `N`
//! states and `D = N (N + 1)` components of the variational equations (the state and its
//! `N x N` fundamental matrix), and [`with_model!`] is the only `match` from the command line's
//! `--model`, `--creep` and `--flange` to those types. Adding a model is a file implementing
//! [`ModelSpec`] and one line in [`with_model!`] (`docs/architecture.md`).
//!
//! The state of a command line, `--x0`, is read against the model's coordinates
//! ([`resolve_state`]): `N` comma-separated numbers in the order of
//! [`ModelSpec::STATE_NAMES`], or named coordinates `q1=0.005,dq3=0.1` (the others zero).

pub mod bogie;
pub mod wheelset;

use std::fmt::Debug;

use anyhow::{Context, Result, bail};
use hunting_analysis::section::ContactRule;
use hunting_models::params_file::apply_override_to;
use hunting_models::{
    CreepLaw, DeadBandSpring, FlangeLaw, LinearKalker, Parametric, PlausibilityWarning, Symmetry,
    VermeulenJohnson,
};
use hunting_ode::System;
use serde::Serialize;

pub use bogie::BogieSpec;
pub use wheelset::WheelsetSpec;

use crate::model_args::ModelArgs;

/// `--model`: the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum ModelKind {
    /// The rolling wheelset of Knudsen, Feldberg & True (1992), 4 states.
    #[default]
    Wheelset,
    /// A Cooperrider-type two-axle bogie, 14 states (a reconstruction).
    Bogie,
}

/// `--creep`: the creep force law of every wheel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum CreepKind {
    /// Vermeulen & Johnson (1964) with cubic saturation, eqs (3)-(7) of the paper.
    #[default]
    VermeulenJohnson,
    /// Kalker's linear law `F = C xi` (no saturation).
    Linear,
}

/// `--flange`: the flange force law of every wheelset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum FlangeKind {
    /// The dead-band spring of eq (8): `k0 (|x| - delta)` beyond the clearance `delta`.
    #[default]
    DeadBand,
}

/// A pair of force laws, as types.
pub trait Laws: Debug + 'static {
    /// The creep force law.
    type Creep: CreepLaw + Send + Sync + 'static;
    /// The flange force law.
    type Flange: FlangeLaw + Send + Sync + 'static;
    /// `--creep` name of the creep law.
    const CREEP: &'static str;
    /// `--flange` name of the flange law.
    const FLANGE: &'static str;
}

/// The paper's laws: Vermeulen-Johnson creep, dead-band flange spring.
#[derive(Debug)]
pub struct PaperLaws;
impl Laws for PaperLaws {
    type Creep = VermeulenJohnson;
    type Flange = DeadBandSpring;
    const CREEP: &'static str = "vermeulen-johnson";
    const FLANGE: &'static str = "dead-band";
}

/// Linear Kalker creep, dead-band flange spring.
#[derive(Debug)]
pub struct LinearLaws;
impl Laws for LinearLaws {
    type Creep = LinearKalker;
    type Flange = DeadBandSpring;
    const CREEP: &'static str = "linear";
    const FLANGE: &'static str = "dead-band";
}

/// The section `x[index] = 0` that the Poincare commands use, crossed falling at the maxima of
/// `x[measure]` (`x[index]` is the rate of `x[measure]`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SectionSpec {
    /// The component that is zero on the section.
    pub index: usize,
    /// The component whose maxima the section records (the amplitude).
    pub measure: usize,
}

/// One vehicle model, as the command line sees it.
pub trait ModelSpec<const N: usize>: 'static {
    /// The validated parameter set.
    type Params: Copy + Debug + Serialize + Send + Sync;
    /// The model with force laws `L`.
    type Model<L: Laws>: System<N> + Parametric + Symmetry<N> + Clone + Debug + Send + Sync;
    /// `--model` name.
    const NAME: &'static str;
    /// What the model is, in a few words (for summaries and plot titles).
    const TITLE: &'static str;
    /// The names of the state components (CSV headers, `--x0 NAME=VALUE`).
    const STATE_NAMES: [&'static str; N];
    /// The units of the state components.
    const STATE_UNITS: [&'static str; N];
    /// The Poincare section of `section`, `return-map` and `sweep`.
    const SECTION: SectionSpec;
    /// The default upper end of `hunting hopf`'s search [m/s].
    const HOPF_TO: f64;
    /// The default longest time between re-orthonormalisations of `hunting lyapunov` at
    /// `speed` [s]: short enough that the spread of the exponents over one interval,
    /// `(lambda_1 - lambda_N) dt`, stays far below `ln(1/eps) = 36`, where the tangent vectors
    /// become numerically dependent.
    fn lyapunov_interval(speed: f64) -> f64;
    /// The component `hunting section` plots against the measure by default.
    const SECTION_Y: usize;

    /// The axis label of state component `i` in plots.
    fn axis_label(i: usize) -> String {
        format!("{} [{}]", Self::STATE_NAMES[i], Self::STATE_UNITS[i])
    }

    /// The names of the section's measure and coordinate in plot titles (the wheelset: `x₁`,
    /// `x₂`, as in the paper's figures).
    fn plot_names() -> (&'static str, &'static str) {
        (
            Self::STATE_NAMES[Self::SECTION.measure],
            Self::STATE_NAMES[Self::SECTION.index],
        )
    }

    /// The parameters with the speed set to zero, as JSON: what identifies a sweep's
    /// parameters in its journal (the speed is swept).
    ///
    /// # Errors
    /// Parameters that do not serialise.
    fn identity(p: &Self::Params) -> Result<String>;

    /// The component named `name`.
    ///
    /// # Errors
    /// A name that is not a coordinate of the model; the message lists them.
    fn coordinate(name: &str) -> Result<usize> {
        Self::STATE_NAMES
            .iter()
            .position(|n| *n == name)
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "the {} has no coordinate '{name}'; its coordinates are {}",
                    Self::NAME,
                    Self::STATE_NAMES.join(",")
                )
            })
    }

    /// The parameters of the command line: the model's defaults (or a named set), a TOML
    /// file, `--set` overrides, then `speed` when given; validated.
    ///
    /// # Errors
    /// An unreadable or invalid file, an unknown name or an inadmissible value.
    fn params(args: &ModelArgs, speed: Option<f64>) -> Result<Self::Params>;

    /// The model with laws `L` and parameters `p`.
    ///
    /// # Errors
    /// Parameters outside their ranges.
    fn build<L: Laws>(p: Self::Params) -> Result<Self::Model<L>>;

    /// The speed `V` [m/s].
    fn speed(p: &Self::Params) -> f64;

    /// The flange clearance `delta` [m].
    fn delta(p: &Self::Params) -> f64;

    /// What outputs must say about where the model and its parameters come from, if anything
    /// (the bogie: a reconstruction, and which set).
    fn note(p: &Self::Params) -> Option<String>;

    /// The parameters as a commented TOML file that reads back unchanged.
    fn to_toml(p: &Self::Params) -> String;

    /// Which switching-surface crossings are flange contacts, and their letters.
    fn contacts() -> ContactRule;

    /// States at rest in flange contact (`1`, `1.5` and `2` times the clearance), added to the
    /// attractor searches of `critical`: `(label, state)`.
    fn flange_states(p: &Self::Params) -> Vec<(String, [f64; N])>;

    /// The parameters outside the range the model was made for (`hunting_models::plausibility`).
    fn plausibility(p: &Self::Params) -> Vec<PlausibilityWarning>;

    /// The components of a state outside the range the model was made for.
    fn state_plausibility(x: &[f64; N]) -> Vec<PlausibilityWarning>;
}

/// The plausibility warnings printed by this process, in order, each once.
static PRINTED: std::sync::Mutex<Vec<String>> = std::sync::Mutex::new(Vec::new());

/// Prints each plausibility warning to stderr (`warning: ...`) the first time this process
/// meets it, so that a command that builds its model many times (a map, a reproduction)
/// warns once; returns all of `warnings` as text, for a JSON summary. The printed ones are
/// kept for the command's JSON summary ([`printed_implausible`]).
pub fn warn_implausible(warnings: &[PlausibilityWarning]) -> Vec<String> {
    let texts: Vec<String> = warnings.iter().map(ToString::to_string).collect();
    let mut printed = PRINTED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    for t in &texts {
        if !printed.contains(t) {
            eprintln!("warning: {t}");
            printed.push(t.clone());
        }
    }
    texts
}

/// Every plausibility warning this process has printed ([`warn_implausible`]), in order:
/// the `warnings` of the JSON summary of a command, whatever built its models.
pub fn printed_implausible() -> Vec<String> {
    PRINTED
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .clone()
}

/// A built model with its parameters: what a command works on.
pub struct Loaded<M: ModelSpec<N>, L: Laws, const N: usize> {
    /// The model.
    pub model: M::Model<L>,
    /// Its parameters.
    pub params: M::Params,
    /// The plausibility warnings of the parameters (printed once by [`Loaded::new`]).
    pub warnings: Vec<String>,
}

impl<M: ModelSpec<N>, L: Laws, const N: usize> Loaded<M, L, N> {
    /// The model of the command line, with the speed overridden by `speed` when given.
    ///
    /// # Errors
    /// As [`ModelSpec::params`] and [`ModelSpec::build`].
    pub fn new(args: &ModelArgs, speed: Option<f64>) -> Result<Self> {
        let params = M::params(args, speed)?;
        Ok(Self {
            model: M::build::<L>(params)?,
            params,
            warnings: warn_implausible(&M::plausibility(&params)),
        })
    }

    /// The speed `V` [m/s].
    pub fn speed(&self) -> f64 {
        M::speed(&self.params)
    }

    /// The provenance record of the model: its name, laws, parameters and note.
    ///
    /// # Errors
    /// Parameters that do not serialise (never for the built-in models).
    pub fn parameters_json(&self) -> Result<serde_json::Value> {
        let mut v = serde_json::to_value(self.params)?;
        if M::NAME != WheelsetSpec::NAME || L::CREEP != PaperLaws::CREEP {
            // The wheelset with the paper's laws keeps its record as it always was.
            v = serde_json::json!({
                "model": M::NAME,
                "creep": L::CREEP,
                "flange": L::FLANGE,
                "values": v,
                "note": M::note(&self.params),
            });
        }
        Ok(v)
    }

    /// Prints [`Loaded::banner`] to `out`, one line each.
    ///
    /// # Errors
    /// `out` cannot be written.
    pub fn print_banner(&self, out: &mut dyn std::io::Write) -> std::io::Result<()> {
        for line in self.banner() {
            writeln!(out, "{line}")?;
        }
        Ok(())
    }

    /// Lines to print before a summary: the model's note, when it has one, and the laws when
    /// they are not the paper's.
    pub fn banner(&self) -> Vec<String> {
        let mut lines = Vec::new();
        if let Some(n) = M::note(&self.params) {
            lines.push(format!("model {}: {n}", M::NAME));
        }
        if L::CREEP != PaperLaws::CREEP {
            lines.push(format!("creep law: {}", L::CREEP));
        }
        lines
    }
}

/// `p` (the model's defaults, a named set or a file) with the command line's `--set NAME=VALUE`
/// overrides applied in order, then the speed `V = speed` when given.
///
/// # Errors
/// An unknown name or an inadmissible value; the message names the option.
fn overridden<P: Parametric>(mut p: P, args: &ModelArgs, speed: Option<f64>) -> Result<P> {
    for s in &args.set {
        apply_override_to(&mut p, s).with_context(|| format!("in --set {s}"))?;
    }
    if let Some(v) = speed {
        apply_override_to(&mut p, &format!("V={v}")).context("in --speed")?;
    }
    Ok(p)
}

/// Runs `$f::<Spec, Laws, N, D>($args...)` for the model and laws chosen in `$choice` (a
/// [`ModelArgs`]): the one place where the command line's choice becomes types. With
/// `at $speed` the model is built first, at `$speed` when given ([`Loaded::new`]), and passed
/// to `$f` before `$args`.
macro_rules! with_model {
    ($choice:expr, at $speed:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        $crate::model::with_model!(
            @types $choice, $f, [$crate::model::Loaded::new(&$choice, $speed)?], [$($arg),*]
        )
    };
    ($choice:expr, $f:ident ( $($arg:expr),* $(,)? )) => {
        $crate::model::with_model!(@types $choice, $f, [], [$($arg),*])
    };
    (@types $choice:expr, $f:ident, [$($first:expr)?], [$($arg:expr),*]) => {{
        use $crate::model::{CreepKind, FlangeKind, ModelKind};
        use $crate::model::{BogieSpec, LinearLaws, PaperLaws, WheelsetSpec};
        match ($choice.model, $choice.creep, $choice.flange) {
            (ModelKind::Wheelset, CreepKind::VermeulenJohnson, FlangeKind::DeadBand) => {
                $f::<WheelsetSpec, PaperLaws, 4, 20>($($first,)? $($arg),*)
            }
            (ModelKind::Wheelset, CreepKind::Linear, FlangeKind::DeadBand) => {
                $f::<WheelsetSpec, LinearLaws, 4, 20>($($first,)? $($arg),*)
            }
            (ModelKind::Bogie, CreepKind::VermeulenJohnson, FlangeKind::DeadBand) => {
                $f::<BogieSpec, PaperLaws, 14, 210>($($first,)? $($arg),*)
            }
            (ModelKind::Bogie, CreepKind::Linear, FlangeKind::DeadBand) => {
                $f::<BogieSpec, LinearLaws, 14, 210>($($first,)? $($arg),*)
            }
        }
    }};
}
pub(crate) use with_model;

/// The state of `--x0` for a model with coordinates `names`: `None` gives `first` in the first
/// coordinate and zeros elsewhere; otherwise `N` comma-separated numbers, or comma-separated
/// `NAME=VALUE` pairs (the coordinates not named are zero).
///
/// # Errors
/// A wrong count, an unknown or repeated name, or a value that is not a finite number; the
/// message names the model's coordinates.
pub fn resolve_state<const N: usize>(
    given: Option<&str>,
    first: f64,
    model: &str,
    names: &[&str; N],
) -> Result<[f64; N]> {
    let mut x = [0.0; N];
    let Some(s) = given else {
        x[0] = first;
        return Ok(x);
    };
    let coords = names.join(",");
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let named = parts.iter().any(|p| p.contains('='));
    if !named && parts.len() != N {
        bail!(
            "--x0: the {model} has {N} states ({coords}); expected {N} comma-separated numbers or NAME=VALUE pairs, got {} numbers",
            parts.len()
        );
    }
    let mut seen = [false; N];
    for (k, p) in parts.iter().enumerate() {
        let (i, text) = if named {
            let Some((name, value)) = p.split_once('=') else {
                bail!("--x0: '{p}' is not NAME=VALUE (do not mix numbers and names)");
            };
            let name = name.trim();
            let Some(i) = names.iter().position(|n| *n == name) else {
                bail!("--x0: the {model} has no coordinate '{name}'; its coordinates are {coords}");
            };
            if seen[i] {
                bail!("--x0: coordinate '{name}' given twice");
            }
            seen[i] = true;
            (i, value.trim())
        } else {
            (k, *p)
        };
        let v: f64 = text
            .parse()
            .map_err(|_| anyhow::anyhow!("--x0: {} = '{text}' is not a number", names[i]))?;
        if !v.is_finite() {
            bail!("--x0: {} = {text} is not finite", names[i]);
        }
        x[i] = v;
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAMES: [&str; 4] = ["x1", "x2", "x3", "x4"];

    #[test]
    fn positional_and_named_states() {
        let x = resolve_state(Some("1,2,3,4"), 0.0, "wheelset", &NAMES).unwrap();
        assert_eq!(x, [1.0, 2.0, 3.0, 4.0]);
        let x = resolve_state(Some("x3=0.5"), 0.0, "wheelset", &NAMES).unwrap();
        assert_eq!(x, [0.0, 0.0, 0.5, 0.0]);
        let x = resolve_state(None, 0.001, "wheelset", &NAMES).unwrap();
        assert_eq!(x, [0.001, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn wrong_states_are_clear_errors() {
        let e = resolve_state(Some("1,2"), 0.0, "wheelset", &NAMES).unwrap_err();
        assert!(e.to_string().contains("x1,x2,x3,x4"), "{e}");
        let e = resolve_state(Some("q1=1"), 0.0, "wheelset", &NAMES).unwrap_err();
        assert!(e.to_string().contains("no coordinate 'q1'"), "{e}");
        assert!(resolve_state(Some("x1=1,x1=2"), 0.0, "wheelset", &NAMES).is_err());
        assert!(resolve_state(Some("x1=nan"), 0.0, "wheelset", &NAMES).is_err());
    }
}
