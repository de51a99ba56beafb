//! Library errors as Python exceptions: `ValueError` for input the library refuses
//! (an invalid parameter, range, tolerance or option), `RuntimeError` for a computation that
//! failed (an integration, a Newton iteration, no Hopf point in the range), with the whole
//! chain of the library's messages ([`ErrorChain`]).

use hunting_analysis::critical::CriticalError;
use hunting_analysis::journal::JournalError;
use hunting_analysis::sweep::SweepError;
use hunting_analysis::symbolic::SymbolicError;
use hunting_analysis::{AnalysisError, ErrorChain};
use hunting_models::ParamError;
use pyo3::exceptions::{PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;

/// `item` of a grouped argument (the model tuple, a settings dict) extracted as the argument
/// `name`: a `TypeError` names it, as pyo3 names a native's own argument.
///
/// # Errors
/// `item` is not a `T`.
pub fn argument<'py, T: FromPyObject<'py>>(name: &str, item: &Bound<'py, PyAny>) -> PyResult<T> {
    item.extract().map_err(|e| {
        let py = item.py();
        if !e.is_instance_of::<PyTypeError>(py) {
            return e;
        }
        let named = PyTypeError::new_err(format!("argument '{name}': {}", e.value(py)));
        named.set_cause(py, e.cause(py));
        named
    })
}

/// The entry `name` of the settings dict `d`, extracted as the argument `name`
/// ([`argument`]).
///
/// # Errors
/// No such entry, or not a `T`.
pub fn entry<'py, T: FromPyObject<'py>>(d: &Bound<'py, PyAny>, name: &str) -> PyResult<T> {
    argument(name, &d.get_item(name)?)
}

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// A `RuntimeError` with `message`.
pub fn runtime_error(message: impl Into<String>) -> PyErr {
    PyRuntimeError::new_err(message.into())
}

/// The message of `e` with its sources.
fn chain(e: &dyn std::error::Error) -> String {
    ErrorChain(e).to_string()
}

/// Whether an analysis error is the caller's input rather than a failed computation.
fn is_input(e: &AnalysisError) -> bool {
    matches!(e, AnalysisError::InvalidInput(_) | AnalysisError::Param(_))
}

/// An analysis error as the Python exception of its kind.
pub fn analysis(e: AnalysisError) -> PyErr {
    if is_input(&e) {
        value_error(chain(&e))
    } else {
        runtime_error(chain(&e))
    }
}

/// A parameter error: always the caller's input.
pub fn param(e: ParamError) -> PyErr {
    value_error(chain(&e))
}

/// A sweep error: bad input, or a journal that cannot be written or does not match.
pub fn sweep(e: SweepError) -> PyErr {
    match e {
        SweepError::Analysis(a) => analysis(a),
        SweepError::Journal(JournalError::Mismatch { .. }) => value_error(chain(&e)),
        other => runtime_error(chain(&other)),
    }
}

/// A critical-speed error.
pub fn critical(e: CriticalError) -> PyErr {
    match e {
        CriticalError::Analysis(a) => analysis(a),
        CriticalError::InvalidInput(_) | CriticalError::Parameter { .. } => value_error(chain(&e)),
        other => runtime_error(chain(&other)),
    }
}

/// A symbolic-dynamics error: a matrix or a length the computation cannot take, always the
/// caller's input.
pub fn symbolic(e: SymbolicError) -> PyErr {
    value_error(chain(&e))
}

/// The message of a caught panic (a bug in the library, never the user's fault).
pub fn panic(payload: &(dyn std::any::Any + Send)) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    runtime_error(format!(
        "internal error in the hunting library (a panic): {what}"
    ))
}
