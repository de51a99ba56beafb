//! The study specification, read from TOML: the model, which parameters vary and how, the
//! design, the quantities per sample, the settings of the critical-speed computation and of
//! the statistics. Every error names the field it is about (`parameter[2].high`, with the
//! parameter's name), and nothing is computed before the whole file is valid.
//!
//! ```toml
//! quantities = ["V_L", "V_NL", "width"]
//! [model]                  # optional: the wheelset with table 1
//! name = "wheelset"
//! set = { mu = 0.15 }      # fixed overrides of the base parameter set
//! [design]
//! kind = "saltelli"        # monte-carlo | sobol | saltelli | grid
//! samples = 64             # saltelli: base samples N (N (d + 2) evaluations)
//! seed = 2014
//! [[parameter]]
//! name = "k2"
//! distribution = "uniform" # uniform | log-uniform | normal | grid
//! low = 1.0e6
//! high = 2.0e6
//! ```

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::StudyError;
use super::dist::Distribution;
use super::sobol::MAX_DIMENSIONS;

/// The quantity computed per sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Quantity {
    /// `V_L`, the linear critical speed (Hopf point) [m/s].
    #[serde(rename = "V_L")]
    LinearSpeed,
    /// `V_NL`, the nonlinear critical speed [m/s].
    #[serde(rename = "V_NL")]
    NonlinearSpeed,
    /// The bistable width `V_L - V_NL` [m/s].
    #[serde(rename = "width")]
    Width,
    /// The error estimate of `V_NL` [m/s].
    #[serde(rename = "V_NL_error")]
    NonlinearError,
    /// The amplitude (maximum of the measured coordinate) of the orbit at `V_NL`.
    #[serde(rename = "amplitude")]
    Amplitude,
    /// The period of the orbit at `V_NL` [s].
    #[serde(rename = "period")]
    Period,
    /// The period of the oscillation born at the Hopf point, `2 pi / omega` [s].
    #[serde(rename = "hopf_period")]
    HopfPeriod,
}

/// Every quantity, in the order of its name list.
pub const QUANTITIES: [Quantity; 7] = [
    Quantity::LinearSpeed,
    Quantity::NonlinearSpeed,
    Quantity::Width,
    Quantity::NonlinearError,
    Quantity::Amplitude,
    Quantity::Period,
    Quantity::HopfPeriod,
];

impl Quantity {
    /// The name in specs and column headers.
    pub fn name(self) -> &'static str {
        match self {
            Self::LinearSpeed => "V_L",
            Self::NonlinearSpeed => "V_NL",
            Self::Width => "width",
            Self::NonlinearError => "V_NL_error",
            Self::Amplitude => "amplitude",
            Self::Period => "period",
            Self::HopfPeriod => "hopf_period",
        }
    }

    /// The unit.
    pub fn unit(self) -> &'static str {
        match self {
            Self::LinearSpeed | Self::NonlinearSpeed | Self::Width | Self::NonlinearError => "m/s",
            Self::Amplitude => "m",
            Self::Period | Self::HopfPeriod => "s",
        }
    }

    /// Whether it needs the periodic branch (V_NL), not only the Hopf point.
    pub fn needs_branch(self) -> bool {
        !matches!(self, Self::LinearSpeed | Self::HopfPeriod)
    }

    fn parse(s: &str) -> Option<Self> {
        QUANTITIES.into_iter().find(|q| q.name() == s)
    }
}

/// The design: how the sample points are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DesignKind {
    /// Independent pseudo-random points (seeded xoshiro256**).
    MonteCarlo,
    /// A scrambled Sobol sequence.
    Sobol,
    /// Saltelli's scheme for Sobol indices: matrices A, B and AB_i from a scrambled Sobol
    /// sequence in 2d dimensions.
    Saltelli,
    /// Every combination of the parameters' grid values.
    Grid,
}

/// The `[design]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignSpec {
    /// The design.
    pub kind: DesignKind,
    /// The number of samples (Saltelli: the base samples N); not used by the grid.
    #[serde(default)]
    pub samples: usize,
    /// The seed of the random points and of the scrambling.
    #[serde(default = "default_seed")]
    pub seed: u64,
}

fn default_seed() -> u64 {
    1
}

/// The `[model]` table: the base parameter set the varied parameters are set on.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// The model (`wheelset` or `bogie`; default the wheelset).
    #[serde(default)]
    pub name: Option<String>,
    /// A built-in parameter set of the model.
    #[serde(default)]
    pub set_name: Option<String>,
    /// The creep law (`vermeulen-johnson` or `linear`).
    #[serde(default)]
    pub creep: Option<String>,
    /// Fixed overrides of the base set.
    #[serde(default)]
    pub set: BTreeMap<String, f64>,
}

/// The `[critical]` table: settings of the critical-speed computation per sample.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CriticalSpec {
    /// Lower end of the Hopf search [m/s].
    #[serde(default = "default_from")]
    pub from: f64,
    /// Upper end of the Hopf search [m/s].
    #[serde(default = "default_to")]
    pub to: f64,
    /// Largest speed step of the branch [m/s].
    #[serde(default = "default_max_step")]
    pub max_step: f64,
    /// Relative tolerance of the shooting's integration.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Recompute each branch at tolerances / 10 for `V_NL`'s error estimate (doubles the
    /// cost; without it the error is the location bracket).
    #[serde(default)]
    pub convergence: bool,
}

fn default_from() -> f64 {
    1.0
}
fn default_to() -> f64 {
    200.0
}
fn default_max_step() -> f64 {
    0.25
}
fn default_rtol() -> f64 {
    1e-11
}

impl Default for CriticalSpec {
    fn default() -> Self {
        Self {
            from: default_from(),
            to: default_to(),
            max_step: default_max_step(),
            rtol: default_rtol(),
            convergence: false,
        }
    }
}

/// The `[statistics]` table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StatisticsSpec {
    /// Bootstrap resamples of the Sobol indices.
    #[serde(default = "default_bootstrap")]
    pub bootstrap: usize,
    /// Level of the bootstrap confidence intervals.
    #[serde(default = "default_confidence")]
    pub confidence: f64,
    /// The quantiles reported.
    #[serde(default = "default_quantiles")]
    pub quantiles: Vec<f64>,
}

fn default_bootstrap() -> usize {
    1000
}
fn default_confidence() -> f64 {
    0.95
}
fn default_quantiles() -> Vec<f64> {
    vec![0.05, 0.25, 0.5, 0.75, 0.95]
}

impl Default for StatisticsSpec {
    fn default() -> Self {
        Self {
            bootstrap: default_bootstrap(),
            confidence: default_confidence(),
            quantiles: default_quantiles(),
        }
    }
}

/// One varied parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParameterSpec {
    /// The model's name of the parameter (as `hunting params` lists it).
    pub name: String,
    /// Its distribution.
    #[serde(flatten)]
    pub distribution: Distribution,
}

/// A whole, validated study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudySpec {
    /// The quantities per sample.
    pub quantities: Vec<Quantity>,
    /// The base parameter set.
    #[serde(default)]
    pub model: ModelSpec,
    /// The design.
    pub design: DesignSpec,
    /// The critical-speed settings.
    #[serde(default)]
    pub critical: CriticalSpec,
    /// The statistics settings.
    #[serde(default)]
    pub statistics: StatisticsSpec,
    /// The varied parameters, in order.
    #[serde(rename = "parameter")]
    pub parameters: Vec<ParameterSpec>,
}

/// The TOML form: quantities as names, checked by [`StudySpec::from_toml`].
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    quantities: Vec<String>,
    #[serde(default)]
    model: ModelSpec,
    design: DesignSpec,
    #[serde(default)]
    critical: CriticalSpec,
    #[serde(default)]
    statistics: StatisticsSpec,
    #[serde(default, rename = "parameter")]
    parameters: Vec<ParameterSpec>,
}

fn field(field: impl Into<String>, fault: FieldFault) -> StudyError {
    StudyError::Field {
        field: field.into(),
        fault,
    }
}

/// Why a model refuses to vary a parameter of a study (the answer of the `range` callback of
/// [`StudySpec::check_parameters`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Refusal {
    /// The model has no parameter of that name (its error lists the valid ones).
    #[error(transparent)]
    Unknown(#[from] hunting_models::ParamError),
    /// The parameter is the speed the critical speeds are searched in.
    #[error("'{0}' is the speed the critical speeds are searched in; it cannot vary")]
    IsTheSpeed(String),
    /// The model accepts neither 0 nor the smallest positive value (a sign switch or a count).
    #[error("'{0}' takes no continuous range of values (see `hunting params`)")]
    NoContinuousRange(String),
}

/// What is wrong with a field of a study spec ([`StudyError::Field`]), with the values.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FieldFault {
    /// A quantity name that is not one of [`QUANTITIES`].
    #[error("unknown quantity '{name}'; the quantities are {}", known.join(", "))]
    UnknownQuantity {
        /// The name given.
        name: String,
        /// The known names.
        known: Vec<&'static str>,
    },
    /// No quantity.
    #[error("name at least one quantity")]
    NoQuantity,
    /// A quantity given twice.
    #[error("'{0}' given twice")]
    QuantityTwice(&'static str),
    /// No parameter varied.
    #[error("vary at least one parameter ([[parameter]] tables)")]
    NoParameter,
    /// A parameter varied twice.
    #[error("'{0}' varied twice")]
    VariedTwice(String),
    /// A grid design with a parameter that has no grid distribution.
    #[error("the grid design needs every parameter with distribution = \"grid\"")]
    GridNeedsGrids,
    /// No samples.
    #[error("must be at least 1")]
    NoSamples,
    /// More parameters than Saltelli's scheme supports.
    #[error(
        "Saltelli's scheme supports at most {} parameters (a Sobol sequence in {max} dimensions)",
        max / 2
    )]
    SaltelliDimensions {
        /// The most dimensions of a Sobol sequence.
        max: usize,
    },
    /// More parameters than the Sobol design supports.
    #[error("the Sobol design supports at most {max} parameters")]
    SobolDimensions {
        /// The most dimensions of a Sobol sequence.
        max: usize,
    },
    /// More than `2^32` evaluations.
    #[error("too many evaluations (at most 2^32)")]
    TooManyEvaluations,
    /// A setting that must be finite and positive.
    #[error("{0} must be finite and > 0")]
    NotPositive(f64),
    /// The start of the speed range is not below its end.
    #[error("{from} must be below critical.to = {to}")]
    NotBelow {
        /// `critical.from`.
        from: f64,
        /// `critical.to`.
        to: f64,
    },
    /// A confidence level outside `(0, 1)`.
    #[error("{0} must lie in (0, 1)")]
    Confidence(f64),
    /// A quantile outside `[0, 1]`.
    #[error("{0} must lie in [0, 1]")]
    Quantile(f64),
    /// A model setting that is not finite.
    #[error("must be finite")]
    MustBeFinite,
    /// A number that is not finite.
    #[error("{0} is not finite")]
    NotFinite(f64),
    /// The model refuses to vary the parameter.
    #[error("{0}")]
    Inadmissible(Refusal),
    /// A normal distribution's truncation is empty inside the admissible range.
    #[error("the truncation [{low}, {high}] is empty inside the admissible range")]
    EmptyInRange {
        /// The lower bound.
        low: f64,
        /// The upper bound.
        high: f64,
    },
    /// A distribution's support leaves the admissible range.
    #[error("values [{a}, {b}] leave the admissible range [{lo:e}, {hi:e}]")]
    OutsideRange {
        /// The smallest value of the distribution.
        a: f64,
        /// The largest.
        b: f64,
        /// The smallest admissible value.
        lo: f64,
        /// The largest admissible value.
        hi: f64,
    },
    /// An upper bound not above the lower one.
    #[error("{high} must be above low = {low}")]
    NotAbove {
        /// The lower bound.
        low: f64,
        /// The upper bound.
        high: f64,
    },
    /// A log-uniform distribution with a lower bound that is not positive.
    #[error("{0}: a log-uniform distribution needs low > 0")]
    LogLow(f64),
    /// A standard deviation that is not positive.
    #[error("{0} must be > 0")]
    Sd(f64),
    /// A normal distribution's truncation is empty.
    #[error("the truncation [{low}, {high}] is empty")]
    EmptyTruncation {
        /// The lower bound.
        low: f64,
        /// The upper bound.
        high: f64,
    },
    /// A grid with no value.
    #[error("list at least one value")]
    NoValues,
}

impl StudySpec {
    /// Reads and checks a spec (everything but the parameters' names and admissible ranges,
    /// which need the model: [`StudySpec::check_parameters`]).
    ///
    /// # Errors
    /// [`StudyError::Toml`] for a file that does not parse (the message names the line and
    /// the field), [`StudyError::Field`] for a value that is not allowed.
    pub fn from_toml(src: &str) -> Result<Self, StudyError> {
        let raw: Raw = toml::from_str(src).map_err(StudyError::Toml)?;
        let quantities = raw
            .quantities
            .iter()
            .enumerate()
            .map(|(k, q)| {
                Quantity::parse(q).ok_or_else(|| {
                    let fault = FieldFault::UnknownQuantity {
                        name: q.clone(),
                        known: QUANTITIES.iter().map(|q| q.name()).collect(),
                    };
                    field(format!("quantities[{k}]"), fault)
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let spec = Self {
            quantities,
            model: raw.model,
            design: raw.design,
            critical: raw.critical,
            statistics: raw.statistics,
            parameters: raw.parameters,
        };
        spec.check()?;
        Ok(spec)
    }

    fn check(&self) -> Result<(), StudyError> {
        if self.quantities.is_empty() {
            return Err(field("quantities", FieldFault::NoQuantity));
        }
        for (k, q) in self.quantities.iter().enumerate() {
            if self.quantities[..k].contains(q) {
                return Err(field(
                    format!("quantities[{k}]"),
                    FieldFault::QuantityTwice(q.name()),
                ));
            }
        }
        if self.parameters.is_empty() {
            return Err(field("parameter", FieldFault::NoParameter));
        }
        for (k, p) in self.parameters.iter().enumerate() {
            if self.parameters[..k].iter().any(|q| q.name == p.name) {
                return Err(field(
                    format!("parameter[{k}].name"),
                    FieldFault::VariedTwice(p.name.clone()),
                ));
            }
            check_distribution(&format!("parameter[{k}] ({})", p.name), &p.distribution)?;
        }
        self.check_design()?;
        self.check_settings()
    }

    fn check_design(&self) -> Result<(), StudyError> {
        let d = self.parameters.len();
        let grids = self
            .parameters
            .iter()
            .filter(|p| p.distribution.levels().is_some())
            .count();
        match self.design.kind {
            DesignKind::Grid if grids < d => {
                return Err(field("design.kind", FieldFault::GridNeedsGrids));
            }
            DesignKind::Grid => {}
            _ if self.design.samples == 0 => {
                return Err(field("design.samples", FieldFault::NoSamples));
            }
            DesignKind::Saltelli if 2 * d > MAX_DIMENSIONS => {
                return Err(field(
                    "parameter",
                    FieldFault::SaltelliDimensions {
                        max: MAX_DIMENSIONS,
                    },
                ));
            }
            DesignKind::Sobol if d > MAX_DIMENSIONS => {
                return Err(field(
                    "parameter",
                    FieldFault::SobolDimensions {
                        max: MAX_DIMENSIONS,
                    },
                ));
            }
            _ => {}
        }
        if u32::try_from(self.evaluations()).is_err() {
            return Err(field("design.samples", FieldFault::TooManyEvaluations));
        }
        Ok(())
    }

    fn check_settings(&self) -> Result<(), StudyError> {
        let c = &self.critical;
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(field(
                    format!("critical.{name}"),
                    FieldFault::NotPositive(v),
                ))
            }
        };
        positive("from", c.from)?;
        positive("to", c.to)?;
        positive("max_step", c.max_step)?;
        positive("rtol", c.rtol)?;
        if c.from >= c.to {
            return Err(field(
                "critical.from",
                FieldFault::NotBelow {
                    from: c.from,
                    to: c.to,
                },
            ));
        }
        let s = &self.statistics;
        if s.confidence <= 0.0 || s.confidence >= 1.0 || s.confidence.is_nan() {
            return Err(field(
                "statistics.confidence",
                FieldFault::Confidence(s.confidence),
            ));
        }
        if let Some(q) = s.quantiles.iter().find(|q| !(0.0..=1.0).contains(*q)) {
            return Err(field("statistics.quantiles", FieldFault::Quantile(*q)));
        }
        for (name, v) in &self.model.set {
            if !v.is_finite() {
                return Err(field(format!("model.set.{name}"), FieldFault::MustBeFinite));
            }
        }
        Ok(())
    }

    /// Checks the parameters against the model: `range(name)` is the admissible (closed)
    /// range of a parameter (a positive one: from the smallest positive double), or the reason it cannot vary (an unknown name: the message lists the valid
    /// ones). A normal distribution's missing truncation becomes that range; every
    /// distribution's support must lie inside it.
    ///
    /// # Errors
    /// [`StudyError::Field`] naming the parameter.
    pub fn check_parameters(
        &mut self,
        range: impl Fn(&str) -> Result<(f64, f64), Refusal>,
    ) -> Result<(), StudyError> {
        for (k, p) in self.parameters.iter_mut().enumerate() {
            let at = format!("parameter[{k}] ({})", p.name);
            let (lo, hi) = range(&p.name)
                .map_err(|r| field(format!("parameter[{k}].name"), FieldFault::Inadmissible(r)))?;
            if let Distribution::Normal { low, high, .. } = &mut p.distribution {
                *low = low.max(lo);
                *high = high.min(hi);
                if !(*low < *high) {
                    return Err(field(
                        format!("{at}.low"),
                        FieldFault::EmptyInRange {
                            low: *low,
                            high: *high,
                        },
                    ));
                }
            }
            let (a, b) = p.distribution.support();
            if !(a >= lo && b <= hi) {
                return Err(field(&at, FieldFault::OutsideRange { a, b, lo, hi }));
            }
        }
        Ok(())
    }

    /// The names of the varied parameters.
    pub fn names(&self) -> Vec<&str> {
        self.parameters.iter().map(|p| p.name.as_str()).collect()
    }

    /// The number of evaluations (rows) of the design.
    pub fn evaluations(&self) -> usize {
        let d = self.parameters.len();
        match self.design.kind {
            DesignKind::MonteCarlo | DesignKind::Sobol => self.design.samples,
            DesignKind::Saltelli => self.design.samples.saturating_mul(d + 2),
            DesignKind::Grid => self
                .parameters
                .iter()
                .map(|p| p.distribution.levels().unwrap_or(1))
                .fold(1usize, usize::saturating_mul),
        }
    }

    /// Whether any quantity needs the periodic branch.
    pub fn needs_branch(&self) -> bool {
        self.quantities.iter().any(|q| q.needs_branch())
    }

    /// A fingerprint of the spec (FNV-1a of its canonical form): what identifies the rows of
    /// one study, so that parts of different studies are never merged.
    pub fn fingerprint(&self) -> String {
        let text = format!("{self:?}");
        let h = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
        });
        format!("{h:016x}")
    }
}

/// Checks one distribution's numbers.
fn check_distribution(at: &str, d: &Distribution) -> Result<(), StudyError> {
    let finite = |name: &str, v: f64| {
        if v.is_finite() {
            Ok(())
        } else {
            Err(field(format!("{at}.{name}"), FieldFault::NotFinite(v)))
        }
    };
    match d {
        Distribution::Uniform { low, high } | Distribution::LogUniform { low, high } => {
            finite("low", *low)?;
            finite("high", *high)?;
            if !(low < high) {
                return Err(field(
                    format!("{at}.high"),
                    FieldFault::NotAbove {
                        low: *low,
                        high: *high,
                    },
                ));
            }
            if matches!(d, Distribution::LogUniform { .. }) && !(*low > 0.0) {
                return Err(field(format!("{at}.low"), FieldFault::LogLow(*low)));
            }
        }
        Distribution::Normal {
            mean,
            sd,
            low,
            high,
        } => {
            finite("mean", *mean)?;
            finite("sd", *sd)?;
            if !(*sd > 0.0) {
                return Err(field(format!("{at}.sd"), FieldFault::Sd(*sd)));
            }
            if low.is_nan() || high.is_nan() || !(low < high) {
                return Err(field(
                    format!("{at}.high"),
                    FieldFault::EmptyTruncation {
                        low: *low,
                        high: *high,
                    },
                ));
            }
        }
        Distribution::Grid { values } => {
            if values.is_empty() {
                return Err(field(format!("{at}.values"), FieldFault::NoValues));
            }
            if let Some(v) = values.iter().find(|v| !v.is_finite()) {
                return Err(field(format!("{at}.values"), FieldFault::NotFinite(*v)));
            }
        }
    }
    Ok(())
}
