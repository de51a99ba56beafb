//! The Hopf curve `V_L(p)`: pseudo-arclength continuation of the Hopf condition of the trivial
//! solution in the plane of the speed `V` and a second named parameter `p`.
//!
//! `x = 0` is an equilibrium for every `(V, p)`, so the Hopf condition is a single equation on
//! the critical eigenvalue `lambda(V, p)` of `J(0; V, p)` (eqs (11)-(14) linearised; Knudsen
//! et al. 1992, section 5):
//!
//! ```text
//! g(V, p) = Re lambda(V, p) = 0,        Im lambda = omega > 0.
//! ```
//!
//! The eigenvalue is tracked by continuity (the one nearest the previous point's), not taken
//! as the rightmost. Its derivatives come from the eigenvectors, `J v = lambda v`,
//! `J^T w = lambda w`: `d lambda / d q = w^T J_q v / w^T v` for `q = V, p` (`J_q` by a
//! central difference of the analytic Jacobian, relative step `1e-6`, one-sided at the edge
//! of a parameter's admissible range such as `k2 = 0`). In the scaled plane
//! `y = (V / s_V, p / s_p)` (`s_V` the speed of the last point, `s_p` the width of the range)
//! a step is
//!
//! ```text
//! predictor  y_0 = y_a + ds t_a            (t_a: the unit tangent, orthogonal to grad g)
//! corrector  Newton on  g(y) = 0,  t_a . (y - y_0) = 0
//! ```
//!
//! with the step halved on a failed corrector and grown after an easy one. The curve is one
//! continuous object: it may turn in `p` (then `V_L` is not a function of `p` there). A point
//! at a requested parameter value (and the end of the range) is corrected on the line
//! `p = const` from the interpolated curve, so it lies on the curve to the corrector's
//! tolerance. At each point the rest of the spectrum is checked: where another eigenvalue
//! has a non-negative real part the curve is not the stability boundary (`first_loss` false).
//!
//! The corrector stops when `|g|` is below `max(1e-13 |lambda|, 10 N eps |J|_F)` (the
//! eigenvalues' backward error; [`crate::equilibrium::backward_error`]) on the step's
//! hyperplane (to `1e-12`); the speed is then accurate to about `|g| / |dRe lambda/dV|`
//! (Newton converges quadratically, so the last correction was of that size).

use hunting_models::Parametric;
use hunting_ode::System;
use nalgebra::{Complex, DMatrix};
use serde::{Deserialize, Serialize};

use super::{
    CriticalConfig, CriticalError, CriticalInput, HopfCurveFailure, linear_critical_speed,
    with_parameter,
};
use crate::ErrorChain;
use crate::equilibrium::{Eigenvalue, backward_error, jacobian, matrix_eigenvalues};

/// Settings of [`hopf_curve`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurveConfig {
    /// The second parameter.
    pub parameter: String,
    /// Its range `[lo, hi]`; the curve starts at `lo`.
    pub range: (f64, f64),
    /// Initial and largest step (scaled arclength; 1 is the width of the range).
    pub ds: f64,
    /// Smallest step: below it the continuation stops.
    pub ds_min: f64,
    /// Largest number of points.
    pub max_points: usize,
    /// Parameter values where the curve is evaluated exactly (inside the range).
    pub at: Vec<f64>,
    /// The continuation stops where `V_L` exceeds this speed (the Hopf curve can go to
    /// infinite speed at a finite parameter value: beyond it `x = 0` is linearly stable at
    /// every speed).
    pub speed_max: f64,
}

impl CurveConfig {
    /// Defaults for `parameter` over `range`: steps up to 1/200 of the range, at most 10000
    /// points, a speed limit of 1000 m/s.
    pub fn new(parameter: &str, range: (f64, f64)) -> Self {
        Self {
            parameter: parameter.into(),
            range,
            ds: 0.005,
            ds_min: 1e-9,
            max_points: 10_000,
            at: vec![],
            speed_max: 1000.0,
        }
    }
}

/// One point of the Hopf curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// The parameter.
    pub parameter: f64,
    /// `V_L` (m/s).
    pub speed: f64,
    /// `omega` of the critical pair (rad/s).
    pub omega: f64,
    /// `2 pi / omega` (s).
    pub period: f64,
    /// The residual `Re lambda` (1/s).
    pub residual: f64,
    /// `dV_L / dp = -g_p / g_V`.
    pub slope: f64,
    /// `dRe lambda / dV` (the transversality).
    pub transversality: f64,
    /// Whether every other eigenvalue has a negative real part (the curve is the stability
    /// boundary of `x = 0` here).
    pub first_loss: bool,
    /// Newton iterations.
    pub iterations: usize,
}

/// The computed Hopf curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HopfCurve {
    /// The second parameter's name.
    pub parameter: String,
    /// Its range.
    pub range: (f64, f64),
    /// The points in arclength order.
    pub points: Vec<CurvePoint>,
    /// The points at the requested parameter values, in the order they were passed.
    pub at: Vec<CurvePoint>,
    /// Whether the curve reached the end of the range.
    pub complete: bool,
    /// Why the continuation ended.
    pub stop: String,
}

/// The critical eigenvalue and its derivatives at `(V, p)`.
struct Eval {
    lambda: Complex<f64>,
    d_v: Complex<f64>,
    d_p: Complex<f64>,
    tol: f64,
    first_loss: bool,
}

/// The model at `(V, p)` and its Jacobian at `x = 0`.
fn jac_at<S, const N: usize>(
    sys: &S,
    speed: &str,
    param: &str,
    v: f64,
    p: f64,
) -> Result<[[f64; N]; N], CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let m = with_parameter(&with_parameter(sys, speed, v)?, param, p)?;
    Ok(jacobian(&m, &[0.0; N]))
}

fn complex_matrix<const N: usize>(a: &[[f64; N]; N], transpose: bool) -> DMatrix<Complex<f64>> {
    DMatrix::from_fn(N, N, |i, j| {
        Complex::new(if transpose { a[j][i] } else { a[i][j] }, 0.0)
    })
}

/// The null vector of `A - lambda I` (the right singular vector of the smallest singular
/// value).
fn null_vector(a: DMatrix<Complex<f64>>, lambda: Complex<f64>) -> Vec<Complex<f64>> {
    let n = a.nrows();
    let m = a - DMatrix::<Complex<f64>>::identity(n, n) * lambda;
    let svd = m.svd(false, true);
    let Some(vt) = svd.v_t else {
        return vec![Complex::new(0.0, 0.0); n];
    };
    let k = svd.singular_values.imin();
    (0..n).map(|i| vt[(k, i)].conj()).collect()
}

/// `w^T A v` for complex vectors and a real matrix.
fn bilinear<const N: usize>(
    w: &[Complex<f64>],
    a: &[[f64; N]; N],
    v: &[Complex<f64>],
) -> Complex<f64> {
    let mut s = Complex::new(0.0, 0.0);
    for i in 0..N {
        for j in 0..N {
            s += w[i] * v[j] * a[i][j];
        }
    }
    s
}

/// `dJ/dq` at `(V, p)` by a central difference in `q` (`which`: 0 for `V`, 1 for `p`).
fn jac_derivative<S, const N: usize>(
    sys: &S,
    names: (&str, &str),
    (v, p): (f64, f64),
    which: usize,
    scale: f64,
) -> Result<[[f64; N]; N], CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let x = if which == 0 { v } else { p };
    let h = 1e-6 * x.abs().max(scale);
    let jac = |y: f64| {
        let (vv, pp) = if which == 0 { (y, p) } else { (v, y) };
        jac_at::<S, N>(sys, names.0, names.1, vv, pp)
    };
    // Central where the model admits both sides, one-sided at the edge of its range (k2 = 0).
    let (a, xa) = match jac(x + h) {
        Ok(j) => (j, x + h),
        Err(_) => (jac(x)?, x),
    };
    let (b, xb) = match jac(x - h) {
        Ok(j) => (j, x - h),
        Err(_) => (jac(x)?, x),
    };
    if xa == xb {
        return Err(HopfCurveFailure::NoDifferenceStep { value: x, step: h }.into());
    }
    let mut d = [[0.0; N]; N];
    for r in 0..N {
        for c in 0..N {
            d[r][c] = (a[r][c] - b[r][c]) / (xa - xb);
        }
    }
    Ok(d)
}

/// Evaluates the tracked eigenvalue (the one of positive imaginary part nearest `guess`) and
/// its derivatives at `(V, p)`.
fn evaluate<S, const N: usize>(
    sys: &S,
    names: (&str, &str),
    (v, p): (f64, f64),
    guess: Complex<f64>,
    p_scale: f64,
) -> Result<Eval, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let j = jac_at(sys, names.0, names.1, v, p)?;
    let ev = matrix_eigenvalues(&j)?;
    let dist = |e: &Eigenvalue, z: Complex<f64>| (Complex::new(e.re, e.im) - z).norm();
    let k = (0..ev.len())
        .filter(|&i| ev[i].im > 0.0)
        .min_by(|&a, &b| dist(&ev[a], guess).total_cmp(&dist(&ev[b], guess)))
        .ok_or_else(|| {
            CriticalError::from(HopfCurveFailure::NoComplexPair {
                speed: names.0.to_string(),
                v,
                parameter: names.1.to_string(),
                p,
            })
        })?;
    let lambda = Complex::new(ev[k].re, ev[k].im);
    let c = (0..ev.len())
        .filter(|&i| i != k)
        .min_by(|&a, &b| dist(&ev[a], lambda.conj()).total_cmp(&dist(&ev[b], lambda.conj())));
    let first_loss = (0..ev.len())
        .filter(|&i| i != k && Some(i) != c)
        .all(|i| ev[i].re < 0.0);
    let vr = null_vector(complex_matrix(&j, false), lambda);
    let wl = null_vector(complex_matrix(&j, true), lambda);
    let wv: Complex<f64> = wl.iter().zip(&vr).map(|(a, b)| a * b).sum();
    let jv = jac_derivative::<S, N>(sys, names, (v, p), 0, 1.0)?;
    let jp = jac_derivative::<S, N>(sys, names, (v, p), 1, p_scale)?;
    Ok(Eval {
        lambda,
        d_v: bilinear(&wl, &jv, &vr) / wv,
        d_p: bilinear(&wl, &jp, &vr) / wv,
        tol: (1e-13 * lambda.norm()).max(10.0 * backward_error(&j)),
        first_loss,
    })
}

/// The continuation's data at one step: the model and the scales `(s_V, s_p)` (`s_V` the
/// speed of the last point, so that a step changes `V_L` by a bounded fraction of itself).
struct Tracker<'a, S, const N: usize> {
    sys: &'a S,
    names: (&'a str, &'a str),
    scale: (f64, f64),
}

/// A corrected point `(V, p)`.
struct Corrected {
    vp: (f64, f64),
    eval: Eval,
    iterations: usize,
}

impl<S: System<N> + Parametric + Clone, const N: usize> Tracker<'_, S, N> {
    fn scaled(&self, vp: (f64, f64)) -> (f64, f64) {
        (vp.0 / self.scale.0, vp.1 / self.scale.1)
    }

    fn unscaled(&self, y: (f64, f64)) -> (f64, f64) {
        (y.0 * self.scale.0, y.1 * self.scale.1)
    }

    /// Newton on `g = 0`, `n . (y - y0) = 0` from `y0` (scaled coordinates).
    fn correct(
        &self,
        y0: (f64, f64),
        n: (f64, f64),
        mut guess: Complex<f64>,
    ) -> Result<Corrected, CriticalError> {
        let mut y = y0;
        for iterations in 1..=12 {
            let vp = self.unscaled(y);
            let eval = evaluate::<S, N>(self.sys, self.names, vp, guess, self.scale.1)?;
            guess = eval.lambda;
            let g = eval.lambda.re;
            let gy = (eval.d_v.re * self.scale.0, eval.d_p.re * self.scale.1);
            let h = n.0 * (y.0 - y0.0) + n.1 * (y.1 - y0.1);
            let det = gy.0 * n.1 - gy.1 * n.0;
            if !(det.is_finite() && det != 0.0 && g.is_finite()) {
                return Err(HopfCurveFailure::Singular { at: vp, det }.into());
            }
            let d = ((-g * n.1 + h * gy.1) / det, (-h * gy.0 + g * n.0) / det);
            if g.abs() <= eval.tol && h.abs() <= 1e-12 {
                return Ok(Corrected {
                    vp,
                    eval,
                    iterations,
                });
            }
            y = (y.0 + d.0, y.1 + d.1);
        }
        Err(HopfCurveFailure::NoConvergence {
            iterations: 12,
            near: self.unscaled(y0),
        }
        .into())
    }

    /// The unit tangent at `c` in scaled coordinates, oriented along the unscaled direction
    /// `prev`.
    fn tangent(&self, c: &Corrected, prev: (f64, f64)) -> (f64, f64) {
        let gy = (c.eval.d_v.re * self.scale.0, c.eval.d_p.re * self.scale.1);
        let norm = gy.0.hypot(gy.1).max(f64::MIN_POSITIVE);
        let t = (-gy.1 / norm, gy.0 / norm);
        let ps = self.scaled(prev);
        if t.0 * ps.0 + t.1 * ps.1 < 0.0 {
            (-t.0, -t.1)
        } else {
            t
        }
    }

    fn point(&self, c: &Corrected) -> CurvePoint {
        let (speed, parameter) = c.vp;
        let e = &c.eval;
        CurvePoint {
            parameter,
            speed,
            omega: e.lambda.im,
            period: 2.0 * std::f64::consts::PI / e.lambda.im,
            residual: e.lambda.re,
            slope: -e.d_p.re / e.d_v.re,
            transversality: e.d_v.re,
            first_loss: e.first_loss,
            iterations: c.iterations,
        }
    }

    /// The point of the curve at `p = target`, corrected on that line from the chord
    /// between `a` and `b`.
    fn at_parameter(
        &self,
        a: &Corrected,
        b: &Corrected,
        target: f64,
    ) -> Result<Corrected, CriticalError> {
        let f = (target - a.vp.1) / (b.vp.1 - a.vp.1);
        let v = a.vp.0 + f * (b.vp.0 - a.vp.0);
        self.correct(self.scaled((v, target)), (0.0, 1.0), a.eval.lambda)
    }
}

fn validate(c: &CurveConfig) -> Result<(), CriticalError> {
    let (lo, hi) = c.range;
    let ranges_ok = lo.is_finite() && hi.is_finite() && lo < hi;
    let steps_ok = c.ds > 0.0 && c.ds_min > 0.0 && c.ds_min <= c.ds;
    if !ranges_ok
        || !steps_ok
        || c.max_points < 2
        || !(c.speed_max > 0.0)
        || c.at.iter().any(|a| !(*a >= lo && *a <= hi))
    {
        return Err(CriticalInput::HopfCurve {
            lo,
            hi,
            ds_min: c.ds_min,
            ds: c.ds,
            max_points: c.max_points,
            at: c.at.clone(),
        }
        .into());
    }
    Ok(())
}

/// Continues the Hopf curve of `x = 0` in `(V, config.parameter)` from the Hopf point at the
/// lower end of the range (searched in `speed.search`) to the upper end (see the module
/// docs).
///
/// # Errors
/// Bad settings, an unknown parameter, a range start where the model is invalid, no Hopf
/// point at the start. A continuation that stops inside the range is not an error: the curve
/// computed so far is returned with `complete = false` and the reason in `stop`.
pub fn hopf_curve<S, const N: usize>(
    sys: &S,
    speed: &CriticalConfig,
    config: &CurveConfig,
) -> Result<HopfCurve, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    validate(config)?;
    let (lo, hi) = config.range;
    let start_model = with_parameter(sys, &config.parameter, lo)?;
    let h = linear_critical_speed(&start_model, speed)?;
    let names = (speed.speed.as_str(), config.parameter.as_str());
    let tracker = |v: f64| Tracker::<S, N> {
        sys,
        names,
        scale: (v.abs().max(f64::MIN_POSITIVE), hi - lo),
    };
    let tr = tracker(h.value);
    let guess = Complex::new(0.0, h.omega);
    let first = tr.correct(tr.scaled((h.value, lo)), (0.0, 1.0), guess)?;
    let mut curve = HopfCurve {
        parameter: config.parameter.clone(),
        range: config.range,
        points: vec![tr.point(&first)],
        at: vec![],
        complete: false,
        stop: "maximum number of points".into(),
    };
    let mut at: Vec<Option<CurvePoint>> = config
        .at
        .iter()
        .map(|a| (*a == lo).then(|| tr.point(&first)))
        .collect();
    // The direction of the last step, unscaled; the first step goes to growing p.
    let mut dir = (0.0, 1.0);
    let mut last = first;
    let mut ds = config.ds;
    while curve.points.len() < config.max_points {
        let tr = tracker(last.vp.0);
        let t = tr.tangent(&last, dir);
        let y = tr.scaled(last.vp);
        let next = match tr.correct((y.0 + ds * t.0, y.1 + ds * t.1), t, last.eval.lambda) {
            Ok(c) => c,
            Err(e) => {
                ds /= 2.0;
                if ds < config.ds_min {
                    curve.stop = format!(
                        "stopped at {} = {:.6e} (step below {:.1e}): {}",
                        config.parameter,
                        last.vp.1,
                        config.ds_min,
                        ErrorChain(&e)
                    );
                    break;
                }
                continue;
            }
        };
        let (pa, pb) = (last.vp.1, next.vp.1);
        for (k, a) in config.at.iter().enumerate() {
            if at[k].is_none() && (pa - a) * (pb - a) <= 0.0 && pa != pb {
                at[k] = Some(tr.point(&tr.at_parameter(&last, &next, *a)?));
            }
        }
        if next.vp.0 > config.speed_max {
            curve.stop = format!(
                "V_L exceeds {} m/s between {} = {pa:.9e} and {pb:.9e} (V_L = {:.6e} there, dV_L/d{} = {:.3e}): the Hopf curve goes to infinite speed; beyond, x = 0 is linearly stable at every speed below the limit",
                config.speed_max,
                config.parameter,
                next.vp.0,
                config.parameter,
                tr.point(&next).slope
            );
            break;
        }
        if pb > hi || pb < lo {
            let end = if pb > hi { hi } else { lo };
            let c = tr.at_parameter(&last, &next, end)?;
            curve.points.push(tr.point(&c));
            curve.complete = end == hi;
            curve.stop = if curve.complete {
                "reached the end of the range".into()
            } else {
                "turned back and left the range at its lower end".into()
            };
            break;
        }
        if next.iterations <= 3 {
            ds = (ds * 1.5).min(config.ds);
        }
        dir = (next.vp.0 - last.vp.0, next.vp.1 - last.vp.1);
        curve.points.push(tr.point(&next));
        last = next;
    }
    curve.at = at.into_iter().flatten().collect();
    Ok(curve)
}
