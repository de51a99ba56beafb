//! `follow` and `critical`: path following of periodic orbits in the speed from the Hopf
//! point of the trivial solution (the program PATH of the paper, §4: pseudo-arclength
//! continuation of shooting solutions with Floquet multipliers, stability and located special
//! points; with `auto=True` the switching at pitchforks and period doublings and the seeding
//! from coarse attractor searches of `hunting follow --auto`), and the critical speeds of a
//! parameter set (`V_L` at the Hopf point, `V_NL` the lowest speed of a stable hunting orbit,
//! the bistable range, `hunting_analysis::critical::critical_speeds`), both with the command
//! line's defaults.

use hunting_analysis::critical::{CriticalConfig, critical_speeds};
use hunting_analysis::diagram::{DiagramConfig, Seeding, auto_diagram};
use hunting_analysis::equilibrium::locate_hopf;
use hunting_analysis::periodic::{Integration, matrix_of};
use hunting_analysis::sweep::on_threads;
use pyo3::prelude::*;

use crate::background;
use crate::convert::json;
use crate::errors::{self, value_error};
use crate::vehicle::{self, Choice, Model, on_vehicle};

/// The settings of `follow`, as the command line's options.
#[derive(Debug, Clone)]
pub struct FollowSetup {
    lower: Option<f64>,
    to: f64,
    diagram: DiagramConfig,
    /// The attractor searches of `auto=True`.
    seeding: Option<SeedSettings>,
    threads: usize,
    x0: Option<Vec<f64>>,
}

/// The attractor searches that seed the diagram with `auto=True` (`hunting follow --auto`).
#[derive(Debug, Clone)]
struct SeedSettings {
    seeds: Vec<f64>,
    transient: f64,
    gap_spacing: f64,
    gap_samples: usize,
    search_rtol: f64,
}

/// The diagram and the notes of the seeding, on the worker thread.
fn compute<S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    s: &FollowSetup,
    x_start: [f64; N],
) -> PyResult<(hunting_analysis::diagram::Diagram, Vec<String>)> {
    let sym = matrix_of(|x: &[f64; N]| m.symmetry(x));
    let lo = s.lower.unwrap_or(1.0);
    if lo >= s.to {
        return Err(value_error(format!("speed {lo} must be below to {}", s.to)));
    }
    let h = locate_hopf(m, &[0.0; N], "V", lo, s.to, 1e-10).map_err(errors::analysis)?;
    let mut c = s.diagram.clone();
    c.continuation.p_min = s.lower.unwrap_or(h.value - 0.5).min(h.value);
    c.continuation.p_max = s.to;
    let seeding = s.seeding.as_ref().map(|g| {
        let mut speeds: Vec<f64> = g
            .seeds
            .iter()
            .copied()
            .filter(|v| *v > h.value && *v < s.to)
            .collect();
        speeds.sort_by(f64::total_cmp);
        speeds.dedup();
        let mut mirror = [0.0; N];
        mirror[0] = -x_start[0];
        Seeding {
            values: speeds,
            transient: g.transient,
            search_rtol: g.search_rtol,
            gap_spacing: g.gap_spacing,
            gap_samples: g.gap_samples,
            ..Seeding::new("V", vec![x_start, mirror])
        }
    });
    auto_diagram::<_, N, D>(
        m,
        &[0.0; N],
        Some(&h),
        Some(sym),
        vec![],
        seeding.as_ref(),
        &c,
    )
    .map_err(errors::analysis)
}

fn follow_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
    s: FollowSetup,
) -> PyResult<Bound<'py, PyAny>> {
    let x_start = vehicle::state::<N>(s.x0.clone(), 0.005)?;
    let m = m.clone();
    let (d, notes) = background::run(py, None, false, move |_| {
        on_threads(s.threads, || compute::<S, N, D>(&m, &s, x_start))
            .map_err(errors::analysis)?
            .0
    })?;
    let out = json(py, &d)?;
    out.set_item("seeds", notes)?;
    Ok(out)
}

/// The native `follow`; see `hunting.follow` for the arguments (SI units).
#[pyfunction]
#[pyo3(signature = (choice, speed=None,
    to=50.0, max_step=0.25, tol=1e-10, rtol=1e-12, locate_tol=1e-7, segments=1, auto=false,
    depth=2, seeds=None, transient=300.0, gap_spacing=0.02, gap_samples=32, search_rtol=1e-8,
    threads=0, x0=None, hopf_amplitude=1e-4, max_branches=40, method="dop853"))]
pub fn follow<'py>(
    py: Python<'py>,
    choice: Choice,
    speed: Option<f64>,
    to: f64,
    max_step: f64,
    tol: f64,
    rtol: f64,
    locate_tol: f64,
    segments: usize,
    auto: bool,
    depth: usize,
    seeds: Option<Vec<f64>>,
    transient: f64,
    gap_spacing: f64,
    gap_samples: usize,
    search_rtol: f64,
    threads: usize,
    x0: Option<Vec<f64>>,
    hopf_amplitude: f64,
    max_branches: usize,
    method: &str,
) -> PyResult<Bound<'py, PyAny>> {
    if segments == 0 || segments > 64 {
        return Err(value_error(format!(
            "segments = {segments} must be 1 to 64"
        )));
    }
    vehicle::non_negative("gap_spacing [m/s]", gap_spacing)?;
    for (what, v) in [
        ("to [m/s]", to),
        ("max_step [m/s]", max_step),
        ("tol", tol),
        ("locate_tol [m/s]", locate_tol),
        ("transient [s]", transient),
        ("hopf_amplitude [m]", hopf_amplitude),
    ] {
        vehicle::positive(what, v)?;
    }
    vehicle::options(rtol, 1e-12, 1)?;
    vehicle::options(search_rtol, 1e-12, 1)?;
    let mut diagram = DiagramConfig {
        integration: Integration {
            method: vehicle::method(method)?,
            rtol,
            ..Integration::default()
        },
        segments,
        hopf_amplitude,
        depth: if auto { depth } else { 0 },
        max_branches,
        ..DiagramConfig::default()
    };
    diagram.continuation.residual_tol = tol;
    diagram.continuation.step_tol = 10.0 * tol;
    diagram.continuation.locate_tol = locate_tol;
    diagram.continuation.dp_max = max_step;
    let setup = FollowSetup {
        lower: speed
            .map(|v| vehicle::positive("speed [m/s]", v))
            .transpose()?,
        to,
        diagram,
        seeding: auto.then(|| SeedSettings {
            // `hunting follow --seeds 10.5:49.5:1`.
            seeds: seeds.unwrap_or_else(|| (0..=39).map(|k| 10.5 + f64::from(k)).collect()),
            transient,
            gap_spacing,
            gap_samples,
            search_rtol,
        }),
        threads,
        x0,
    };
    let v = choice.build(None)?;
    on_vehicle!(&v, follow_with(py, setup))
}

fn critical_with<'py, S: Model<N>, const N: usize, const D: usize>(
    m: &S,
    py: Python<'py>,
    c: CriticalConfig,
    threads: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let m = m.clone();
    let speeds = background::run(py, None, false, move |_| {
        let sym = matrix_of(|x: &[f64; N]| m.symmetry(x));
        on_threads(threads, || critical_speeds::<_, N, D>(&m, Some(sym), &c))
            .map_err(errors::analysis)?
            .0
            .map_err(errors::critical)
    })?;
    json(py, &speeds)
}

/// The native `critical`; see `hunting.critical` for the arguments (SI units).
#[pyfunction]
#[pyo3(signature = (choice, from_speed=1.0,
    to=200.0, floor=None, ceiling=None, max_step=0.25, rtol=1e-11, convergence=true,
    threads=0))]
pub fn critical<'py>(
    py: Python<'py>,
    choice: Choice,
    from_speed: f64,
    to: f64,
    floor: Option<f64>,
    ceiling: Option<f64>,
    max_step: f64,
    rtol: f64,
    convergence: bool,
    threads: usize,
) -> PyResult<Bound<'py, PyAny>> {
    if from_speed >= to {
        return Err(value_error(format!(
            "from_speed {from_speed} must be below to {to}"
        )));
    }
    vehicle::positive("from_speed [m/s]", from_speed)?;
    vehicle::positive("max_step [m/s]", max_step)?;
    vehicle::options(rtol, 1e-12, 1)?;
    let mut c = CriticalConfig {
        search: (from_speed, to),
        floor: floor
            .map(|f| vehicle::positive("floor [m/s]", f))
            .transpose()?,
        ceiling: ceiling
            .map(|f| vehicle::positive("ceiling [m/s]", f))
            .transpose()?,
        convergence,
        ..CriticalConfig::default()
    };
    c.diagram.integration.rtol = rtol;
    c.diagram.continuation.dp_max = max_step;
    let v = choice.build(None)?;
    on_vehicle!(&v, critical_with(py, c, threads))
}
