//! `section` and `return_map`: the Poincare section of the attractor at one speed (the
//! wheelset: `x2 = 0`, the paper's figures 11 and 12, both crossing directions) and the first
//! return map of `x1` over consecutive maxima with the flange contacts between them and the
//! interval `I1..I5` of figure 14, as `hunting section` and `hunting return-map` compute them
//! (`hunting_analysis::section::poincare_section`, `return_map`).

use std::time::Instant;

use hunting_analysis::attractor::{ClassifyOptions, classify};
use hunting_analysis::section::{
    PoincareSection, ReturnOptions, interval_transitions, poincare_section, return_map as pairs_of,
};
use hunting_ode::{MethodKind, Options};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::background;
use crate::convert::{dict, json, returns, vector};
use crate::errors::{self, value_error};
use crate::vehicle::{self, Choice, Model, on_vehicle};

/// What a section run needs besides the model.
#[derive(Debug, Clone)]
struct Setup {
    maxima: usize,
    transient: f64,
    x0: Option<Vec<f64>>,
    method: MethodKind,
    opts: Options,
}

/// The section with its classification and wall time, computed on the worker thread.
type Run<const N: usize> = (
    PoincareSection<N>,
    hunting_analysis::attractor::Attractor,
    f64,
);

fn record<S: Model<N>, const N: usize>(m: &S, py: Python<'_>, s: Setup) -> PyResult<Run<N>> {
    let x0 = vehicle::state::<N>(s.x0.clone(), 0.001)?;
    let rule = vehicle::contacts::<N>()?;
    let ro = ReturnOptions {
        minima: true,
        index: vehicle::section_index::<N>(),
        ..ReturnOptions::paper(s.transient, s.maxima)
    };
    let m = m.clone();
    background::run(py, None, false, move |_| {
        let start = Instant::now();
        let sec =
            poincare_section(&m, x0, s.method, s.opts, &ro, &rule).map_err(errors::analysis)?;
        let attractor = classify(
            &m,
            &sec.returns,
            &ClassifyOptions::on_section(vehicle::section_index::<N>(), 0),
        );
        Ok((sec, attractor, start.elapsed().as_secs_f64()))
    })
}

/// The run's outcome shared by both functions.
fn summary<'py, const N: usize>(
    py: Python<'py>,
    run: &Run<N>,
    speed: f64,
) -> PyResult<Vec<(&'static str, Bound<'py, PyAny>)>> {
    let (sec, attractor, wall) = run;
    Ok(vec![
        ("speed", speed.into_pyobject(py)?.into_any()),
        ("attractor", json(py, attractor)?),
        ("stop", json(py, &sec.run.stop)?),
        ("stats", json(py, &sec.run.stats)?),
        ("maxima", sec.run.maxima.into_pyobject(py)?.into_any()),
        ("minima", sec.run.minima.into_pyobject(py)?.into_any()),
        ("wall_time_s", wall.into_pyobject(py)?.into_any()),
    ])
}

/// The result of a section or a return map from its run.
type Finish<'py, const N: usize> = fn(Python<'py>, &Run<N>, f64) -> PyResult<Bound<'py, PyDict>>;

/// Records the returns at `speed` and makes the result with `finish`.
fn returns_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
    (s, speed): (Setup, f64),
    finish: Finish<'py, N>,
) -> PyResult<Bound<'py, PyDict>> {
    let run = record(m, py, s)?;
    finish(py, &run, speed)
}

/// The section's result: the summary and the returns.
fn section_dict<'py, const N: usize>(
    py: Python<'py>,
    run: &Run<N>,
    speed: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let rows: Vec<_> = run.0.returns.iter().map(|r| (speed, "", r)).collect();
    let mut items = summary(py, run, speed)?;
    items.push(("returns", returns(py, &rows)?.into_any()));
    dict(py, items)
}

/// The return map's result: the summary, the pairs with their contacts and intervals, and the
/// observed transitions between the intervals.
fn return_map_dict<'py, const N: usize>(
    py: Python<'py>,
    run: &Run<N>,
    speed: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let pairs = pairs_of(&run.0, 0);
    // The interval of figure 14 from the contacts between the returns (maxima at x1 > 0).
    let interval: Vec<Option<String>> = pairs
        .iter()
        .map(|p| {
            (p.x_n > 0.0)
                .then(|| p.contacts.paper_interval(b'R', b'L'))
                .flatten()
                .map(|i| format!("I{i}"))
        })
        .collect();
    let contacts: Vec<String> = pairs.iter().map(|p| p.contacts.to_string()).collect();
    let n: Vec<i64> = pairs.iter().map(|p| p.n as i64).collect();
    let observed = interval_transitions(&pairs, b'R', b'L');
    let mut items = summary(py, run, speed)?;
    items.extend([
        (
            "x_n",
            vector(py, pairs.iter().map(|p| p.x_n).collect()).into_any(),
        ),
        (
            "x_next",
            vector(py, pairs.iter().map(|p| p.x_next).collect()).into_any(),
        ),
        (
            "t_n",
            vector(py, pairs.iter().map(|p| p.t_n).collect()).into_any(),
        ),
        ("n", numpy::PyArray1::from_vec(py, n).into_any()),
        ("contacts", contacts.into_pyobject(py)?.into_any()),
        ("interval", interval.into_pyobject(py)?.into_any()),
        (
            "transitions",
            observed.to_vec().into_pyobject(py)?.into_any(),
        ),
    ]);
    dict(py, items)
}

/// The settings shared by both functions, checked.
fn setup(
    points: usize,
    transient: f64,
    x0: Option<Vec<f64>>,
    method: &str,
    (rtol, atol, max_steps): (f64, f64, u64),
) -> PyResult<Setup> {
    if points == 0 {
        return Err(value_error("points must be at least 1"));
    }
    Ok(Setup {
        maxima: points,
        transient: vehicle::non_negative("transient [s]", transient)?,
        x0,
        method: vehicle::method(method)?,
        opts: vehicle::options(rtol, atol, max_steps)?,
    })
}

/// The native functions over the returns of one attractor at one speed (`section`,
/// `return_map`): the same arguments with the defaults of `hunting section` and `hunting
/// return-map`; `$maxima` gives the maxima to record for `points`, and `$finish` the result.
macro_rules! returns_function {
    ($(#[$doc:meta])* $name:ident, $finish:ident, $maxima:expr) => {
        $(#[$doc])*
        #[pyfunction]
        #[pyo3(signature = (speed, choice,
            points=2000, transient=1000.0, x0=None, method="dop853", rtol=1e-11, atol=1e-12,
            max_steps=200_000_000))]
        pub fn $name<'py>(
            py: Python<'py>,
            speed: f64,
            choice: Choice,
            points: usize,
            transient: f64,
            x0: Option<Vec<f64>>,
            method: &str,
            rtol: f64,
            atol: f64,
            max_steps: u64,
        ) -> PyResult<Bound<'py, PyDict>> {
            let mut s = setup(points, transient, x0, method, (rtol, atol, max_steps))?;
            s.maxima = ($maxima)(points);
            let v = choice.build(Some(speed))?;
            on_vehicle!(&v, returns_with(py, (s, speed), $finish))
        }
    };
}

returns_function!(
    /// The native `section`; see `hunting.section` for the arguments (SI units).
    section,
    section_dict,
    |points: usize| points
);

returns_function!(
    /// The native `return_map`; see `hunting.return_map` for the arguments (SI units). One
    /// more maximum is recorded than pairs, as `hunting return-map --points`.
    return_map,
    return_map_dict,
    |points: usize| points.saturating_add(1)
);
