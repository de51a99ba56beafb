//! The rolling wheelset of Knudsen, Feldberg & True (1992), eqs (1)-(14): 4 states
//! `x = (x1, x2, x3, x4)` = lateral displacement, its rate, yaw angle, its rate; parameters of
//! table 1 ([`Params`]). The section of figures 11-14 is `x2 = 0` with `x1` at a maximum.

use anyhow::{Context, Result, bail};
use hunting_analysis::section::ContactRule;
use hunting_models::{
    Params, PlausibilityWarning, Wheelset, wheelset_state_warnings, wheelset_warnings,
};

use super::{Laws, ModelSpec, SectionSpec, overridden};
use crate::model_args::ModelArgs;

/// The wheelset's [`ModelSpec`].
#[derive(Debug)]
pub struct WheelsetSpec;

impl ModelSpec<4> for WheelsetSpec {
    type Params = Params;
    type Model<L: Laws> = Wheelset<L::Creep, L::Flange>;
    const NAME: &'static str = "wheelset";
    const TITLE: &'static str = "the wheelset";
    const STATE_NAMES: [&'static str; 4] = ["x1", "x2", "x3", "x4"];
    const STATE_UNITS: [&'static str; 4] = ["m", "m/s", "rad", "rad/s"];
    const SECTION: SectionSpec = SectionSpec {
        index: 1,
        measure: 0,
    };
    const HOPF_TO: f64 = 50.0;

    /// The spectrum spans about 20 1/s at the speeds of the paper's figures: 1 s (as before
    /// the model layer, whatever the speed).
    fn lyapunov_interval(_speed: f64) -> f64 {
        1.0
    }
    const SECTION_Y: usize = 2;

    /// The labels of the paper's figures.
    fn axis_label(i: usize) -> String {
        [
            "lateral displacement x₁ [m]",
            "lateral velocity x₂ [m/s]",
            "yaw angle x₃ [rad]",
            "yaw rate x₄ [rad/s]",
        ]
        .get(i)
        .map_or_else(String::new, |s| (*s).to_string())
    }

    fn params(args: &ModelArgs, speed: Option<f64>) -> Result<Params> {
        if let Some(name) = &args.set_name {
            bail!(
                "--set-name {name}: the wheelset has no named parameter sets (its default is table 1)"
            );
        }
        let p = match &args.params {
            Some(path) => Params::from_toml_str(&args.read_params_file(path)?)
                .with_context(|| format!("in parameter file {}", path.display()))?,
            None => Params::default(),
        };
        overridden(p, args, speed)
    }

    fn build<L: Laws>(p: Params) -> Result<Self::Model<L>> {
        Ok(Wheelset::with_laws(p)?)
    }

    fn speed(p: &Params) -> f64 {
        p.v
    }

    fn delta(p: &Params) -> f64 {
        p.delta
    }

    fn note(_: &Params) -> Option<String> {
        None
    }

    fn to_toml(p: &Params) -> String {
        p.to_commented_toml()
    }

    fn plot_names() -> (&'static str, &'static str) {
        ("x₁", "x₂")
    }

    fn identity(p: &Params) -> Result<String> {
        let mut q = *p;
        q.v = 0.0;
        Ok(serde_json::to_string(&q)?)
    }

    fn contacts() -> ContactRule {
        ContactRule::flanges()
    }

    fn plausibility(p: &Params) -> Vec<PlausibilityWarning> {
        wheelset_warnings(p, None)
    }

    fn state_plausibility(x: &[f64; 4]) -> Vec<PlausibilityWarning> {
        wheelset_state_warnings(x)
    }

    fn flange_states(p: &Params) -> Vec<(String, [f64; 4])> {
        [1.0, 1.5, 2.0]
            .iter()
            .map(|f| {
                (
                    format!("x1 = {f} delta, at rest"),
                    [f * p.delta, 0.0, 0.0, 0.0],
                )
            })
            .collect()
    }
}
