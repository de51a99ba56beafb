//! `sweep`: the brute-force amplitude diagram of `hunting sweep` (the paper's figures 3, 4,
//! 7-9, 13): at each speed of an evenly spaced grid, the returns to the section (the wheelset:
//! `x2 = 0`, maxima of `x1`) after a transient, with the flange contacts and a classification
//! of the attractor, computed in parallel by `hunting_analysis::sweep::sweep` with the same
//! configuration as the command line (so the returns are bit for bit those of its CSV).
//!
//! With `journal=PATH` every finished speed is appended to a journal; a sweep stopped by
//! Ctrl-C and called again with the same arguments resumes from it, and the journal is
//! removed once the sweep is complete.

use std::ops::ControlFlow;
use std::path::PathBuf;

use hunting_analysis::attractor::ClassifyOptions;
use hunting_analysis::section::{Extremum, ReturnOptions};
use hunting_analysis::sweep::{
    Directions, GridOutcome, Journal, ParameterGrid, SweepConfig, SweepMode, SweepOutcome,
    on_threads, sweep as run_sweep,
};
use hunting_ode::MethodKind;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::background::{self, Ticker};
use crate::convert::{dict, json, returns};
use crate::errors::{self, value_error};
use crate::vehicle::{self, Choice, Model, Vehicle, on_vehicle};

/// The sweep's settings, as the command line's options.
#[derive(Debug, Clone)]
struct Setup {
    grid: ParameterGrid,
    transient: f64,
    record: usize,
    minima: bool,
    directions: Directions,
    mode: SweepMode,
    x0: Option<Vec<f64>>,
    chunk_len: usize,
    warmup: Option<f64>,
    method: MethodKind,
    opts: hunting_ode::Options,
    class_tol: f64,
    threads: usize,
    journal: Option<(PathBuf, bool, bool)>,
    identity: String,
}

fn config<const N: usize>(s: &Setup) -> PyResult<SweepConfig<N>> {
    let cfg = SweepConfig {
        parameter: "V",
        grid: s.grid,
        directions: s.directions,
        mode: s.mode,
        x0: vehicle::state::<N>(s.x0.clone(), 0.001)?,
        returns: ReturnOptions {
            index: vehicle::section_index::<N>(),
            ..ReturnOptions::paper(s.transient, s.record)
        },
        warmup: s.warmup.unwrap_or(2.0 * s.transient),
        chunk_len: s.chunk_len,
        method: s.method,
        opts: s.opts,
        rule: vehicle::contacts::<N>()?,
        classify: ClassifyOptions {
            tol: s.class_tol,
            floor: (1e3 * s.opts.tol.atol).max(ClassifyOptions::default().floor),
            ..ClassifyOptions::on_section(vehicle::section_index::<N>(), 0)
        },
    };
    cfg.validate().map_err(errors::analysis)?;
    Ok(cfg)
}

/// Runs the sweep on the worker thread, reporting progress and stopping on cancel.
fn compute<S: Model<N>, const N: usize>(
    m: &S,
    cfg: &SweepConfig<N>,
    s: &Setup,
    ticker: &Ticker,
) -> PyResult<SweepOutcome<N>> {
    let journal = match &s.journal {
        Some((path, restart, fsync)) => Some(
            Journal::<N>::open(
                path,
                &format!("{} {}", cfg.identity(), s.identity),
                *restart,
                *fsync,
            )
            .map_err(|e| errors::sweep(e.into()))?,
        ),
        None => None,
    };
    let (outcome, _) = on_threads(s.threads, || {
        run_sweep(m, cfg, journal.as_ref(), |p| {
            ticker.tick(p.done, p.total);
            if ticker.cancelled() {
                ControlFlow::Break(())
            } else {
                ControlFlow::Continue(())
            }
        })
    })
    .map_err(errors::analysis)?;
    let outcome = outcome.map_err(errors::sweep)?;
    if !outcome.complete {
        return Err(errors::runtime_error(
            "the sweep stopped before all speeds were done; call it again with the same journal to resume",
        ));
    }
    if let Some(j) = journal {
        j.remove().map_err(|e| errors::sweep(e.into()))?;
    }
    Ok(outcome)
}

/// The outcome as `returns` (a table of the recorded returns) and `classes` (one dict per
/// speed: the attractor's classification, or the failure).
fn to_python<'py, const N: usize>(
    py: Python<'py>,
    outcome: &SweepOutcome<N>,
    minima: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let rows: Vec<_> = outcome
        .results
        .iter()
        .flat_map(|r| {
            r.returns()
                .iter()
                .filter(|q| minima || q.extremum == Extremum::Maximum)
                .map(move |q| (r.value, r.pass.name(), q))
        })
        .collect();
    let classes = pyo3::types::PyList::empty(py);
    for r in &outcome.results {
        let message = match &r.outcome {
            GridOutcome::Failed { failure } => Some(failure.to_string()),
            GridOutcome::Done { .. } => None,
        };
        let c = dict(
            py,
            vec![
                ("speed", r.value.into_pyobject(py)?.into_any()),
                ("direction", r.pass.name().into_pyobject(py)?.into_any()),
                ("attractor", json(py, &r.attractor)?),
                ("message", message.into_pyobject(py)?.into_any()),
            ],
        )?;
        classes.append(c)?;
    }
    dict(
        py,
        vec![
            ("returns", returns(py, &rows)?.into_any()),
            ("classes", classes.into_any()),
            ("computed", outcome.computed.into_pyobject(py)?.into_any()),
            ("resumed", outcome.resumed.into_pyobject(py)?.into_any()),
        ],
    )
}

fn sweep_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
    setup: Setup,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = config::<N>(&setup)?;
    let m = m.clone();
    let minima = setup.minima;
    let outcome = background::run(py, progress, true, move |t| compute(&m, &cfg, &setup, t))?;
    to_python(py, &outcome, minima)
}

fn parse_directions(s: &str) -> PyResult<Directions> {
    match s {
        "up" => Ok(Directions::Up),
        "down" => Ok(Directions::Down),
        "both" => Ok(Directions::Both),
        _ => Err(value_error(format!(
            "unknown direction {s:?}; choose \"up\", \"down\" or \"both\""
        ))),
    }
}

fn parse_mode(s: &str) -> PyResult<SweepMode> {
    match s {
        "follow" => Ok(SweepMode::Follow),
        "fresh" => Ok(SweepMode::Fresh),
        _ => Err(value_error(format!(
            "unknown mode {s:?}; choose \"follow\" or \"fresh\""
        ))),
    }
}

/// What identifies the parameters in a journal: every value but the swept speed.
fn identity(v: &Vehicle, model: &str) -> PyResult<String> {
    let values: Vec<String> = v
        .values()?
        .into_iter()
        .filter(|(n, _)| *n != "V")
        .map(|(n, x)| format!("{n}={x:?}"))
        .collect();
    Ok(format!(
        "hunting-python {} model={model} {}",
        env!("CARGO_PKG_VERSION"),
        values.join(",")
    ))
}

/// The native `sweep`; see `hunting.sweep` for the arguments (SI units).
#[pyfunction]
#[pyo3(signature = (start, end, points, choice,
    transient=1000.0, record=300, minima=false, direction="up",
    mode="follow", x0=None, chunk_len=50, warmup=None, method="dop853", rtol=1e-8,
    atol=1e-12, max_steps=50_000_000, class_tol=1e-6, threads=0, journal=None,
    restart=false, fsync=true, progress=None))]
pub fn sweep<'py>(
    py: Python<'py>,
    start: f64,
    end: f64,
    points: usize,
    choice: Choice,
    transient: f64,
    record: usize,
    minima: bool,
    direction: &str,
    mode: &str,
    x0: Option<Vec<f64>>,
    chunk_len: usize,
    warmup: Option<f64>,
    method: &str,
    rtol: f64,
    atol: f64,
    max_steps: u64,
    class_tol: f64,
    threads: usize,
    journal: Option<PathBuf>,
    restart: bool,
    fsync: bool,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    if record == 0 {
        return Err(value_error("record must be at least 1"));
    }
    let grid = ParameterGrid::new(start, end, points).map_err(errors::analysis)?;
    let v = choice.build(Some(start))?;
    let setup = Setup {
        grid,
        transient: vehicle::non_negative("transient [s]", transient)?,
        record,
        minima,
        directions: parse_directions(direction)?,
        mode: parse_mode(mode)?,
        x0,
        chunk_len,
        warmup: warmup
            .map(|w| vehicle::non_negative("warmup [s]", w))
            .transpose()?,
        method: vehicle::method(method)?,
        opts: vehicle::options(rtol, atol, max_steps)?,
        class_tol: vehicle::positive("class_tol", class_tol)?,
        threads,
        journal: journal.map(|p| (p, restart, fsync)),
        identity: identity(&v, &choice.model()?)?,
    };
    on_vehicle!(&v, sweep_with(py, setup, progress))
}
