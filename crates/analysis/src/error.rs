//! Errors of the analysis layer.

use hunting_models::ParamError;
use hunting_ode::IntegratorError;

/// What went wrong in an analysis, and where.
#[derive(Debug, Clone, thiserror::Error)]
pub enum AnalysisError {
    /// Bad input to an analysis (range, tolerance, count).
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// A parameter could not be set.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// The integration failed.
    #[error("integration failed")]
    Integration(#[from] IntegratorError),
    /// No Hopf point where one was looked for.
    #[error("no Hopf point: {0}")]
    NoHopf(String),
    /// A Newton iteration did not converge.
    #[error("Newton iteration did not converge: {0}")]
    Newton(String),
    /// A matrix whose eigenvalues were asked for has a non-finite entry.
    #[error("{0}")]
    NonFinite(String),
    /// The trajectory did not return to a Poincare section.
    #[error("no return to the section: {0}")]
    NoReturn(String),
}
