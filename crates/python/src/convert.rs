//! Rust values as Python values: state records as 2-D numpy arrays that take over the Rust
//! buffer (no copy), serialisable records (the library's `Serialize` types) as Python dicts
//! through `json`.

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::runtime_error;

/// `rows` as an `(len, N)` float64 array; the Vec's buffer becomes the array's.
pub fn matrix<'py, const N: usize>(
    py: Python<'py>,
    rows: Vec<[f64; N]>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = rows.len();
    PyArray1::from_vec(py, rows.into_flattened()).reshape([n, N])
}

/// `v` as a float64 array (the Vec's buffer becomes the array's).
pub fn vector(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// `v` as a Python object built by `json.loads` of its JSON form.
pub fn json<'py, T: serde::Serialize>(py: Python<'py>, v: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(v)
        .map_err(|e| runtime_error(format!("cannot convert a result: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A new dict with the given `(key, value)` pairs.
pub fn dict<'py>(
    py: Python<'py>,
    items: Vec<(&str, Bound<'py, PyAny>)>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in items {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// Returns to a section as columns: `x` (`(n, N)`, the state at each return), `t` [s],
/// `index` (the return's number among those of its kind), `extremum` (`"max"`/`"min"`),
/// `contacts` (the flange-contact word since the previous return of the same kind), and, for
/// a sweep, the `speed` [m/s] and `direction` of each row.
pub fn returns<'py, const N: usize>(
    py: Python<'py>,
    rows: &[(f64, &'static str, &hunting_analysis::section::Return<N>)],
) -> PyResult<Bound<'py, PyDict>> {
    let col = |f: &dyn Fn(&hunting_analysis::section::Return<N>) -> f64| {
        vector(py, rows.iter().map(|(_, _, r)| f(r)).collect()).into_any()
    };
    let index: Vec<i64> = rows.iter().map(|(_, _, r)| r.index as i64).collect();
    let extremum: Vec<&str> = rows.iter().map(|(_, _, r)| r.extremum.name()).collect();
    let contacts: Vec<String> = rows
        .iter()
        .map(|(_, _, r)| r.contacts.to_string())
        .collect();
    let direction: Vec<&str> = rows.iter().map(|(_, d, _)| *d).collect();
    dict(
        py,
        vec![
            (
                "speed",
                vector(py, rows.iter().map(|(v, _, _)| *v).collect()).into_any(),
            ),
            ("direction", direction.into_pyobject(py)?.into_any()),
            (
                "x",
                matrix(py, rows.iter().map(|(_, _, r)| r.x).collect())?.into_any(),
            ),
            ("t", col(&|r| r.t)),
            ("index", PyArray1::from_vec(py, index).into_any()),
            ("extremum", extremum.into_pyobject(py)?.into_any()),
            ("contacts", contacts.into_pyobject(py)?.into_any()),
        ],
    )
}
