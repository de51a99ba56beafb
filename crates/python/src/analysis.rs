//! The small analyses: `eigen` (the eigenvalues of the Jacobian at the trivial solution
//! `x = 0`, with the backward error `N eps |J|_F`), `hopf` (the speed where the largest real
//! part crosses zero, by bisection on the spectral abscissa, §5 of the paper), `lyapunov` and
//! `lyapunov_scan` (the Lyapunov spectrum by QR re-orthonormalisation of the variational
//! equations, Benettin et al. 1980, with standard errors over segments) and `symbolic` (the
//! symbolic dynamics of a 0/1 transition matrix, §6: traces, prime periodic orbits, entropy).

use hunting_analysis::equilibrium::{backward_error, jacobian, locate_hopf, matrix_eigenvalues};
use hunting_analysis::lyapunov::{
    LyapunovOptions, Spectrum, grid, lyapunov_scan as scan, spectrum,
};
use hunting_analysis::sweep::on_threads;
use hunting_analysis::symbolic::TransitionMatrix;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::background;
use crate::convert::{dict, json, matrix, vector};
use crate::errors::{self, value_error};
use crate::vehicle::{self, Choice, Model, on_vehicle};

/// `noop()`: does nothing; measures the cost of a call into the module.
#[pyfunction]
pub fn noop() {}

fn eigen_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let jac = jacobian(m, &[0.0; N]);
    let ev = matrix_eigenvalues(&jac).map_err(errors::analysis)?;
    let err = backward_error(&jac);
    let abscissa = ev.first().map_or(f64::NEG_INFINITY, |e| e.re);
    // `None`: the largest real part is within the backward error of zero.
    let stable = (abscissa.abs() > err).then_some(abscissa < 0.0);
    dict(
        py,
        vec![
            (
                "re",
                vector(py, ev.iter().map(|e| e.re).collect()).into_any(),
            ),
            (
                "im",
                vector(py, ev.iter().map(|e| e.im).collect()).into_any(),
            ),
            ("backward_error", err.into_pyobject(py)?.into_any()),
            (
                "asymptotically_stable",
                stable.into_pyobject(py)?.into_any(),
            ),
            ("jacobian", matrix(py, jac.to_vec())?.into_any()),
        ],
    )
}

/// The native `eigen`; see `hunting.eigen`.
#[pyfunction]
#[pyo3(signature = (choice, speed=None))]
pub fn eigen<'py>(
    py: Python<'py>,
    choice: Choice,
    speed: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(v) = speed {
        vehicle::positive("speed [m/s]", v)?;
    }
    let v = choice.build(speed)?;
    let d = on_vehicle!(&v, eigen_with(py))?;
    d.set_item("speed", v.speed())?;
    Ok(d)
}

fn hopf_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
    from: f64,
    to: Option<f64>,
    tol: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let to = to.unwrap_or(if N == 4 { 50.0 } else { 100.0 });
    if from >= to {
        return Err(value_error(format!(
            "from_speed {from} must be below to {to}"
        )));
    }
    let h = locate_hopf(m, &[0.0; N], "V", from, to, tol).map_err(errors::analysis)?;
    json(py, &h)
}

/// The native `hopf`; see `hunting.hopf`.
#[pyfunction]
#[pyo3(signature = (choice, from_speed=1.0,
    to=None, tol=1e-9))]
pub fn hopf<'py>(
    py: Python<'py>,
    choice: Choice,
    from_speed: f64,
    to: Option<f64>,
    tol: f64,
) -> PyResult<Bound<'py, PyAny>> {
    vehicle::positive("from_speed [m/s]", from_speed)?;
    if let Some(t) = to {
        vehicle::positive("to [m/s]", t)?;
    }
    vehicle::positive("tol [m/s]", tol)?;
    let v = choice.build(None)?;
    on_vehicle!(&v, hopf_with(py, from_speed, to, tol))
}

/// A spectrum as a dict: exponents and standard errors [1/s], the segments' exponents, the
/// divergence and the checks.
fn spectrum_dict<'py, const N: usize>(
    py: Python<'py>,
    s: &Spectrum<N>,
) -> PyResult<Bound<'py, PyDict>> {
    let (zero_index, zero, zero_err) = s.zero_exponent();
    dict(
        py,
        vec![
            ("exponents", vector(py, s.exponents.to_vec()).into_any()),
            ("stderr", vector(py, s.stderr.to_vec()).into_any()),
            ("segments", matrix(py, s.segments.clone())?.into_any()),
            (
                "mean_divergence",
                s.mean_divergence.into_pyobject(py)?.into_any(),
            ),
            (
                "divergence_stderr",
                s.divergence_stderr.into_pyobject(py)?.into_any(),
            ),
            ("sum", s.sum().into_pyobject(py)?.into_any()),
            (
                "sum_mismatch",
                s.sum_mismatch().into_pyobject(py)?.into_any(),
            ),
            (
                "zero_exponent",
                (zero_index, zero, zero_err).into_pyobject(py)?.into_any(),
            ),
            (
                "kaplan_yorke_dimension",
                s.kaplan_yorke_dimension().into_pyobject(py)?.into_any(),
            ),
            (
                "averaging_time",
                s.averaging_time.into_pyobject(py)?.into_any(),
            ),
            (
                "reorthonormalisations",
                s.reorthonormalisations.into_pyobject(py)?.into_any(),
            ),
            ("start_state", vector(py, s.start_state.to_vec()).into_any()),
            ("final_state", vector(py, s.final_state.to_vec()).into_any()),
            ("stats", json(py, &s.stats)?),
        ],
    )
}

fn lyapunov_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
    x0: Option<Vec<f64>>,
    opts: LyapunovOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let x0 = vehicle::state::<N>(x0, 0.001)?;
    let m = m.clone();
    let s = background::run(py, None, false, move |_| {
        spectrum::<S, N, D>(&m, x0, &opts).map_err(errors::analysis)
    })?;
    spectrum_dict(py, &s)
}

/// The Lyapunov settings of a native call, one dict from the Python layer with the keys of
/// `hunting.lyapunov`: `transient`, `align`, `duration` [s], `segments`, `interval` [s],
/// `method`, `rtol`, `atol`, `max_steps`. The entries are read when they are used, so that one
/// of the wrong type is the `TypeError` of the argument by its own name, as when the settings
/// were separate arguments.
#[derive(Debug, FromPyObject)]
pub struct LyapunovSettings(Py<PyDict>);

impl LyapunovSettings {
    /// The analysis options, checked.
    fn options(&self, py: Python<'_>) -> PyResult<LyapunovOptions> {
        let d = self.0.bind(py).as_any();
        // All read before any is checked, as pyo3 extracted the separate arguments.
        let (transient, align, duration) = (
            errors::entry(d, "transient")?,
            errors::entry(d, "align")?,
            errors::entry(d, "duration")?,
        );
        let (segments, interval) = (errors::entry(d, "segments")?, errors::entry(d, "interval")?);
        let method: String = errors::entry(d, "method")?;
        let (rtol, atol, max_steps) = (
            errors::entry(d, "rtol")?,
            errors::entry(d, "atol")?,
            errors::entry(d, "max_steps")?,
        );
        let opts = LyapunovOptions {
            transient,
            align,
            duration,
            segments,
            interval,
            method: vehicle::method(&method)?,
            opts: vehicle::options(rtol, atol, max_steps)?,
            ..LyapunovOptions::default()
        };
        opts.validate().map_err(errors::analysis)?;
        Ok(opts)
    }
}

/// The native `lyapunov` at one speed; see `hunting.lyapunov`.
#[pyfunction]
#[pyo3(signature = (speed, choice, settings, x0=None))]
pub fn lyapunov<'py>(
    py: Python<'py>,
    speed: f64,
    choice: Choice,
    settings: LyapunovSettings,
    x0: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = settings.options(py)?;
    let v = choice.build(Some(vehicle::positive("speed [m/s]", speed)?))?;
    on_vehicle!(&v, lyapunov_with(py, x0, opts))
}

fn scan_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
    speeds: Vec<f64>,
    x0: Option<Vec<f64>>,
    opts: LyapunovOptions,
    (threads, progress): (usize, Option<&Bound<'py, PyAny>>),
) -> PyResult<Bound<'py, PyDict>> {
    let x0 = vehicle::state::<N>(x0, 0.001)?;
    let m = m.clone();
    let values = speeds.clone();
    let points = background::run(py, progress, false, move |t| {
        let (out, _) = on_threads(threads, || {
            scan::<S, _, N, D>(&m, "V", &values, x0, &opts, |p| t.tick(p.done, p.total))
        })
        .map_err(errors::analysis)?;
        out.map_err(errors::analysis)
    })?;
    let nan = [f64::NAN; N];
    let mut exponents = Vec::with_capacity(points.len());
    let mut stderr = Vec::with_capacity(points.len());
    let mut messages = Vec::with_capacity(points.len());
    for p in &points {
        match &p.outcome {
            Ok(s) => {
                exponents.push(s.exponents);
                stderr.push(s.stderr);
                messages.push(None);
            }
            Err(e) => {
                exponents.push(nan);
                stderr.push(nan);
                messages.push(Some(hunting_analysis::ErrorChain(e).to_string()));
            }
        }
    }
    dict(
        py,
        vec![
            ("speed", vector(py, speeds).into_any()),
            ("exponents", matrix(py, exponents)?.into_any()),
            ("stderr", matrix(py, stderr)?.into_any()),
            ("message", messages.into_pyobject(py)?.into_any()),
        ],
    )
}

/// The native Lyapunov scan over `points` evenly spaced speeds from `start` to `end`.
#[pyfunction]
#[pyo3(signature = (start, end, points, choice, settings, x0=None, threads=0, progress=None))]
pub fn lyapunov_scan<'py>(
    py: Python<'py>,
    start: f64,
    end: f64,
    points: usize,
    choice: Choice,
    settings: LyapunovSettings,
    x0: Option<Vec<f64>>,
    threads: usize,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = settings.options(py)?;
    let speeds = grid(start, end, points).map_err(errors::analysis)?;
    let v = choice.build(Some(start))?;
    on_vehicle!(&v, scan_with(py, speeds, x0, opts, (threads, progress)))
}

/// The native `symbolic`: the report of a transition matrix (default: the paper's matrix A).
#[pyfunction]
#[pyo3(signature = (matrix=None, up_to=20))]
pub fn symbolic<'py>(
    py: Python<'py>,
    matrix: Option<&str>,
    up_to: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let m = match matrix {
        Some(text) => TransitionMatrix::parse(text).map_err(errors::symbolic)?,
        None => hunting_paper::claims::transition_matrix(),
    };
    let report = m.report(up_to).map_err(errors::symbolic)?;
    json(py, &report)
}
