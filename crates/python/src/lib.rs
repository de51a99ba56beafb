//! `hunting._native`: the PyO3 extension module under the `hunting` Python package.
//!
//! A thin layer over the library crates (never over the command line): each function takes a
//! model (`"wheelset"`, the 4-state model of Knudsen, Feldberg & True 1992, eqs (1)-(14); or
//! `"bogie"`, the 14-state reconstruction where it is cheap), a parameter dictionary in SI
//! units (table 1 of the paper for the wheelset) and keyword arguments with the command
//! line's defaults, and returns plain Python values with numpy arrays. The Python package
//! (`python/hunting`) wraps the results in dataclasses with `.to_pandas()` and draws progress
//! bars; this module does the computing.
//!
//! Every computation runs on a thread of its own with the GIL released ([`background`]), so
//! that other Python threads go on, and the calling thread polls for signals every 50 ms:
//! Ctrl-C stops a cancellable computation (a sweep stops after the speeds in flight, and its
//! journal resumes it) or abandons the others to finish in the background, and raises
//! `KeyboardInterrupt`. Library errors become `ValueError` (bad input) or `RuntimeError`
//! (a failed computation) with the library's message ([`errors`]); a Rust panic becomes a
//! `RuntimeError` and never unwinds into the interpreter.

mod analysis;
mod background;
mod convert;
mod errors;
mod follow;
mod model;
mod sections;
mod simulate;
mod sweep;
mod vehicle;

use pyo3::prelude::*;

/// The native module: `hunting._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(vehicle::params, m)?)?;
    m.add_function(wrap_pyfunction!(vehicle::parameter_info, m)?)?;
    m.add_function(wrap_pyfunction!(vehicle::state_names, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::noop, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::eigen, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::hopf, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::lyapunov, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::lyapunov_scan, m)?)?;
    m.add_function(wrap_pyfunction!(analysis::symbolic, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(sections::section, m)?)?;
    m.add_function(wrap_pyfunction!(sections::return_map, m)?)?;
    m.add_function(wrap_pyfunction!(follow::follow, m)?)?;
    m.add_function(wrap_pyfunction!(follow::critical, m)?)?;
    m.add_class::<model::PyModel>()?;
    Ok(())
}
