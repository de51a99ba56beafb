//! The two-axle bogie (`hunting_models::bogie`): 14 states `(q1..q7, dq1..dq7)`, the leading
//! wheelset's lateral displacement `q1` first. Parameters: a built-in set (`--set-name L|M|S`,
//! default L) under the file and the overrides. The section is the leading wheelset's
//! `dq1 = 0` with `q1` at a maximum, the analogue of the wheelset's `x2 = 0`. Every output says
//! that the model is a reconstruction and which set it used ([`BogieParams::provenance`]).

use anyhow::{Context, Result};
use hunting_analysis::section::{ContactRule, ContactSurface};
use hunting_models::params_file::read_toml_onto;
use hunting_models::{
    BOGIE_CONTACTS, BOGIE_STATE_NAMES, BOGIE_STATE_UNITS, Bogie, BogieParams, BogieSet,
    PlausibilityWarning, bogie_state_warnings, bogie_warnings,
};

use super::{Laws, ModelSpec, SectionSpec, overridden};
use crate::model_args::ModelArgs;

/// The bogie's [`ModelSpec`].
#[derive(Debug)]
pub struct BogieSpec;

impl ModelSpec<14> for BogieSpec {
    type Params = BogieParams;
    type Model<L: Laws> = Bogie<L::Creep, L::Flange>;
    const NAME: &'static str = "bogie";
    const TITLE: &'static str = "the bogie (a reconstruction)";
    const STATE_NAMES: [&'static str; 14] = BOGIE_STATE_NAMES;
    const STATE_UNITS: [&'static str; 14] = BOGIE_STATE_UNITS;
    const SECTION: SectionSpec = SectionSpec {
        index: 7,
        measure: 0,
    };
    const HOPF_TO: f64 = 100.0;

    /// The spectrum spans about `23600 / V` 1/s (set S: -910 1/s at 26 m/s, -2363 at 10,
    /// -4719 at 5: the creep damping `C / V`), so the wheelset's 1 s made the tangent vectors
    /// dependent at the first re-orthonormalisation: `0.02 min(1, V / 30 m/s)` s keeps the
    /// spread per interval below about 16.
    fn lyapunov_interval(speed: f64) -> f64 {
        0.02 * (speed / 30.0).min(1.0)
    }
    const SECTION_Y: usize = 1;

    fn params(args: &ModelArgs, speed: Option<f64>) -> Result<BogieParams> {
        let set: BogieSet = match &args.set_name {
            Some(name) => name.parse()?,
            None => BogieSet::L,
        };
        let p = match &args.params {
            Some(path) => read_toml_onto(&args.read_params_file(path)?, set.params())
                .with_context(|| format!("in parameter file {}", path.display()))?,
            None => set.params(),
        };
        overridden(p, args, speed)
    }

    fn build<L: Laws>(p: BogieParams) -> Result<Self::Model<L>> {
        Ok(Bogie::with_laws(p)?)
    }

    fn speed(p: &BogieParams) -> f64 {
        p.v
    }

    fn delta(p: &BogieParams) -> f64 {
        p.delta
    }

    fn note(p: &BogieParams) -> Option<String> {
        Some(p.provenance())
    }

    fn to_toml(p: &BogieParams) -> String {
        let header = format!(
            "# Bogie parameters ({}).\n# SI units. Every key is optional: a missing key keeps the set's value.\n",
            p.provenance()
        );
        p.to_commented_toml(&header)
    }

    fn identity(p: &BogieParams) -> Result<String> {
        let mut q = *p;
        q.v = 0.0;
        Ok(format!("bogie {}", serde_json::to_string(&q)?))
    }

    /// [`BOGIE_CONTACTS`]: `R`, `L` for the leading wheelset, `r`, `l` for the trailing one.
    fn contacts() -> ContactRule {
        ContactRule::new(
            &BOGIE_CONTACTS.map(|(enter_rising, symbol)| ContactSurface {
                enter_rising,
                symbol,
            }),
        )
        .expect("four surfaces with ASCII letters form a contact rule")
    }

    fn plausibility(p: &BogieParams) -> Vec<PlausibilityWarning> {
        bogie_warnings(p, None)
    }

    fn state_plausibility(x: &[f64; 14]) -> Vec<PlausibilityWarning> {
        bogie_state_warnings(x)
    }

    fn flange_states(p: &BogieParams) -> Vec<(String, [f64; 14])> {
        [1.0, 1.5, 2.0]
            .iter()
            .map(|f| {
                let mut y = [0.0; 14];
                y[0] = f * p.delta;
                y[2] = f * p.delta;
                (format!("q1 = q3 = {f} delta, at rest"), y)
            })
            .collect()
    }
}
