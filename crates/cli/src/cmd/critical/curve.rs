//! `hunting critical --vary NAME=LO:HI`: the Hopf curve `V_L(p)` by continuation of the Hopf
//! condition, `V_NL` at sample values of `p` (point by point), their CSV and JSON files and a
//! figure (critical speed against the parameter, the bistable band shaded).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use hunting_analysis::critical::CriticalConfig;
use hunting_analysis::critical::fold_curve::{FoldCurve, fold_curve};
use hunting_analysis::critical::hopf_curve::{CurveConfig, HopfCurve, hopf_curve};
use hunting_analysis::critical::samples::{Sample, nonlinear_samples};
use hunting_analysis::critical::{Bound, NonlinearMethod};
use hunting_analysis::periodic::matrix_of;
use hunting_models::Symmetry;

use super::codim::{self, Codim};
use crate::model::{Laws, Loaded, ModelSpec};
use crate::options::{PlotAxes, report_plot_warnings};
use hunting_report::plot::{Colour, Curve, LinePlot, Marker, PlotWarning, line_xy};
use hunting_report::write::{
    Cell, Provenance, csv_table, csv_with_header, json_pretty, provenance_sidecar,
};
use serde::Serialize;
use serde_json::json;

/// A parameter and its range, `NAME=LO:HI`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vary {
    /// The parameter.
    pub name: String,
    /// The range.
    pub range: (f64, f64),
}

/// Parses `NAME=LO:HI`.
pub fn parse_vary(s: &str) -> Result<Vary, String> {
    let (name, lo, hi) = crate::options::parse_named_range(s, "")?;
    if lo >= hi {
        return Err(format!("the range {lo}:{hi} in '{s}' must increase"));
    }
    Ok(Vary {
        name,
        range: (lo, hi),
    })
}

/// What the curve mode computes and writes.
pub struct Request<'a> {
    /// The parameter and its range.
    pub vary: &'a Vary,
    /// Values where the Hopf curve is evaluated exactly.
    pub at: &'a [f64],
    /// Number of `V_NL` samples (0: none).
    pub samples: usize,
    /// The settings of one parameter set.
    pub config: CriticalConfig,
    /// Folder for hopf_curve.csv and nonlinear.csv.
    pub csv: Option<&'a PathBuf>,
    /// JSON file.
    pub out: Option<&'a PathBuf>,
    /// Figure (.png or .svg).
    pub plot: Option<&'a PathBuf>,
    /// The plot's ranges and units.
    pub axes: &'a PlotAxes,
}

#[derive(Serialize)]
struct Output<'a> {
    hopf_curve: &'a HopfCurve,
    nonlinear_samples: &'a [Sample],
    fold_curve: Option<&'a FoldCurve>,
    /// Where the fold curve crosses the Hopf curve: (parameter, speed).
    fold_meets_hopf: Vec<(f64, f64)>,
    /// The codimension-two points and the symmetry-breaking, period-doubling and grazing
    /// curves.
    codim2: &'a Codim,
    wall_s: f64,
    /// Wall time of each part (s).
    phases: Phases,
}

/// Wall time of each part of the curve mode (s).
#[derive(Debug, Default, Serialize)]
struct Phases {
    hopf_curve: f64,
    samples: f64,
    fold_curve: f64,
    codim2: f64,
}

/// The seconds since `t`, and `t` reset.
fn lap(t: &mut std::time::Instant) -> f64 {
    let e = t.elapsed().as_secs_f64();
    *t = std::time::Instant::now();
    e
}

/// `V_L` at `p` on the Hopf curve, by linear interpolation between its points (the first
/// segment that contains `p`).
fn hopf_at(c: &HopfCurve, p: f64) -> Option<f64> {
    c.points.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        ((a.parameter - p) * (b.parameter - p) <= 0.0 && a.parameter != b.parameter).then(|| {
            a.speed + (b.speed - a.speed) * (p - a.parameter) / (b.parameter - a.parameter)
        })
    })
}

/// The points where `V_fold(p) - V_L(p)` changes sign along the fold curve, by linear
/// interpolation between its points.
fn fold_meets_hopf(fold: &FoldCurve, hopf: &HopfCurve) -> Vec<(f64, f64)> {
    let d: Vec<Option<(f64, f64, f64)>> = fold
        .points
        .iter()
        .map(|q| hopf_at(hopf, q.parameter).map(|v| (q.parameter, q.speed, q.speed - v)))
        .collect();
    d.windows(2)
        .filter_map(|w| match (w[0], w[1]) {
            (Some(a), Some(b)) if a.2 * b.2 < 0.0 => {
                let f = a.2 / (a.2 - b.2);
                Some((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)))
            }
            _ => None,
        })
        .collect()
}

/// The fold curve through the sample whose `V_NL` is a located fold with the widest bistable
/// range (a fold away from the flange's grazing, where the fold condition is smooth).
fn fold_from_samples<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    model: &M::Model<L>,
    vary: &Vary,
    samples: &[Sample],
) -> Option<Result<FoldCurve>> {
    let (p0, v) = samples
        .iter()
        .filter_map(|s| {
            s.nonlinear
                .as_ref()
                .filter(|v| v.method == NonlinearMethod::Fold && v.bound == Bound::Located)
                .map(|v| (s.parameter, v, s.linear.unwrap_or(v.speed) - v.speed))
        })
        .max_by(|a, b| a.2.total_cmp(&b.2))
        .map(|(p, v, _)| (p, v))?;
    let start = codim::fold_start(vary, p0, (v.speed, &v.x0, v.period));
    let settings = codim::curve_settings(vary.range.1 - vary.range.0);
    let s = matrix_of(|x: &[f64; N]| model.symmetry(x));
    Some(
        fold_curve::<_, N, D>(
            model,
            "V",
            &start,
            Some(s),
            Default::default(),
            0,
            vary.range,
            settings,
        )
        .map_err(anyhow::Error::from),
    )
}

/// Runs the curve mode.
pub fn run<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    m: &Loaded<M, L, N>,
    r: Request<'_>,
    ctx: &mut crate::cmd::Ctx,
) -> Result<()> {
    let model = &m.model;
    let t0 = std::time::Instant::now();
    let mut t = t0;
    let mut phases = Phases::default();
    let values: Vec<f64> = match r.samples {
        0 => vec![],
        1 => vec![r.vary.range.0],
        // Rounded to 12 significant digits, so that 0.03 + 4 * 0.01 prints as 0.07.
        n => (0..n)
            .map(|k| r.vary.range.0 + (r.vary.range.1 - r.vary.range.0) * k as f64 / (n - 1) as f64)
            .map(|v| format!("{v:.11e}").parse().unwrap_or(v))
            .collect(),
    };
    let curve_config = CurveConfig {
        at: r.at.iter().chain(&values).copied().collect(),
        ..CurveConfig::new(&r.vary.name, r.vary.range)
    };
    let mut curve = hopf_curve::<_, N>(model, &r.config, &curve_config)
        .with_context(|| format!("continuing the Hopf curve in {}", r.vary.name))?;
    phases.hopf_curve = lap(&mut t);
    // Each sample searches its Hopf point within 2 % of the curve's V_L there.
    let searches: Vec<(f64, Option<(f64, f64)>)> = values
        .iter()
        .map(|v| {
            let on = curve.at.iter().find(|p| p.parameter == *v);
            (*v, on.map(|p| (0.98 * p.speed, 1.02 * p.speed)))
        })
        .collect();
    curve.at.retain(|p| r.at.contains(&p.parameter));
    let s = matrix_of(|x: &[f64; N]| model.symmetry(x));
    let samples = nonlinear_samples::<_, N, D>(model, Some(s), &r.config, &r.vary.name, &searches);
    phases.samples = lap(&mut t);
    let fold = match fold_from_samples::<M, L, N, D>(model, r.vary, &samples) {
        Some(Ok(f)) => Some(f),
        Some(Err(e)) => {
            ctx.warn(format!("the fold curve could not be started: {e:#}"));
            None
        }
        None => None,
    };
    phases.fold_curve = lap(&mut t);
    let meets = fold.as_ref().map_or(vec![], |f| fold_meets_hopf(f, &curve));
    let extra = codim::compute::<_, N, D>(model, s, &r.config, r.vary, &samples, fold.as_ref());
    phases.codim2 = lap(&mut t);
    let res = Output {
        hopf_curve: &curve,
        nonlinear_samples: &samples,
        fold_curve: fold.as_ref(),
        fold_meets_hopf: meets.clone(),
        codim2: &extra,
        wall_s: t0.elapsed().as_secs_f64(),
        phases,
    };
    let mut prov = Provenance::new(crate::cmd::command_line());
    prov.parameters = m.parameters_json()?;
    prov.method = "Hopf curve: pseudo-arclength continuation of Re lambda(V, p) = 0 for the critical pair of J(0; V, p), derivatives w^T J_q v / w^T v; V_NL: the periodic branch from the Hopf point followed at each sample value".into();
    prov.tolerances = json!({"hopf_corrector": "|Re lambda| <= max(1e-13 |lambda|, 10 N eps |J|_F) on the step hyperplane"});
    if let Some(path) = r.out {
        json_pretty(path, &res)?;
        provenance_sidecar(path, &prov)?;
    }
    if let Some(dir) = r.csv {
        write_csv(dir, &curve, &samples, &prov)?;
        if let Some(f) = &fold {
            write_curve_points(
                &dir.join("fold_curve.csv"),
                f,
                &["parameter", "V_fold", "period", "amplitude", "fold_test"],
                &prov,
            )?;
        }
        codim::write_csv(dir, &extra, &prov)?;
    }
    if let Some(path) = r.plot {
        let parts = Parts {
            fold: fold.as_ref(),
            meets: &meets,
            codim: &extra,
        };
        let w = plot(path, &curve, &samples, &parts, M::TITLE, r.axes)?;
        report_plot_warnings(ctx, &[(path.clone(), w)]);
    }
    if ctx.json_mode {
        return ctx.json(&res);
    }
    let out = &mut *ctx.out;
    print_text(out, &curve, &samples)?;
    if let Some(f) = &fold {
        print_fold(out, f, &meets)?;
    }
    codim::print(out, &extra, &r.vary.name)?;
    let ph = &res.phases;
    writeln!(
        out,
        "wall time {:.2} s (Hopf curve {:.3} s, samples {:.2} s, fold curve {:.2} s, codimension-two points and other curves {:.2} s)",
        res.wall_s, ph.hopf_curve, ph.samples, ph.fold_curve, ph.codim2
    )?;
    if !curve.complete {
        bail!(
            "the Hopf curve is incomplete (partial results above and in the files): {}",
            curve.stop
        );
    }
    Ok(())
}

fn print_fold(out: &mut dyn Write, f: &FoldCurve, meets: &[(f64, f64)]) -> Result<()> {
    let (lo, hi) = f
        .points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
            (a.min(q.parameter), b.max(q.parameter))
        });
    writeln!(
        out,
        "fold-of-cycles curve (continuation of the fold of the widest bistable sample): {} points, {} in [{lo:e}, {hi:e}]; towards lower {}: {}; towards higher: {}",
        f.points.len(),
        f.parameter,
        f.parameter,
        f.stops.0,
        f.stops.1
    )?;
    for (p, v) in meets {
        writeln!(
            out,
            "  the fold curve crosses the Hopf curve at {} = {p:.6e}, V = {v:.6} m/s (linear interpolation between fold points): V_NL separates from V_L there",
            f.parameter
        )?;
    }
    Ok(())
}

fn print_text(out: &mut dyn Write, c: &HopfCurve, samples: &[Sample]) -> Result<()> {
    let first = c.points.first();
    let last = c.points.last();
    writeln!(
        out,
        "Hopf curve in {} over [{}, {}]: {} points, {}; from V_L = {:.6} to {:.6} m/s",
        c.parameter,
        c.range.0,
        c.range.1,
        c.points.len(),
        c.stop,
        first.map_or(f64::NAN, |p| p.speed),
        last.map_or(f64::NAN, |p| p.speed)
    )?;
    let not_first = c.points.iter().filter(|p| !p.first_loss).count();
    if not_first > 0 {
        writeln!(
            out,
            "  at {not_first} points another eigenvalue has Re >= 0: the curve is not the stability boundary there"
        )?;
    }
    for p in &c.at {
        writeln!(
            out,
            "  {} = {:e}: V_L = {:.9} m/s, omega = {:.6} rad/s, dV_L/d{} = {:.6e} (Re lambda = {:.1e})",
            c.parameter, p.parameter, p.speed, p.omega, c.parameter, p.slope, p.residual
        )?;
    }
    for s in samples {
        match (&s.nonlinear, &s.error) {
            (Some(v), _) => writeln!(
                out,
                "  {} = {:e}: V_L = {:.6}, V_NL = {:.6} m/s ({:?}, {:?}, Hopf point {})",
                c.parameter,
                s.parameter,
                s.linear.unwrap_or(f64::NAN),
                v.speed,
                v.method,
                v.bound,
                s.criticality
                    .map_or("-".into(), |c| format!("{c:?}").to_lowercase())
            )?,
            (None, Some(e)) => writeln!(out, "  {} = {:e}: {e}", c.parameter, s.parameter)?,
            (None, None) => writeln!(
                out,
                "  {} = {:e}: V_L = {:.6}, no stable orbit on the branch",
                c.parameter,
                s.parameter,
                s.linear.unwrap_or(f64::NAN)
            )?,
        }
    }
    Ok(())
}

/// Writes the points of a fold-of-cycles (or other condition) curve to `path`, one row
/// `(parameter, V, period, amplitude, test function)` each, under the column names `header`,
/// with the provenance sidecar.
pub fn write_curve_points(
    path: &Path,
    f: &FoldCurve,
    header: &[&str; 5],
    prov: &Provenance,
) -> Result<()> {
    let rows = f
        .points
        .iter()
        .map(|q| vec![q.parameter, q.speed, q.period, q.amplitude, q.fold_test]);
    csv_with_header(path, header, rows)?;
    provenance_sidecar(path, prov)?;
    Ok(())
}

fn write_csv(dir: &Path, c: &HopfCurve, samples: &[Sample], prov: &Provenance) -> Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let path = dir.join("hopf_curve.csv");
    let rows = c.points.iter().map(|p| {
        vec![
            Cell::Num(p.parameter),
            Cell::Num(p.speed),
            Cell::Num(p.omega),
            Cell::Num(p.period),
            Cell::Num(p.slope),
            Cell::Num(p.transversality),
            Cell::Num(p.residual),
            Cell::from(if p.first_loss { "true" } else { "false" }),
        ]
    });
    csv_table(
        &path,
        &[
            "parameter",
            "V_L",
            "omega",
            "period",
            "dV_L_dp",
            "dRe_dV",
            "re_lambda",
            "first_loss",
        ],
        rows,
    )?;
    provenance_sidecar(&path, prov)?;
    let path = dir.join("nonlinear.csv");
    let rows = samples.iter().map(|s| {
        let v = s.nonlinear.as_ref();
        vec![
            s.parameter,
            s.linear.unwrap_or(f64::NAN),
            v.map_or(f64::NAN, |v| v.speed),
            v.map_or(f64::NAN, |v| v.error),
            v.map_or(f64::NAN, |v| v.amplitude),
            v.map_or(f64::NAN, |v| v.period),
        ]
    });
    csv_with_header(
        &path,
        &[
            "parameter",
            "V_L",
            "V_NL",
            "V_NL_error",
            "amplitude",
            "period",
        ],
        rows,
    )?;
    provenance_sidecar(&path, prov)?;
    Ok(())
}

/// The parts of the figure besides the Hopf curve and the samples.
struct Parts<'a> {
    fold: Option<&'a FoldCurve>,
    meets: &'a [(f64, f64)],
    codim: &'a Codim,
}

fn plot(
    path: &Path,
    c: &HopfCurve,
    samples: &[Sample],
    parts: &Parts<'_>,
    title: &str,
    axes: &PlotAxes,
) -> Result<Vec<PlotWarning>> {
    // Speeds above three times the largest sampled V_NL (or the curve's start) are cut, so
    // that a curve rising to infinite speed does not flatten the rest.
    let top = samples
        .iter()
        .filter_map(|s| s.nonlinear.as_ref().map(|v| v.speed))
        .chain(c.points.first().map(|p| p.speed))
        .fold(0.0f64, f64::max)
        * 3.0;
    let mut curves = vec![Curve {
        label: "V_L (Hopf curve, continuation)".into(),
        points: c
            .points
            .iter()
            .map(|p| (p.parameter, if p.speed <= top { p.speed } else { f64::NAN }))
            .collect(),
        colour: Colour::Palette(0),
        ..Curve::default()
    }];
    let nl: Vec<&Sample> = samples
        .iter()
        .filter(|s| s.nonlinear.is_some() && s.linear.is_some())
        .collect();
    if !nl.is_empty() {
        let pts: Vec<(f64, f64)> = nl
            .iter()
            .map(|s| {
                (
                    s.parameter,
                    s.nonlinear.as_ref().map_or(f64::NAN, |v| v.speed),
                )
            })
            .collect();
        let band = nl
            .iter()
            .zip(&pts)
            .map(|(s, p)| (p.1, s.linear.unwrap_or(p.1).max(p.1)))
            .collect();
        curves.push(Curve {
            label: "V_NL (branch followed at each sample)".into(),
            points: pts,
            colour: Colour::Palette(1),
            dashed: true,
            marker: Some(Marker::Dot(3)),
            band: Some(band),
            band_label: "bistable: x = 0 and hunting both stable".into(),
            ..Curve::default()
        });
    }
    if let Some(f) = parts.fold {
        curves.push(Curve {
            label: "fold of periodic orbits (continuation)".into(),
            points: f
                .points
                .iter()
                .map(|q| (q.parameter, if q.speed <= top { q.speed } else { f64::NAN }))
                .collect(),
            colour: Colour::Palette(2),
            ..Curve::default()
        });
    }
    curves.extend(codim::plot_curves(parts.codim, top));
    if !parts.meets.is_empty() {
        curves.push(Curve {
            label: "V_NL separates from V_L (fold curve meets Hopf curve)".into(),
            points: parts
                .meets
                .iter()
                .flat_map(|p| [*p, (f64::NAN, f64::NAN)])
                .collect(),
            colour: Colour::Palette(1),
            marker: Some(Marker::Dot(5)),
            ..Curve::default()
        });
    }
    let p = LinePlot {
        title: format!("Critical speeds of {title} against {}", c.parameter),
        x_label: hunting_models::PARAMETERS
            .iter()
            .find(|q| q.name == c.parameter)
            .map_or(c.parameter.clone(), |q| format!("{} [{}]", q.name, q.unit)),
        y_label: "critical speed [m/s]".into(),
        curves,
        x_range: axes.x_range,
        y_range: axes.y_range,
        x_units: axes.axis_units(),
        y_units: axes.axis_units(),
        ..LinePlot::default()
    };
    Ok(line_xy(path, &p)?)
}
