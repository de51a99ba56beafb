//! Errors of the analysis layer: typed values that carry what failed, where and the numbers
//! involved. They are rendered to text only at the edge (a CLI message, a note in an output
//! record), by their `Display` and, where an error wraps another, by [`ErrorChain`].

use std::fmt;
use std::sync::Arc;

use hunting_models::ParamError;
use hunting_ode::IntegratorError;

use crate::bifurcation::Kind;
use crate::symbolic::SymbolicError;

/// What went wrong in an analysis, and where.
#[derive(Debug, Clone, thiserror::Error)]
pub enum AnalysisError {
    /// Bad input to an analysis (range, tolerance, count).
    #[error("invalid input: {0}")]
    InvalidInput(InvalidInput),
    /// A parameter could not be set.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The integration failed.
    #[error("integration failed")]
    Integration(#[from] IntegratorError),
    /// No Hopf point where one was looked for.
    #[error("no Hopf point: {0}")]
    NoHopf(NoHopf),
    /// A Newton iteration did not converge.
    #[error("Newton iteration did not converge: {0}")]
    Newton(NewtonFailure),
    /// A matrix whose eigenvalues were asked for has a non-finite entry.
    #[error("{0}")]
    NonFinite(NonFiniteMatrix),
    /// The first periodic orbit of a branch started at a Hopf point did not converge.
    #[error(
        "Newton iteration did not converge: the first periodic orbit at amplitude {amplitude:.3e} near the Hopf point {parameter} = {value:.8} did not converge"
    )]
    HopfStart {
        /// Amplitude of the first orbit.
        amplitude: f64,
        /// Name of the parameter.
        parameter: String,
        /// The Hopf point's parameter value.
        value: f64,
        /// Why the correction failed.
        #[source]
        cause: Box<AnalysisError>,
    },
    /// The first orbit of a branch switched onto at a special point did not converge.
    #[error(
        "Newton iteration did not converge: branch switching at the {} point {parameter} = {p:.8}",
        kind.name()
    )]
    Switch {
        /// The special point's kind.
        kind: Kind,
        /// Name of the parameter.
        parameter: String,
        /// The special point's parameter value.
        p: f64,
        /// Why the correction failed.
        #[source]
        cause: Box<AnalysisError>,
    },
    /// A state the algorithm should never reach (a bug, reported rather than a panic).
    #[error("{what} (internal)")]
    Internal {
        /// What happened.
        what: &'static str,
    },
}

impl From<InvalidInput> for AnalysisError {
    fn from(e: InvalidInput) -> Self {
        Self::InvalidInput(e)
    }
}

impl From<NoHopf> for AnalysisError {
    fn from(e: NoHopf) -> Self {
        Self::NoHopf(e)
    }
}

impl From<NewtonFailure> for AnalysisError {
    fn from(e: NewtonFailure) -> Self {
        Self::Newton(e)
    }
}

impl From<NonFiniteMatrix> for AnalysisError {
    fn from(e: NonFiniteMatrix) -> Self {
        Self::NonFinite(e)
    }
}

/// How a range `start:end` is unusable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RangeFault {
    /// An end is NaN or infinite.
    NotFinite,
    /// `start == end`.
    Empty,
    /// `start > end`.
    Reversed,
}

impl RangeFault {
    /// The fault of `start:end` when it must be finite (`finite`) and increasing, if any.
    pub fn of(start: f64, end: f64, finite: bool) -> Option<Self> {
        if start.is_nan() || end.is_nan() || (finite && !(start.is_finite() && end.is_finite())) {
            Some(Self::NotFinite)
        } else if start == end {
            Some(Self::Empty)
        } else if start > end {
            Some(Self::Reversed)
        } else {
            None
        }
    }
}

impl fmt::Display for RangeFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::NotFinite => "not finite",
            Self::Empty => "empty; give start < end",
            Self::Reversed => "reversed; give start < end",
        })
    }
}

/// Bad input to an analysis: which input, its value and the rule it breaks.
#[derive(Debug, Clone, thiserror::Error)]
pub enum InvalidInput {
    /// A number outside the values it may take.
    #[error("{what} {value}{unit} must be {rule}")]
    Value {
        /// The quantity (e.g. `"Lyapunov transient"`).
        what: &'static str,
        /// The value given.
        value: f64,
        /// Its unit, with a leading space (`" s"`), or empty.
        unit: &'static str,
        /// What it must be (e.g. `"finite and not negative"`).
        rule: &'static str,
    },
    /// A setting of the continuation that must be positive.
    #[error("continuation setting {name} = {value} must be positive")]
    ContinuationSetting {
        /// The field of [`crate::continuation::Settings`].
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// Step lengths out of order.
    #[error("steps must satisfy ds_min {ds_min} <= ds {ds} <= ds_max {ds_max}")]
    StepOrder {
        /// Smallest step.
        ds_min: f64,
        /// Initial step.
        ds: f64,
        /// Largest step.
        ds_max: f64,
    },
    /// A range `start:end` that is not finite, empty or reversed.
    #[error("{what} {start}:{end} is {fault}")]
    Range {
        /// The range (e.g. `"speed range"`).
        what: &'static str,
        /// Its start.
        start: f64,
        /// Its end.
        end: f64,
        /// What is wrong with it.
        fault: RangeFault,
    },
    /// A count below its minimum.
    #[error("{count} {what}: at least {min} needed{why}")]
    TooFew {
        /// What is counted (e.g. `"points"`).
        what: &'static str,
        /// The count given.
        count: usize,
        /// The least allowed.
        min: usize,
        /// Why, with a leading space, or empty.
        why: &'static str,
    },
    /// A count above its maximum.
    #[error("{count} {what} are too many: at most {max}{why}")]
    TooMany {
        /// What is counted.
        what: &'static str,
        /// The count given.
        count: usize,
        /// The most allowed.
        max: usize,
        /// Why, with a leading space, or empty.
        why: &'static str,
    },
    /// A whole number outside `min..=max`.
    #[error("{what} {value} must lie in {min}..={max}{why}")]
    OutOfRange {
        /// The quantity.
        what: &'static str,
        /// The value given.
        value: usize,
        /// The least allowed.
        min: usize,
        /// The most allowed.
        max: usize,
        /// Why, with a leading space, or empty.
        why: &'static str,
    },
    /// A scan without parameter values.
    #[error("no parameter values to scan")]
    NoValues,
    /// A component of an initial state is NaN or infinite.
    #[error("initial state component {component} = {value} is not finite")]
    NonFiniteState {
        /// The component, from 1.
        component: usize,
        /// Its value.
        value: f64,
    },
    /// The start of a continuation has inconsistent lengths.
    #[error(
        "start point of length {u} (want {n}), normal {normal} and orientation {orient} (want {})",
        n + 1
    )]
    StartLengths {
        /// Length of the unknowns given.
        u: usize,
        /// Length of the constraint normal given.
        normal: usize,
        /// Length of the orientation given.
        orient: usize,
        /// The problem's dimension.
        n: usize,
    },
    /// The constraint normal of a correction is zero.
    #[error("zero constraint normal")]
    ZeroNormal,
    /// A re-orthonormalisation interval below the resolution of the time.
    #[error(
        "re-orthonormalisation interval {interval:e} s is below the resolution of the time t = {t:.6e} s: no step would advance"
    )]
    TimeResolution {
        /// The interval (s).
        interval: f64,
        /// The time reached (s).
        t: f64,
    },
    /// A tangent vector of the Lyapunov computation became dependent on the others.
    #[error(
        "tangent vector {vector} became numerically dependent on the others at t = {t:.6e}; reduce the re-orthonormalisation interval (--interval)"
    )]
    DependentTangent {
        /// The vector, from 1.
        vector: usize,
        /// The time (s).
        t: f64,
    },
    /// The worker threads could not be started.
    #[error("cannot start {threads} worker threads: {cause}")]
    ThreadPool {
        /// How many were asked for.
        threads: usize,
        /// The thread pool's error.
        cause: Arc<rayon::ThreadPoolBuildError>,
    },
    /// A contact symbol that is not an ASCII letter.
    #[error("contact symbol {symbol:?} of surface {surface} is not an ASCII letter")]
    ContactSymbol {
        /// The surface, from 0.
        surface: usize,
        /// The symbol.
        symbol: char,
    },
    /// A Poincare section component outside the state.
    #[error("section component {index} is outside the state (dimension {dim})")]
    SectionComponent {
        /// The component, from 0.
        index: usize,
        /// The state dimension.
        dim: usize,
    },
    /// Bad seeding settings of a diagram.
    #[error(
        "seeding: transient {transient} must be >= 0, search rtol {search_rtol} > 0, gap spacing {gap_spacing} >= 0, and at least one initial state (got {states})"
    )]
    Seeding {
        /// Transient (s).
        transient: f64,
        /// Relative tolerance of the orbit search.
        search_rtol: f64,
        /// Spacing of the gap seeds.
        gap_spacing: f64,
        /// The number of initial states.
        states: usize,
    },
    /// Bad settings of the search for a periodic orbit from a simulation.
    #[error("transient {transient} s must be >= 0, returns {returns} >= 4, tol {tol} > 0")]
    OrbitSearch {
        /// Transient (s).
        transient: f64,
        /// Returns to record.
        returns: usize,
        /// Tolerance.
        tol: f64,
    },
    /// Bad integration tolerances of a shooting problem.
    #[error(
        "integration tolerances rtol = {rtol}, atol_scale = {atol_scale} must be positive (rtol < 1e-3)"
    )]
    Tolerances {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance relative to the orbit's size.
        atol_scale: f64,
    },
    /// Bad segment fractions of a multiple-shooting problem.
    #[error("segment fractions {fractions:?}: want {want} positive finite values")]
    Fractions {
        /// The fractions given.
        fractions: Vec<f64>,
        /// How many were wanted.
        want: usize,
    },
    /// Bad Newton settings of the orbit search.
    #[error(
        "Newton residual tolerance {residual_tol} must lie in (0, 1e-3) and the iteration limit {max_iter} be positive"
    )]
    NewtonSettings {
        /// The residual tolerance.
        residual_tol: f64,
        /// The iteration limit.
        max_iter: usize,
    },
    /// Too few maxima on a section to build a return map from.
    #[error("the section has fewer than two maxima: no return map to seed periodic orbits from")]
    FewMaxima,
    /// The symbolic dynamics refused a matrix or a length.
    #[error("{0}")]
    Symbolic(SymbolicError),
    /// Bad amplitude or component of a Hopf start.
    #[error("Hopf start amplitude {amplitude} must be positive and component {component} < {dim}")]
    HopfAmplitude {
        /// The amplitude.
        amplitude: f64,
        /// The component.
        component: usize,
        /// The state dimension.
        dim: usize,
    },
    /// Branch switching asked at a point where it is not defined.
    #[error(
        "no branch switching at a {} point of a {} branch",
        kind.name(),
        if *symmetric { "symmetric" } else { "general" }
    )]
    NoSwitching {
        /// The special point's kind.
        kind: Kind,
        /// Whether the branch is symmetric.
        symmetric: bool,
    },
    /// The critical eigenvector at a branch point is parallel to the flow.
    #[error("the critical eigenvector is parallel to the flow")]
    ParallelEigenvector,
    /// Too many samples asked of a time series.
    #[error(
        "{samples:.3e} samples requested (duration {duration} s / interval {every} s), more than 5e7: lengthen the sampling interval (--every) or shorten the duration"
    )]
    TooManySamples {
        /// The number of samples.
        samples: f64,
        /// The duration (s).
        duration: f64,
        /// The sampling interval (s).
        every: f64,
    },
}

impl InvalidInput {
    /// [`InvalidInput::Value`] as an [`AnalysisError`].
    pub(crate) fn value(
        what: &'static str,
        value: f64,
        unit: &'static str,
        rule: &'static str,
    ) -> AnalysisError {
        Self::Value {
            what,
            value,
            unit,
            rule,
        }
        .into()
    }

    /// `Ok` where `ok`, else [`InvalidInput::Value`] as an [`AnalysisError`].
    pub(crate) fn require(
        ok: bool,
        what: &'static str,
        value: f64,
        unit: &'static str,
        rule: &'static str,
    ) -> Result<(), AnalysisError> {
        if ok {
            Ok(())
        } else {
            Err(Self::value(what, value, unit, rule))
        }
    }

    /// [`InvalidInput::TooFew`] as an [`AnalysisError`].
    pub(crate) fn too_few(
        what: &'static str,
        count: usize,
        min: usize,
        why: &'static str,
    ) -> AnalysisError {
        Self::TooFew {
            what,
            count,
            min,
            why,
        }
        .into()
    }

    /// [`InvalidInput::TooMany`] as an [`AnalysisError`].
    pub(crate) fn too_many(
        what: &'static str,
        count: usize,
        max: usize,
        why: &'static str,
    ) -> AnalysisError {
        Self::TooMany {
            what,
            count,
            max,
            why,
        }
        .into()
    }

    /// [`InvalidInput::Range`] as an [`AnalysisError`] if `start:end` has a fault.
    pub(crate) fn range(
        what: &'static str,
        start: f64,
        end: f64,
        finite: bool,
    ) -> Result<(), AnalysisError> {
        match RangeFault::of(start, end, finite) {
            Some(fault) => Err(Self::Range {
                what,
                start,
                end,
                fault,
            }
            .into()),
            None => Ok(()),
        }
    }

    /// [`InvalidInput::NonFiniteState`] for the first non-finite component of `x`, if any.
    pub(crate) fn finite_state(x: &[f64]) -> Result<(), AnalysisError> {
        match x.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(Self::NonFiniteState {
                component: i + 1,
                value: x[i],
            }
            .into()),
            None => Ok(()),
        }
    }
}

/// Why no Hopf point was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NoHopf {
    /// The equilibrium is unstable at the start of the search.
    #[error(
        "the equilibrium is already unstable at {parameter} = {from} (max Re lambda = {abscissa:.3e}); start lower"
    )]
    AlreadyUnstable {
        /// Name of the parameter.
        parameter: String,
        /// Start of the search.
        from: f64,
        /// The spectral abscissa there.
        abscissa: f64,
    },
    /// The largest real part of the eigenvalues is exactly zero at the start: stability
    /// undecided (parameters that make forces vanish against the inertia, e.g. m = 1e300).
    #[error(
        "the stability of the equilibrium is undecided at {parameter} = {from}: the largest real part of the eigenvalues of the Jacobian is 0 to working precision (do the parameters make the forces negligible against the inertia? `hunting eigen` prints the eigenvalues)"
    )]
    Undecided {
        /// Name of the parameter.
        parameter: String,
        /// Start of the search.
        from: f64,
    },
    /// The equilibrium is stable throughout the search range.
    #[error("the equilibrium stays stable for {parameter} in [{from}, {to}]")]
    StaysStable {
        /// Name of the parameter.
        parameter: String,
        /// Start of the search.
        from: f64,
        /// End of the search.
        to: f64,
    },
    /// A real eigenvalue crosses zero.
    #[error(
        "a real eigenvalue crosses zero at {parameter} = {value:.8}: a stationary bifurcation, not a Hopf point"
    )]
    RealCrossing {
        /// Name of the parameter.
        parameter: String,
        /// The crossing.
        value: f64,
    },
}

/// Why a Newton iteration (continuation corrector, shooting, orbit search) failed, where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NewtonFailure {
    /// The residual became NaN or infinite.
    #[error("non-finite residual at iteration {iteration}, p = {p:.10}")]
    NonFiniteResidual {
        /// The iteration.
        iteration: usize,
        /// The parameter.
        p: f64,
    },
    /// The residual grew twice in a row.
    #[error("residual grows ({from:.3e} -> {to:.3e}) at iteration {iteration}, p = {p:.10}")]
    ResidualGrows {
        /// The residual before.
        from: f64,
        /// The residual after.
        to: f64,
        /// The iteration.
        iteration: usize,
        /// The parameter.
        p: f64,
    },
    /// The bordered Jacobian is singular.
    #[error("singular Jacobian at iteration {iteration}, p = {p:.10}")]
    SingularJacobian {
        /// The iteration.
        iteration: usize,
        /// The parameter.
        p: f64,
    },
    /// The Newton step became NaN or infinite.
    #[error("non-finite Newton step at iteration {iteration}, p = {p:.10}")]
    NonFiniteStep {
        /// The iteration.
        iteration: usize,
        /// The parameter.
        p: f64,
    },
    /// The iteration limit was reached.
    #[error(
        "no convergence in {iterations} iterations (last residual {residual:.3e}) near p = {p:.10}"
    )]
    NoConvergence {
        /// The iteration limit.
        iterations: usize,
        /// The last residual.
        residual: f64,
        /// The parameter.
        p: f64,
    },
    /// The period of a shooting iterate became zero, negative or non-finite.
    #[error("the period became {period}")]
    Period {
        /// The period.
        period: f64,
    },
    /// No Floquet multipliers at a converged orbit.
    #[error("no Floquet multipliers at p = {p:.10} (zero flow vector or non-finite matrices)")]
    NoMultipliers {
        /// The parameter.
        p: f64,
    },
    /// A converged state has the wrong dimension.
    #[error("state of the wrong dimension")]
    Dimension,
    /// The shooting Jacobian of the orbit search is singular.
    #[error("singular shooting Jacobian at iteration {iteration}")]
    SingularShooting {
        /// The iteration.
        iteration: usize,
    },
    /// No step length along the Newton direction decreased the residual.
    #[error(
        "no decrease of the residual {residual:.3e} along the Newton direction at iteration {iteration}"
    )]
    NoDecrease {
        /// The residual.
        residual: f64,
        /// The iteration.
        iteration: usize,
    },
    /// The residual stayed above the tolerance.
    #[error("residual {residual:.3e} after {iterations} iterations (tolerance {tol:.1e})")]
    Residual {
        /// The residual.
        residual: f64,
        /// The iterations.
        iterations: usize,
        /// The tolerance.
        tol: f64,
    },
    /// The converged orbit returned to the section too few times.
    #[error("the converged orbit made {got} returns to the section instead of {want}")]
    Returns {
        /// Returns made.
        got: usize,
        /// Returns wanted.
        want: usize,
    },
    /// The converged orbit has a return outside the return map's intervals.
    #[error("the converged orbit has a return outside the intervals I1..I5")]
    Outside,
    /// Branch switching fell back onto the parent branch.
    #[error(
        "branch switching at the {} point {parameter} = {p:.8} with perturbation {eps:.1e} fell back onto the parent branch (defect {defect:.1e}, at {parameter} = {at:.8})",
        kind.name()
    )]
    FellBack {
        /// The special point's kind.
        kind: Kind,
        /// Name of the parameter.
        parameter: String,
        /// The special point's parameter value.
        p: f64,
        /// The perturbation.
        eps: f64,
        /// The symmetry (or period-halving) defect of the converged orbit.
        defect: f64,
        /// The converged orbit's parameter value.
        at: f64,
    },
    /// Branch switching converged to an orbit far from the switching point.
    #[error(
        "branch switching at the {} point {parameter} = {p:.8} with perturbation {eps:.1e} converged to a distant orbit ({parameter} = {at:.8}, period {period:.6} s for {expected:.6} s)",
        kind.name()
    )]
    Distant {
        /// The special point's kind.
        kind: Kind,
        /// Name of the parameter.
        parameter: String,
        /// The special point's parameter value.
        p: f64,
        /// The perturbation.
        eps: f64,
        /// The converged orbit's parameter value.
        at: f64,
        /// The converged orbit's period (s).
        period: f64,
        /// The period expected (s).
        expected: f64,
    },
}

/// A matrix with a NaN or infinite entry, whose eigenvalues are therefore not defined.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "{}the matrix has the non-finite entry ({row}, {col}) = {value}; its eigenvalues are not defined (a parameter out of the model's range, e.g. a speed so low that the creep terms overflow?)",
    at.as_ref().map(|(n, v)| format!("the Jacobian at {n} = {v:e}: ")).unwrap_or_default()
)]
pub struct NonFiniteMatrix {
    /// Row of the entry, from 0.
    pub row: usize,
    /// Column of the entry, from 0.
    pub col: usize,
    /// The entry.
    pub value: f64,
    /// The parameter and its value where the matrix is a Jacobian, if known.
    pub at: Option<(String, f64)>,
}

/// Serialises an optional error by its `Display` text (`null` when there is none): how an
/// outcome record that keeps a typed reason writes it to JSON.
pub(crate) fn text_or_null<T, S>(v: &Option<T>, s: S) -> Result<S::Ok, S::Error>
where
    T: fmt::Display,
    S: serde::Serializer,
{
    match v {
        Some(e) => s.collect_str(e),
        None => s.serialize_none(),
    }
}

/// Displays an error followed by the messages of its sources, `a: b: c`, each said once (a
/// source whose message the text already holds is skipped): how an error is rendered into an
/// output record such as a diagram note or a sweep's failure message.
///
/// ```
/// use hunting_analysis::{AnalysisError, ErrorChain, NewtonFailure};
///
/// let cause = AnalysisError::from(NewtonFailure::Period { period: -1.0 });
/// let e = AnalysisError::HopfStart {
///     amplitude: 1e-4,
///     parameter: "V".into(),
///     value: 10.05,
///     cause: Box::new(cause),
/// };
/// assert_eq!(
///     ErrorChain(&e).to_string(),
///     "Newton iteration did not converge: the first periodic orbit at amplitude 1.000e-4 \
///      near the Hopf point V = 10.05000000 did not converge: \
///      Newton iteration did not converge: the period became -1"
/// );
/// ```
pub struct ErrorChain<'a>(pub &'a dyn std::error::Error);

impl fmt::Display for ErrorChain<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = self.0.to_string();
        let mut src = self.0.source();
        while let Some(c) = src {
            let m = c.to_string();
            if !s.contains(&m) {
                s.push_str(": ");
                s.push_str(&m);
            }
            src = c.source();
        }
        f.write_str(&s)
    }
}
