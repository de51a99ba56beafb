//! Errors of the critical-speed computations: bad settings ([`CriticalInput`]), failures of
//! the Hopf-curve continuation ([`HopfCurveFailure`]) and the errors of the layers below, each
//! with the values that say where.

use hunting_models::ParamError;

use crate::{AnalysisError, NoHopf};

/// What went wrong in a critical-speed computation.
#[derive(Debug, Clone, thiserror::Error)]
pub enum CriticalError {
    /// An error of the analysis layer (integration, Newton, eigenvalues, ...).
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// Bad input (a range, a tolerance, a count).
    #[error(transparent)]
    InvalidInput(#[from] CriticalInput),
    /// A parameter could not be set to a value (unknown name, or a value that makes the
    /// model invalid).
    #[error("cannot set {name} = {value}")]
    Parameter {
        /// The parameter's name.
        name: String,
        /// The value that was refused.
        value: f64,
        /// Why.
        source: ParamError,
    },
    /// No Hopf point of the trivial solution in the search range.
    #[error("no Hopf point of the trivial solution for {parameter} in [{from}, {to}]: {reason}")]
    NoHopf {
        /// The speed's name.
        parameter: String,
        /// Lower end of the search.
        from: f64,
        /// Upper end of the search.
        to: f64,
        /// What the search found.
        reason: NoHopf,
    },
    /// The periodic branch could not be started at the Hopf point.
    #[error("the periodic branch could not be started at the Hopf point {speed}")]
    BranchStart {
        /// The Hopf speed.
        speed: f64,
        /// Why.
        source: AnalysisError,
    },
    /// The continuation of the Hopf curve failed.
    #[error(transparent)]
    HopfCurve(#[from] HopfCurveFailure),
}

/// Settings that no critical-speed computation can use.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CriticalInput {
    /// The branch's floor and ceiling do not bracket the Hopf speed.
    #[error(
        "the floor {floor} and the ceiling {ceiling} must be positive, finite and bracket V_L = {v_l}"
    )]
    Bracket {
        /// The floor [m/s].
        floor: f64,
        /// The ceiling [m/s].
        ceiling: f64,
        /// The Hopf speed [m/s].
        v_l: f64,
    },
    /// Settings of the attractor check.
    #[error(
        "attractor check: offset {offset} > 0, 0 < record {record} < duration {duration}, \
         threshold {threshold} > 0 and at least one state of length {dim} required"
    )]
    Check {
        /// Distance of the search speeds from V_NL [m/s].
        offset: f64,
        /// Recorded time [s].
        record: f64,
        /// Duration of each run [s].
        duration: f64,
        /// Hunting threshold [m].
        threshold: f64,
        /// The model's state dimension.
        dim: usize,
    },
    /// Settings of the ramping method.
    #[error(
        "ramp: at least two distinct positive rates ({rates:?}), start {start} > end {end} > 0, \
         settle {settle} >= 0, 0 < fraction {fraction} < 1 and an initial state of length {dim} \
         required"
    )]
    Ramp {
        /// The ramp rates [m/s per s].
        rates: Vec<f64>,
        /// Start speed [m/s].
        start: f64,
        /// End speed [m/s].
        end: f64,
        /// Settling time [s].
        settle: f64,
        /// Amplitude fraction that ends the ramp.
        fraction: f64,
        /// The model's state dimension.
        dim: usize,
    },
    /// Settings of the Hopf curve.
    #[error(
        "Hopf curve: the range {lo}..{hi} must be finite and increasing, 0 < ds_min {ds_min} <= \
         ds {ds}, max_points {max_points} >= 2, and the requested values {at:?} inside the range"
    )]
    HopfCurve {
        /// Lower end of the parameter range.
        lo: f64,
        /// Upper end of the parameter range.
        hi: f64,
        /// Smallest step.
        ds_min: f64,
        /// Initial step.
        ds: f64,
        /// Largest number of points.
        max_points: usize,
        /// Values where the curve is evaluated exactly.
        at: Vec<f64>,
    },
    /// A bisection bracket whose ends have the same sign.
    #[error("{what} has the same sign at both ends of [{lo}, {hi}]: {values:?}")]
    NoSignChange {
        /// The function bisected.
        what: &'static str,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
        /// Its values at the ends.
        values: (f64, f64),
    },
    /// A two-parameter curve of this condition cannot start from this orbit.
    #[error("{condition} curve: {why}")]
    Condition {
        /// The condition.
        condition: &'static str,
        /// Why not.
        why: &'static str,
    },
    /// The start of the fold curve lies outside its range.
    #[error("fold curve: the start {start} must lie in the range {range:?}")]
    FoldStart {
        /// The start's parameter value.
        start: f64,
        /// The range.
        range: (f64, f64),
    },
}

/// Why the continuation of the Hopf curve stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HopfCurveFailure {
    /// Neither side of a parameter value admits the difference step of `J_q`.
    #[error("the model admits neither {value} + {step:e} nor {value} - {step:e}")]
    NoDifferenceStep {
        /// The parameter value.
        value: f64,
        /// The step.
        step: f64,
    },
    /// The Jacobian at the trivial solution has no complex pair: the curve ends.
    #[error("J(0) has no complex pair at {speed} = {v}, {parameter} = {p}: the Hopf curve ends")]
    NoComplexPair {
        /// The speed's name.
        speed: String,
        /// The speed.
        v: f64,
        /// The parameter's name.
        parameter: String,
        /// The parameter value.
        p: f64,
    },
    /// The corrector's linear system is singular.
    #[error("the Hopf condition is singular along the step at {at:?} (det {det:e})")]
    Singular {
        /// `(V, p)`.
        at: (f64, f64),
        /// The determinant.
        det: f64,
    },
    /// The corrector did not converge.
    #[error("the Hopf corrector did not converge in {iterations} iterations near {near:?}")]
    NoConvergence {
        /// Iterations made.
        iterations: usize,
        /// `(V, p)` of the predictor.
        near: (f64, f64),
    },
}
