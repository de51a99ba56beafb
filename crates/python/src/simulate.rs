//! `simulate`: a time series from the dense output on the grid `t = 0, every, 2 every, ...`
//! (s) after an unrecorded transient, with the located crossings of the flange switching
//! surfaces, as `hunting simulate` computes it (`hunting_analysis::timeseries::simulate`).

use std::time::Instant;

use hunting_analysis::timeseries::{TimeSeries, simulate as run_simulation};
use hunting_ode::{MethodKind, Options};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::background;
use crate::convert::{dict, json, matrix, vector};
use crate::errors;
use crate::vehicle::{self, Choice, Model, on_vehicle};

/// What one simulation needs besides the model.
#[derive(Debug, Clone, Copy)]
struct Setup {
    duration: f64,
    transient: f64,
    every: f64,
    method: MethodKind,
    opts: Options,
}

/// The transient (when any) and the recorded series.
fn integrate<S: Model<N>, const N: usize>(
    m: &S,
    x_start: [f64; N],
    s: Setup,
) -> PyResult<TimeSeries<N>> {
    let x0 = if s.transient > 0.0 {
        run_simulation(m, x_start, s.transient, s.transient, s.method, s.opts)
            .map_err(errors::analysis)?
            .final_state
    } else {
        x_start
    };
    run_simulation(m, x0, s.duration, s.every, s.method, s.opts).map_err(errors::analysis)
}

/// The series as a dict of arrays: `t`, `x`, the crossings and the flange contacts.
fn to_python<'py, const N: usize>(
    py: Python<'py>,
    ts: TimeSeries<N>,
    wall: f64,
    speed: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let rule = vehicle::contacts::<N>()?;
    let mut contact_t = Vec::new();
    let mut contact_x = Vec::new();
    let mut contact_rail = String::new();
    for c in &ts.crossings {
        if let Some(letter) = rule.entering(c.surface, c.rising) {
            contact_t.push(c.t);
            contact_x.push(c.x);
            contact_rail.push(letter as char);
        }
    }
    let crossings = dict(
        py,
        vec![
            (
                "t",
                vector(py, ts.crossings.iter().map(|c| c.t).collect()).into_any(),
            ),
            (
                "surface",
                numpy::PyArray1::from_vec(
                    py,
                    ts.crossings.iter().map(|c| c.surface as i64).collect(),
                )
                .into_any(),
            ),
            (
                "rising",
                numpy::PyArray1::from_vec(py, ts.crossings.iter().map(|c| c.rising).collect())
                    .into_any(),
            ),
            (
                "x",
                matrix(py, ts.crossings.iter().map(|c| c.x).collect())?.into_any(),
            ),
        ],
    )?;
    let contacts = dict(
        py,
        vec![
            ("t", vector(py, contact_t).into_any()),
            ("x", matrix(py, contact_x)?.into_any()),
            ("rail", contact_rail.into_pyobject(py)?.into_any()),
        ],
    )?;
    dict(
        py,
        vec![
            ("speed", speed.into_pyobject(py)?.into_any()),
            ("method", ts.method.into_pyobject(py)?.into_any()),
            ("stats", json(py, &ts.stats)?),
            ("switches", ts.switches.into_pyobject(py)?.into_any()),
            (
                "final_state",
                vector(py, ts.final_state.to_vec()).into_any(),
            ),
            ("wall_time_s", wall.into_pyobject(py)?.into_any()),
            ("t", vector(py, ts.t).into_any()),
            ("x", matrix(py, ts.x)?.into_any()),
            ("crossings", crossings.into_any()),
            ("contacts", contacts.into_any()),
        ],
    )
}

fn simulate_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
    x0: Option<Vec<f64>>,
    setup: Setup,
    speed: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let x_start = vehicle::state::<N>(x0, 0.001)?;
    let m = m.clone();
    let (ts, wall) = background::run(py, None, false, move |_| {
        let start = Instant::now();
        let ts = integrate(&m, x_start, setup)?;
        Ok((ts, start.elapsed().as_secs_f64()))
    })?;
    to_python(py, ts, wall, speed)
}

/// The native `simulate`; see `hunting.simulate` for the arguments (SI units).
#[pyfunction]
#[pyo3(signature = (choice, speed=None,
    duration=20.0, transient=0.0, x0=None, every=0.01, locate_kinks=true,
    method="dop853", rtol=1e-10, atol=1e-12, max_steps=50_000_000))]
pub fn simulate<'py>(
    py: Python<'py>,
    choice: Choice,
    speed: Option<f64>,
    duration: f64,
    transient: f64,
    x0: Option<Vec<f64>>,
    every: f64,
    locate_kinks: bool,
    method: &str,
    rtol: f64,
    atol: f64,
    max_steps: u64,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(v) = speed {
        vehicle::positive("speed [m/s]", v)?;
    }
    let setup = Setup {
        duration: vehicle::positive("duration [s]", duration)?,
        transient: vehicle::non_negative("transient [s]", transient)?,
        every: vehicle::positive("every [s]", every)?,
        method: vehicle::method(method)?,
        opts: Options {
            locate_surfaces: locate_kinks,
            ..vehicle::options(rtol, atol, max_steps)?
        },
    };
    let v = choice.build(speed)?;
    let speed = v.speed();
    on_vehicle!(&v, simulate_with(py, x0, setup, speed))
}
