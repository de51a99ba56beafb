//! Codimension-two points of the two-parameter curves: where the criticality of the Hopf point
//! changes (the analogue of a generalised Hopf / Bautin point), and the cusps and the
//! fold-grazing points of the fold-of-cycles curve ([`super::fold_curve`]).
//!
//! ## Criticality change of the Hopf point
//! The wheelset's field is only `C^1` at `x = 0` (the `|w| w` terms of the creep law, eqs
//! (5)-(8) of Knudsen, Feldberg & True 1992), so the averaged amplitude equation of the Hopf
//! normal form starts with a term `|a| a`, not `a^3`, and the branch of periodic orbits of
//! amplitude `a` leaves the Hopf point linearly in `a`:
//!
//! ```text
//! V(a) = V_L + sgn(dRe lambda / dV) sigma a + O(a^2),
//! ```
//!
//! `sigma > 0` when the orbits lie on the side where `x = 0` is unstable (supercritical),
//! `sigma < 0` on the stable side (subcritical). `sigma` plays the part of (minus) the first
//! Lyapunov coefficient, and its zero on the Hopf curve is the point where the criticality
//! changes: a fold curve of small orbits is born there. It is computed from the first orbit
//! of the branch ([`crate::bifurcation::hopf_start`]) at a small amplitude `a`,
//! `sigma(a) = (V(a) - V_L) sgn(dRe/dV) / a`, and its zero in the second parameter `p` is
//! located by bisection on the sign. The finite amplitude moves the zero by `O(a)`:
//! [`locate_criticality_change`] locates it at `a` and at `a / 2`, reports the Richardson
//! extrapolation `2 p(a/2) - p(a)` and the difference `|p(a/2) - p(a)|` as the error
//! estimate (besides the bisection bracket).
//!
//! ## Points of the fold curve
//! Along the fold curve `(V_fold(s), p(s))` the fold condition makes `dV/ds` proportional to
//! `dp/ds` (the tangent's component in `(V, p)` lies in the kernel of the left null vector
//! `psi^T (F_V, F_p)`), so a turning point of the curve in `p` is a **cusp** of the fold
//! curve in the `(p, V)` plane: two folds meet and vanish. [`fold_curve_points`] finds the
//! sign changes of `dp` between curve points and places the cusp at the vertex of the
//! parabola `p(s)` through the three points around it. A **fold-grazing point** is where the
//! fold orbit's amplitude reaches the flange clearance: the sign change of
//! `max x1 - delta` along the curve, by linear interpolation, or, where the curve ends on the
//! grazing without crossing it (the fold condition is only Hölder continuous there), its end
//! with the distance `max x1 - delta` as the residual.

use hunting_models::Parametric;
use hunting_ode::System;
use serde::{Deserialize, Serialize};

use super::fold_curve::FoldCurve;
use super::{CriticalConfig, CriticalError, CriticalInput, linear_critical_speed, with_parameter};
use crate::bifurcation::hopf_start;

/// `sigma(a)` at one parameter value (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HopfCoefficient {
    /// The second parameter.
    pub parameter: f64,
    /// `V_L` there (m/s).
    pub speed: f64,
    /// The amplitude of the first orbit (max of the amplitude component).
    pub amplitude: f64,
    /// The speed of the first orbit (m/s).
    pub orbit_speed: f64,
    /// `sigma = (V(a) - V_L) sgn(dRe/dV) / a` (m/s per m; > 0: supercritical).
    pub sigma: f64,
}

/// `sigma(a)` of the Hopf point of `sys` with `parameter = p`, the first orbit at the
/// amplitude `amplitude` (see the module docs).
///
/// # Errors
/// A value the model refuses, no Hopf point in `config.search`, a branch that cannot start.
pub fn hopf_coefficient<S, const N: usize, const D: usize>(
    sys: &S,
    symmetry: Option<[[f64; N]; N]>,
    config: &CriticalConfig,
    parameter: &str,
    p: f64,
    amplitude: f64,
) -> Result<HopfCoefficient, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let m = with_parameter(sys, parameter, p)?;
    let h = linear_critical_speed(&m, config)?;
    let d = &config.diagram;
    let (start, _) = hopf_start::<S, N, D>(
        &m,
        &[0.0; N],
        &h,
        amplitude,
        d.amp,
        d.segments,
        symmetry,
        d.integration,
        d.continuation,
    )
    .map_err(|source| CriticalError::BranchStart {
        speed: h.value,
        source,
    })?;
    let a = start
        .first
        .info
        .profile
        .max
        .get(d.amp)
        .copied()
        .unwrap_or(amplitude);
    let v = start.first.p;
    Ok(HopfCoefficient {
        parameter: p,
        speed: h.value,
        amplitude: a,
        orbit_speed: v,
        sigma: (v - h.value) * h.transversality.signum() / a,
    })
}

/// A located change of the criticality of the Hopf point along the Hopf curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CriticalityChange {
    /// The second parameter's name.
    pub name: String,
    /// The extrapolated location `2 p(a/2) - p(a)`.
    pub parameter: f64,
    /// `V_L` there (m/s).
    pub speed: f64,
    /// The error estimate of `parameter`: the largest of the bisection bracket,
    /// `|p(a/2) - p(a)|` and the resolution of `sigma` (twice the Hopf tolerance over `a / 2`)
    /// over the secant slope `d sigma / dp` of the initial bracket.
    pub error: f64,
    /// The zero at the amplitude `a` and at `a / 2`.
    pub at_amplitudes: [(f64, f64); 2],
    /// The defining residual: `sigma` at the bracket ends of the `a / 2` bisection.
    pub residual: (HopfCoefficient, HopfCoefficient),
    /// Supercritical below (`true`) or above the point in `p`.
    pub supercritical_below: bool,
}

/// The zero of `sigma(a)` in `[lo, hi]` by bisection to `tol` (both ends evaluated);
/// returns the final bracket and the secant slope `d sigma / dp` over `[lo, hi]`.
fn bisect_sigma<S, const N: usize, const D: usize>(
    sys: &S,
    symmetry: Option<[[f64; N]; N]>,
    config: &CriticalConfig,
    name: &str,
    (lo, hi): (f64, f64),
    tol: f64,
    amplitude: f64,
) -> Result<((HopfCoefficient, HopfCoefficient), f64), CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let at = |p| hopf_coefficient::<S, N, D>(sys, symmetry, config, name, p, amplitude);
    let (mut a, mut b) = (at(lo)?, at(hi)?);
    if a.sigma * b.sigma > 0.0 {
        return Err(CriticalInput::NoSignChange {
            what: "sigma (the criticality of the Hopf point)",
            lo,
            hi,
            values: (a.sigma, b.sigma),
        }
        .into());
    }
    let slope = (b.sigma - a.sigma) / (hi - lo);
    while (b.parameter - a.parameter).abs() > tol {
        let m = at(0.5 * (a.parameter + b.parameter))?;
        if m.sigma * a.sigma > 0.0 {
            a = m;
        } else {
            b = m;
        }
    }
    Ok(((a, b), slope))
}

/// Locates the change of criticality of the Hopf point (zero of `sigma`) for the second
/// parameter `name` in `[lo, hi]` to `tol` (see the module docs). `config.diagram` gives the
/// first orbit's amplitude `a` and the shooting settings.
///
/// # Errors
/// No sign change of `sigma` in the bracket, or an error of [`hopf_coefficient`].
pub fn locate_criticality_change<S, const N: usize, const D: usize>(
    sys: &S,
    symmetry: Option<[[f64; N]; N]>,
    config: &CriticalConfig,
    name: &str,
    bracket: (f64, f64),
    tol: f64,
) -> Result<CriticalityChange, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let a = config.diagram.hopf_amplitude;
    let (full, _) = bisect_sigma::<S, N, D>(sys, symmetry, config, name, bracket, tol, a)?;
    let (half, slope) =
        bisect_sigma::<S, N, D>(sys, symmetry, config, name, bracket, tol, 0.5 * a)?;
    // sigma carries the error of V_L (the bisection's tolerance) and of the orbit's speed
    // (about the same) over the amplitude: its zero moves by that over the slope.
    let noise = 2.0 * config.hopf_tol / (0.5 * a) / slope.abs();
    let zero = |(l, r): &(HopfCoefficient, HopfCoefficient)| {
        let f = l.sigma / (l.sigma - r.sigma);
        let p = l.parameter + f * (r.parameter - l.parameter);
        (p, l.speed + f * (r.speed - l.speed))
    };
    let (p1, v1) = zero(&full);
    let (p2, v2) = zero(&half);
    let low = if half.0.parameter < half.1.parameter {
        half.0
    } else {
        half.1
    };
    Ok(CriticalityChange {
        name: name.to_string(),
        parameter: 2.0 * p2 - p1,
        speed: 2.0 * v2 - v1,
        error: (p2 - p1).abs().max(tol).max(noise),
        at_amplitudes: [(p1, v1), (p2, v2)],
        residual: half,
        supercritical_below: low.sigma > 0.0,
    })
}

/// The kind of a codimension-two point of the fold curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FoldPointKind {
    /// A turning point of the fold curve in the second parameter (two folds meet).
    Cusp,
    /// The fold orbit's amplitude crosses the flange clearance.
    FoldGrazing,
    /// The curve ends where the fold orbit's amplitude reaches the clearance (not crossed).
    FoldGrazingEnd,
}

/// A codimension-two point of the fold curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldCurvePoint {
    /// The kind.
    pub kind: FoldPointKind,
    /// The second parameter.
    pub parameter: f64,
    /// The speed (m/s).
    pub speed: f64,
    /// The defining residual: `dp` of the parabola's vertex (cusp, 0 by construction, given
    /// as the fold test there), or `max x1 - delta` (fold-grazing).
    pub residual: f64,
    /// Error estimate in `p`: the distance to the curve points around it; at a curve's end
    /// on the grazing, also `|max x1 - delta|` over the last slope `d(max x1)/dp`.
    pub error: f64,
}

/// The vertex of the parabola through `(s, p)` at `s = -1, 0, 1`, as an offset in `s`.
fn vertex(p: [f64; 3]) -> f64 {
    let c2 = 0.5 * (p[0] + p[2]) - p[1];
    let c1 = 0.5 * (p[2] - p[0]);
    if c2 == 0.0 { 0.0 } else { -c1 / (2.0 * c2) }
}

/// The cusps and fold-grazing points of `curve` (see the module docs); `level` is the flange
/// clearance `delta`, `end_tol` the largest `|max x1 - delta|` at an end of the curve that
/// counts as the curve ending on the grazing.
pub fn fold_curve_points(curve: &FoldCurve, level: f64, end_tol: f64) -> Vec<FoldCurvePoint> {
    let q = &curve.points;
    let mut out = Vec::new();
    for i in 1..q.len().saturating_sub(1) {
        let (d0, d1) = (
            q[i].parameter - q[i - 1].parameter,
            q[i + 1].parameter - q[i].parameter,
        );
        if d0 * d1 < 0.0 {
            let s =
                vertex([q[i - 1].parameter, q[i].parameter, q[i + 1].parameter]).clamp(-1.0, 1.0);
            let j = if s < 0.0 { i - 1 } else { i + 1 };
            let f = s.abs();
            out.push(FoldCurvePoint {
                kind: FoldPointKind::Cusp,
                parameter: q[i].parameter + f * (q[j].parameter - q[i].parameter),
                speed: q[i].speed + f * (q[j].speed - q[i].speed),
                residual: q[i].fold_test,
                error: d0.abs().max(d1.abs()),
            });
        }
    }
    for w in q.windows(2) {
        let (a, b) = (w[0].amplitude - level, w[1].amplitude - level);
        if a * b < 0.0 {
            let f = a / (a - b);
            out.push(FoldCurvePoint {
                kind: FoldPointKind::FoldGrazing,
                parameter: w[0].parameter + f * (w[1].parameter - w[0].parameter),
                speed: w[0].speed + f * (w[1].speed - w[0].speed),
                residual: a.abs().min(b.abs()),
                error: (w[1].parameter - w[0].parameter).abs(),
            });
        }
    }
    let grazing_found = out.iter().any(|p| p.kind == FoldPointKind::FoldGrazing);
    for (end, next) in [(q.first(), q.get(1)), (q.last(), q.iter().rev().nth(1))] {
        if let (Some(e), Some(n), false) = (end, next, grazing_found)
            && (e.amplitude - level).abs() <= end_tol
        {
            // The distance to the grazing at the curve's last slope of the amplitude.
            let dp = e.parameter - n.parameter;
            let slope = (e.amplitude - n.amplitude) / dp;
            let reach = ((e.amplitude - level) / slope).abs();
            out.push(FoldCurvePoint {
                kind: FoldPointKind::FoldGrazingEnd,
                parameter: e.parameter,
                speed: e.speed,
                residual: e.amplitude - level,
                error: if reach.is_finite() {
                    reach.max(dp.abs())
                } else {
                    dp.abs()
                },
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::critical::fold_curve::FoldPoint;

    fn point(parameter: f64, speed: f64, amplitude: f64) -> FoldPoint {
        FoldPoint {
            parameter,
            speed,
            period: 1.0,
            amplitude,
            x0: vec![],
            fold_test: 1e-12,
        }
    }

    /// A fold curve `p = 1 - (s - 0.3)^2`, `V = 20 + s`, amplitude `8 + s` mm: a cusp at
    /// `s = 0.3` (p = 1, V = 20.3) and the amplitude through 9 mm at `s = 1` (p = 0.51).
    #[test]
    fn cusp_and_fold_grazing_of_a_sampled_curve() {
        let pts = (0..=12)
            .map(|k| {
                let s = -0.6 + 0.15 * f64::from(k);
                point(1.0 - (s - 0.3) * (s - 0.3), 20.0 + s, 8e-3 + 1e-3 * s)
            })
            .collect();
        let curve = FoldCurve {
            parameter: "p".into(),
            points: pts,
            stops: (String::new(), String::new()),
        };
        let found = fold_curve_points(&curve, 9e-3, 1e-6);
        let cusp: Vec<_> = found
            .iter()
            .filter(|p| p.kind == FoldPointKind::Cusp)
            .collect();
        assert_eq!(cusp.len(), 1, "{found:?}");
        // The parabola through three points of a parabola is exact.
        assert!((cusp[0].parameter - 1.0).abs() < 1e-12, "{cusp:?}");
        assert!((cusp[0].speed - 20.3).abs() < 1e-12, "{cusp:?}");
        let graze: Vec<_> = found
            .iter()
            .filter(|p| p.kind == FoldPointKind::FoldGrazing)
            .collect();
        assert_eq!(graze.len(), 1, "{found:?}");
        assert!((graze[0].speed - 21.0).abs() < 1e-9, "{graze:?}");
        assert!((graze[0].parameter - 0.51).abs() < 0.01, "{graze:?}");
        assert!(
            !found
                .iter()
                .any(|p| p.kind == FoldPointKind::FoldGrazingEnd)
        );
    }

    /// A curve that ends 1e-7 short of the clearance: a fold-grazing end, its error the
    /// distance to the grazing at the last slope.
    #[test]
    fn a_curve_ending_on_the_grazing() {
        let pts = (0..5)
            .map(|k| point(f64::from(k), 20.0, 9e-3 - 1e-7 * f64::from(5 - k)))
            .collect();
        let curve = FoldCurve {
            parameter: "p".into(),
            points: pts,
            stops: (String::new(), String::new()),
        };
        let found = fold_curve_points(&curve, 9e-3, 2e-7);
        assert_eq!(found.len(), 1, "{found:?}");
        assert_eq!(found[0].kind, FoldPointKind::FoldGrazingEnd);
        assert_eq!(found[0].parameter, 4.0);
        assert!((found[0].residual + 1e-7).abs() < 1e-15);
        assert!((found[0].error - 1.0).abs() < 1e-6, "{found:?}");
    }
}
