//! `hunting critical --vary`: the codimension-two points and the curves of the other
//! codimension-one points of the periodic branches (issue 19, item 2):
//! - the changes of the Hopf point's criticality between samples of opposite criticality,
//!   located on the Hopf curve ([`locate_criticality_change`]);
//! - the cusps and fold-grazing points of the fold curve ([`fold_curve_points`]);
//! - the symmetry-breaking, period-doubling and grazing curves, each continued in `(V, p)`
//!   ([`condition_curve`]) from a smooth special point of that kind on a sample's branch.

use std::io::Write;
use std::path::Path;

use anyhow::Result;
use hunting_analysis::bifurcation::{Kind, SpecialPoint};
use hunting_analysis::continuation::Settings;
use hunting_analysis::critical::codim2::{
    CriticalityChange, FoldCurvePoint, fold_curve_points, locate_criticality_change,
};
use hunting_analysis::critical::fold_curve::{Condition, FoldCurve, FoldStart, condition_curve};
use hunting_analysis::critical::samples::Sample;
use hunting_analysis::critical::{CriticalConfig, Criticality};
use hunting_models::Parametric;
use hunting_ode::System;
use hunting_report::plot::{Colour, Curve, Marker};
use hunting_report::write::{Provenance, csv_with_header, provenance_sidecar};
use serde::Serialize;

use super::curve::{Vary, write_curve_points};

/// The start of a two-parameter curve in `vary` at its value `p0`, from a located point: the
/// speed, the orbit's state on its section (`N` values) and its period.
pub fn fold_start<const N: usize>(
    vary: &Vary,
    p0: f64,
    (speed, x, period): (f64, &[f64], f64),
) -> FoldStart<N> {
    let mut x0 = [0.0; N];
    x0.copy_from_slice(x);
    FoldStart {
        parameter: vary.name.clone(),
        p0,
        speed,
        x0,
        period,
    }
}

/// The continuation settings of the two-parameter curves of periodic orbits over `width`.
pub fn curve_settings(width: f64) -> Settings {
    Settings {
        p_weight: width,
        ds: 0.01,
        ds_max: 0.05,
        ds_min: 1e-6,
        dp_max: width / 50.0,
        max_points: 500,
        residual_tol: 1e-9,
        step_tol: 1e-8,
        ..Settings::default()
    }
}

/// A curve of one condition and where it started.
#[derive(Debug, Serialize)]
pub struct NamedCurve {
    /// The condition continued.
    pub condition: Condition,
    /// The start: (parameter, speed) of the sample's special point.
    pub start: (f64, f64),
    /// The curve.
    pub curve: FoldCurve,
}

/// Everything this module adds to the curve mode's output.
#[derive(Debug, Default, Serialize)]
pub struct Codim {
    /// The located changes of the Hopf point's criticality.
    pub criticality_changes: Vec<CriticalityChange>,
    /// The cusps and fold-grazing points of the fold curve.
    pub fold_curve_points: Vec<FoldCurvePoint>,
    /// The symmetry-breaking, period-doubling and grazing curves.
    pub curves: Vec<NamedCurve>,
    /// What could not be computed, and why.
    pub notes: Vec<String>,
}

/// Locates the criticality change between every two neighbouring samples of opposite
/// criticality, to `1e-5` of the range.
fn criticality_changes<S, const N: usize, const D: usize>(
    model: &S,
    symmetry: [[f64; N]; N],
    config: &CriticalConfig,
    vary: &Vary,
    samples: &[Sample],
    c: &mut Codim,
) where
    S: System<N> + Parametric + Clone,
{
    let tol = 1e-5 * (vary.range.1 - vary.range.0);
    let known: Vec<(f64, Criticality)> = samples
        .iter()
        .filter_map(|s| s.criticality.map(|k| (s.parameter, k)))
        .filter(|(_, k)| *k != Criticality::Undecided)
        .collect();
    for w in known.windows(2) {
        if w[0].1 == w[1].1 {
            continue;
        }
        match locate_criticality_change::<S, N, D>(
            model,
            Some(symmetry),
            config,
            &vary.name,
            (w[0].0, w[1].0),
            tol,
        ) {
            Ok(ch) => c.criticality_changes.push(ch),
            Err(e) => c.notes.push(format!(
                "criticality change in [{:e}, {:e}] not located: {}",
                w[0].0,
                w[1].0,
                hunting_analysis::ErrorChain(&e)
            )),
        }
    }
}

/// The special point of `kind` (smooth, converged; the lowest in speed) of the middle one of
/// the samples that have one.
fn start_for(
    samples: &[Sample],
    kind: Kind,
    check: impl Fn(&SpecialPoint) -> bool,
) -> Option<(f64, &SpecialPoint)> {
    let with: Vec<(f64, &SpecialPoint)> = samples
        .iter()
        .filter_map(|s| {
            s.special
                .iter()
                .filter(|p| p.kind == kind && p.converged && p.is_smooth_crossing() && check(p))
                .min_by(|a, b| a.value.total_cmp(&b.value))
                .map(|p| (s.parameter, p))
        })
        .collect();
    with.get(with.len() / 2).copied()
}

/// Continues the symmetry-breaking, period-doubling and grazing curves from the samples.
fn condition_curves<S, const N: usize, const D: usize>(
    model: &S,
    symmetry: [[f64; N]; N],
    amp: usize,
    vary: &Vary,
    samples: &[Sample],
    c: &mut Codim,
) where
    S: System<N> + Parametric + Clone,
{
    let delta = model.get("delta").ok();
    let mut conditions = vec![
        (Kind::SymmetryBreaking, Condition::SymmetryBreaking),
        (Kind::PeriodDoubling, Condition::PeriodDoubling),
    ];
    match delta {
        Some(level) => conditions.push((Kind::Grazing, Condition::Grazing { level })),
        None => c
            .notes
            .push("grazing curve: the model has no parameter delta".into()),
    }
    for (kind, condition) in conditions {
        let at_flange = |p: &SpecialPoint| delta.is_none_or(|d| (p.max - d).abs() <= 1e-3 * d);
        let Some((p0, sp)) = start_for(samples, kind, |p| kind != Kind::Grazing || at_flange(p))
        else {
            c.notes.push(format!(
                "{} curve: no smooth {} point on the sampled branches",
                condition.name(),
                kind.name()
            ));
            continue;
        };
        let start = fold_start(vary, p0, (sp.value, &sp.x0, sp.period));
        let task = (
            Default::default(),
            amp,
            vary.range,
            curve_settings(vary.range.1 - vary.range.0),
        );
        match condition_curve::<S, N, D>(model, "V", &start, condition, Some(symmetry), task) {
            Ok(curve) => c.curves.push(NamedCurve {
                condition,
                start: (p0, sp.value),
                curve,
            }),
            Err(e) => c.notes.push(format!(
                "{} curve from {} = {p0:e}, V = {}: {}",
                condition.name(),
                vary.name,
                sp.value,
                hunting_analysis::ErrorChain(&e)
            )),
        }
    }
}

/// Computes everything of this module.
pub fn compute<S, const N: usize, const D: usize>(
    model: &S,
    symmetry: [[f64; N]; N],
    config: &CriticalConfig,
    vary: &Vary,
    samples: &[Sample],
    fold: Option<&FoldCurve>,
) -> Codim
where
    S: System<N> + Parametric + Clone,
{
    let mut c = Codim::default();
    criticality_changes::<S, N, D>(model, symmetry, config, vary, samples, &mut c);
    if let (Some(f), Ok(delta)) = (fold, model.get("delta")) {
        c.fold_curve_points = fold_curve_points(f, delta, 1e-3 * delta);
    }
    condition_curves::<S, N, D>(model, symmetry, config.diagram.amp, vary, samples, &mut c);
    c
}

fn range_of(f: &FoldCurve) -> (f64, f64) {
    f.points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
            (a.min(q.parameter), b.max(q.parameter))
        })
}

/// Prints the results.
pub fn print(out: &mut dyn Write, c: &Codim, name: &str) -> Result<()> {
    for ch in &c.criticality_changes {
        writeln!(
            out,
            "criticality change of the Hopf point (sigma = 0, Bautin analogue): {name} = {:.6e} +- {:.1e}, V_L = {:.6} m/s; {} below, {} above (sigma {:.2e} / {:.2e} at the final bracket)",
            ch.parameter,
            ch.error,
            ch.speed,
            if ch.supercritical_below {
                "supercritical"
            } else {
                "subcritical"
            },
            if ch.supercritical_below {
                "subcritical"
            } else {
                "supercritical"
            },
            ch.residual.0.sigma,
            ch.residual.1.sigma
        )?;
    }
    for p in &c.fold_curve_points {
        writeln!(
            out,
            "fold curve: {:?} at {name} = {:.6e} +- {:.1e}, V = {:.6} m/s (residual {:.1e})",
            p.kind, p.parameter, p.error, p.speed, p.residual
        )?;
    }
    for n in &c.curves {
        let (lo, hi) = range_of(&n.curve);
        writeln!(
            out,
            "{} curve (continuation from {name} = {:e}, V = {:.6}): {} points, {name} in [{lo:e}, {hi:e}]; towards lower: {}; towards higher: {}",
            n.condition.name(),
            n.start.0,
            n.start.1,
            n.curve.points.len(),
            n.curve.stops.0,
            n.curve.stops.1
        )?;
    }
    for n in &c.notes {
        writeln!(out, "note: {n}")?;
    }
    Ok(())
}

/// Writes `<condition>_curve.csv` for every curve and `codim2.csv`.
pub fn write_csv(dir: &Path, c: &Codim, prov: &Provenance) -> Result<()> {
    for n in &c.curves {
        let path = dir.join(format!(
            "{}_curve.csv",
            n.condition.name().replace('-', "_")
        ));
        let header = ["parameter", "V", "period", "amplitude", "residual"];
        write_curve_points(&path, &n.curve, &header, prov)?;
    }
    let path = dir.join("codim2.csv");
    let rows = codim2_points(c)
        .into_iter()
        .map(|(k, p, v, e)| vec![k, p, v, e]);
    csv_with_header(&path, &["kind", "parameter", "V", "error"], rows)?;
    provenance_sidecar(&path, prov)?;
    Ok(())
}

/// The codimension-two points as (kind code, parameter, speed, error): 1 criticality change,
/// 2 cusp, 3 fold-grazing (crossed), 4 fold-grazing (curve end).
fn codim2_points(c: &Codim) -> Vec<(f64, f64, f64, f64)> {
    use hunting_analysis::critical::codim2::FoldPointKind;
    c.criticality_changes
        .iter()
        .map(|ch| (1.0, ch.parameter, ch.speed, ch.error))
        .chain(c.fold_curve_points.iter().map(|p| {
            let k = match p.kind {
                FoldPointKind::Cusp => 2.0,
                FoldPointKind::FoldGrazing => 3.0,
                FoldPointKind::FoldGrazingEnd => 4.0,
            };
            (k, p.parameter, p.speed, p.error)
        }))
        .collect()
}

/// Markers at isolated points: each point followed by a break.
fn isolated(points: impl Iterator<Item = (f64, f64)>) -> Vec<(f64, f64)> {
    points.flat_map(|p| [p, (f64::NAN, f64::NAN)]).collect()
}

/// The figure's curves of this module (speeds above `top` cut).
pub fn plot_curves(c: &Codim, top: f64) -> Vec<Curve> {
    let cut = |v: f64| if v <= top { v } else { f64::NAN };
    let mut curves: Vec<Curve> = c
        .curves
        .iter()
        .enumerate()
        .map(|(k, n)| Curve {
            label: match n.condition {
                Condition::Grazing { .. } => "grazing |x1| = delta (continuation)".into(),
                other => format!("{} (continuation)", other.name().replace('-', " ")),
            },
            points: n
                .curve
                .points
                .iter()
                .map(|q| (q.parameter, cut(q.speed)))
                .collect(),
            colour: Colour::Palette(3 + k),
            dashed: matches!(n.condition, Condition::Grazing { .. }),
            ..Curve::default()
        })
        .collect();
    if !c.criticality_changes.is_empty() {
        curves.push(Curve {
            label: "criticality change of the Hopf point".into(),
            points: isolated(
                c.criticality_changes
                    .iter()
                    .map(|ch| (ch.parameter, ch.speed)),
            ),
            colour: Colour::Palette(0),
            marker: Some(Marker::Ring(6)),
            ..Curve::default()
        });
    }
    if !c.fold_curve_points.is_empty() {
        curves.push(Curve {
            label: "cusp / fold-grazing of the fold curve".into(),
            points: isolated(c.fold_curve_points.iter().map(|p| (p.parameter, p.speed))),
            colour: Colour::Palette(0),
            marker: Some(Marker::Cross(6)),
            ..Curve::default()
        });
    }
    curves
}
