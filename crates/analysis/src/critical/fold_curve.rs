//! The fold-of-cycles curve `V_fold(p)`: continuation of a fold (turning point) of periodic
//! orbits in the plane of the speed `V` and a second parameter `p`, with the exact nonsmooth
//! model, by a minimally augmented system (Govaerts, *Numerical methods for bifurcations of
//! dynamical equilibria*, 2000, ch. 4; for periodic orbits as in MatCont's limit point of
//! cycles).
//!
//! ## Equations
//! The unknowns are the state `x_0` on the section, the period `T` and the speed `V`; `p` is
//! the continuation parameter. With `G(x) = S phi_{T/2}(x)` for a symmetric orbit
//! (`x(t + T/2) = S x(t)`, the wheelset's `S x = -x`) or `phi_T(x)` for a general one:
//!
//! ```text
//! F(x_0, T; V, p) = ( (G(x_0) - x_0) / s ,  n . (x_0 - c) / s ) = 0      (N + 1 equations)
//! g(x_0, T; V, p) = 0,   [ F_u  b ; c_b^T  0 ] [ w ; g ] = [ 0 ; 1 ]       (the fold condition)
//! ```
//!
//! `F_u` (with respect to `u = (x_0, T)`) comes from the variational equations; `g` vanishes
//! exactly where `F_u` is singular, which on a branch `F = 0` followed in `V` is a turning
//! point (a Floquet multiplier `+1` of `G`). The bordering vectors `b`, `c_b` are the left and
//! right singular vectors of `F_u` for its smallest singular value at the last accepted point
//! (so the bordered matrix stays regular), and the phase condition moves to the last point,
//! as in [`crate::periodic`]. The derivatives of `(F, g)` with respect to `(x_0, T, V, p)` are
//! forward differences (relative step `1e-7` of each unknown's scale). The curve is followed
//! with the pseudo-arclength engine of [`crate::continuation`] in both directions from a fold
//! located on a branch (e.g. `V_NL` of [`super::critical_speeds`]).
//!
//! ## Other conditions ([`Condition`], [`condition_curve`])
//! The same system with another scalar condition `g` follows the other codimension-one
//! points of a periodic branch in `(V, p)`. With `M = G_x` the map's Jacobian on the section
//! (the half-period map `S phi_{T/2}` of a symmetric orbit):
//! - **symmetry breaking** (pitchfork of a symmetric orbit, a multiplier `+1` of the full
//!   orbit that breaks `x(t + T/2) = S x(t)`): `M` has the multiplier `-1`; `g` from the
//!   bordered `[M + I, b; c_b^T, 0]`;
//! - **period doubling** (a multiplier `-1` of the full orbit): `M^2 + I` singular for a
//!   symmetric orbit (`M` has `+- i`), `M + I` for a general one; bordered likewise;
//! - **grazing**: `g = (max x_amp - level) / level`, the orbit touching `|x1| = delta`
//!   (`level = delta`), the maximum from a dense integration of the orbit.
//!
//! The bordering vectors are again the singular vectors of the test matrix's smallest
//! singular value at the last point. (Row scaling by the state's scales does not change where
//! the matrices are singular.)
//!
//! A fold that sits on a grazing contact (the branch turning where its orbit touches the
//! flange) has a derivative that is only Hölder continuous there; Newton then fails and the
//! curve ends with the reason.

use hunting_models::Parametric;
use hunting_ode::System;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::{CriticalError, CriticalInput, with_parameter};
use crate::AnalysisError;
use crate::NewtonFailure;
use crate::continuation::{Analysed, Continuation, ContinuationProblem, Linearisation, Settings};
use crate::periodic::{Integration, flow_variational, options_for, profile};

/// One point of the fold curve.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldPoint {
    /// The second parameter.
    pub parameter: f64,
    /// The speed of the fold (m/s).
    pub speed: f64,
    /// The period of the orbit (s).
    pub period: f64,
    /// Maximum of the amplitude component on the orbit.
    pub amplitude: f64,
    /// The state on the section.
    pub x0: Vec<f64>,
    /// The residual of the condition continued (the fold test for a fold curve).
    pub fold_test: f64,
}

/// The computed fold curve: the part towards lower `p`, reversed, then the part towards
/// higher `p`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FoldCurve {
    /// The second parameter's name.
    pub parameter: String,
    /// The points in order of the curve.
    pub points: Vec<FoldPoint>,
    /// Why each direction ended (towards lower, towards higher `p`).
    pub stops: (String, String),
}

/// The scalar condition continued in `(V, p)` with the periodic orbit (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Condition {
    /// Fold of periodic orbits (turning point, a multiplier `+1` of the map).
    Fold,
    /// Symmetry-breaking pitchfork of a symmetric orbit (`-1` of the half-period map).
    SymmetryBreaking,
    /// Period doubling (`-1` of the full orbit).
    PeriodDoubling,
    /// The orbit's maximum of the amplitude component at `level` (grazing).
    Grazing {
        /// The switching surface, e.g. the flange clearance `delta`.
        level: f64,
    },
}

impl Condition {
    /// The condition's name.
    pub fn name(self) -> &'static str {
        match self {
            Condition::Fold => "fold",
            Condition::SymmetryBreaking => "symmetry-breaking",
            Condition::PeriodDoubling => "period-doubling",
            Condition::Grazing { .. } => "grazing",
        }
    }

    /// The size of the bordered test matrix (`None`: no bordered matrix).
    fn border(self, n: usize) -> Option<usize> {
        match self {
            Condition::Fold => Some(n + 1),
            Condition::SymmetryBreaking | Condition::PeriodDoubling => Some(n),
            Condition::Grazing { .. } => None,
        }
    }
}

/// The fold problem, or that of another [`Condition`] (see the module docs).
#[derive(Debug, Clone)]
struct FoldProblem<S, const N: usize, const D: usize> {
    cond: Condition,
    sys: S,
    speed: String,
    param: String,
    sym: Option<[[f64; N]; N]>,
    integration: Integration,
    amp: usize,
    p: f64,
    c: [f64; N],
    n: [f64; N],
    scale: [f64; N],
    t_scale: f64,
    b: DVector<f64>,
    cb: DVector<f64>,
}

fn analysis(e: CriticalError) -> AnalysisError {
    match e {
        CriticalError::Analysis(a) => a,
        CriticalError::Parameter { source, .. } => AnalysisError::Param(source),
        _ => AnalysisError::Internal {
            what: "a critical-speed error inside the fold system",
        },
    }
}

/// The left and right singular vectors of the smallest singular value.
fn null_vectors(a: &DMatrix<f64>) -> (DVector<f64>, DVector<f64>) {
    let n = a.nrows();
    let svd = a.clone().svd(true, true);
    let k = svd.singular_values.imin();
    let u = svd
        .u
        .map_or(DVector::from_element(n, 1.0), |u| u.column(k).into_owned());
    let v = svd.v_t.map_or(DVector::from_element(n, 1.0), |v| {
        v.row(k).transpose().into_owned()
    });
    (u, v)
}

impl<S: System<N> + Parametric + Clone, const N: usize, const D: usize> FoldProblem<S, N, D> {
    fn model(&self, v: f64, p: f64) -> Result<S, AnalysisError> {
        with_parameter(&self.sys, &self.speed, v)
            .and_then(|m| with_parameter(&m, &self.param, p))
            .map_err(analysis)
    }

    /// `F` and `F_u` at `(x_0, T; V, p)`.
    fn shoot(&self, z: &[f64], p: f64) -> Result<(DVector<f64>, DMatrix<f64>), AnalysisError> {
        let m = self.model(z[N + 1], p)?;
        let mut x0 = [0.0; N];
        x0.copy_from_slice(&z[..N]);
        let period = z[N];
        if !(period.is_finite() && period > 0.0) {
            return Err(AnalysisError::Newton(NewtonFailure::Period { period }));
        }
        let half = if self.sym.is_some() { 0.5 } else { 1.0 };
        let size = self.scale.iter().fold(f64::INFINITY, |a, b| a.min(*b));
        let opts = options_for(&self.integration, size);
        let (mut y, mut a) =
            flow_variational::<S, N, D>(&m, &x0, half * period, opts, self.integration.method)?;
        let mut fy = [0.0; N];
        m.rhs(0.0, &y, &mut fy);
        if let Some(s) = &self.sym {
            let ap = a;
            let (yp, fp) = (y, fy);
            for i in 0..N {
                y[i] = (0..N).map(|k| s[i][k] * yp[k]).sum();
                fy[i] = (0..N).map(|k| s[i][k] * fp[k]).sum();
                for j in 0..N {
                    a[i][j] = (0..N).map(|k| s[i][k] * ap[k][j]).sum();
                }
            }
        }
        let mut r = DVector::zeros(N + 1);
        let mut fu = DMatrix::zeros(N + 1, N + 1);
        for k in 0..N {
            r[k] = (y[k] - x0[k]) / self.scale[k];
            r[N] += self.n[k] * (x0[k] - self.c[k]) / self.scale[k];
            for l in 0..N {
                fu[(k, l)] = (a[k][l] - if k == l { 1.0 } else { 0.0 }) / self.scale[k];
            }
            fu[(k, N)] = half * fy[k] / self.scale[k];
            fu[(N, k)] = self.n[k] / self.scale[k];
        }
        Ok((r, fu))
    }

    /// The matrix that is singular on the condition (`None`: grazing), from `F_u`.
    fn test_matrix(&self, fu: &DMatrix<f64>) -> Option<DMatrix<f64>> {
        // M + I with rows scaled by 1 / scale: F_u's state block plus 2 / scale on the diagonal.
        let plus = || {
            let mut a = fu.view((0, 0), (N, N)).into_owned();
            for k in 0..N {
                a[(k, k)] += 2.0 / self.scale[k];
            }
            a
        };
        match self.cond {
            Condition::Fold => Some(fu.clone()),
            Condition::SymmetryBreaking => Some(plus()),
            Condition::PeriodDoubling if self.sym.is_none() => Some(plus()),
            Condition::PeriodDoubling => {
                let mut m = fu.view((0, 0), (N, N)).into_owned();
                for k in 0..N {
                    for l in 0..N {
                        m[(k, l)] *= self.scale[k];
                    }
                    m[(k, k)] += 1.0;
                }
                let mut a = &m * &m;
                for k in 0..N {
                    a[(k, k)] += 1.0;
                    for l in 0..N {
                        a[(k, l)] /= self.scale[k];
                    }
                }
                Some(a)
            }
            Condition::Grazing { .. } => None,
        }
    }

    /// The condition's test `g` at `(z, p)` with `F_u` there.
    fn condition_test(&self, z: &[f64], fu: &DMatrix<f64>, p: f64) -> Result<f64, AnalysisError> {
        match (self.cond, self.test_matrix(fu)) {
            (Condition::Grazing { level }, _) => {
                let m = self.model(z[N + 1], p)?;
                let mut x0 = [0.0; N];
                x0.copy_from_slice(&z[..N]);
                let size = self.scale.iter().fold(f64::INFINITY, |a, b| a.min(*b));
                let opts = options_for(&self.integration, size);
                let prof = profile(&m, &x0, z[N], self.amp, opts, self.integration.method)?;
                let top = prof.max.get(self.amp).copied().unwrap_or(f64::NAN);
                Ok((top - level) / level)
            }
            (_, Some(a)) => self.bordered_test(&a, p),
            (_, None) => Err(AnalysisError::Internal {
                what: "a bordered condition without its matrix",
            }),
        }
    }

    /// `g` of the bordered system `[A b; c_b^T 0] [w; g] = [0; 1]` at the parameter `p`.
    fn bordered_test(&self, fu: &DMatrix<f64>, p: f64) -> Result<f64, AnalysisError> {
        let n = fu.nrows();
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(fu);
        for i in 0..n {
            m[(i, n)] = self.b[i];
            m[(n, i)] = self.cb[i];
        }
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = 1.0;
        m.lu()
            .solve(&rhs)
            .map(|x| x[n])
            .ok_or(AnalysisError::Newton(NewtonFailure::SingularJacobian {
                iteration: 0,
                p,
            }))
    }

    fn full(&self, z: &[f64], p: f64, r: &mut [f64]) -> Result<DMatrix<f64>, AnalysisError> {
        let (f, fu) = self.shoot(z, p)?;
        r[..N + 1].copy_from_slice(f.as_slice());
        r[N + 1] = self.condition_test(z, &fu, p)?;
        Ok(fu)
    }

    fn scales(&self, z: &[f64], p: f64) -> Vec<f64> {
        let mut w: Vec<f64> = self.scale.to_vec();
        w.push(self.t_scale);
        w.push(z[N + 1].abs().max(1.0));
        w.push(p.abs().max(self.p.abs()).max(1.0));
        w
    }

    fn set_section(&mut self, x: &[f64; N], v: f64, p: f64) {
        if let Ok(m) = self.model(v, p) {
            let mut f = [0.0; N];
            m.rhs(0.0, x, &mut f);
            let norm = (0..N)
                .map(|k| (f[k] / self.scale[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            if norm > 0.0 {
                for k in 0..N {
                    self.n[k] = f[k] / self.scale[k] / norm;
                }
            }
        }
        self.c = *x;
    }
}

impl<S: System<N> + Parametric + Clone, const N: usize, const D: usize> ContinuationProblem
    for FoldProblem<S, N, D>
{
    type Info = FoldPoint;
    /// The fold system watches no test functions.
    type Test = std::convert::Infallible;

    fn test(&self, _index: usize) -> Self::Test {
        unreachable!("the fold system returns no test-function values")
    }

    fn dim(&self) -> usize {
        N + 2
    }

    fn residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError> {
        self.full(u, p, r).map(|_| ())
    }

    fn jacobian(&mut self, u: &[f64], p: f64, out: Linearisation<'_>) -> Result<(), AnalysisError> {
        let Linearisation { r, fu, fp } = out;
        self.full(u, p, r)?;
        let w = self.scales(u, p);
        let mut rh = vec![0.0; N + 2];
        for j in 0..N + 3 {
            let h = 1e-7 * w[j];
            let mut z = u.to_vec();
            let mut q = p;
            if j < N + 2 {
                z[j] += h;
            } else {
                q += h;
            }
            self.full(&z, q, &mut rh)?;
            for i in 0..N + 2 {
                let d = (rh[i] - r[i]) / h;
                if j < N + 2 {
                    fu[(i, j)] = d;
                } else {
                    fp[i] = d;
                }
            }
        }
        Ok(())
    }

    fn analyse(&mut self, u: &[f64], p: f64) -> Result<Analysed<FoldPoint>, AnalysisError> {
        let mut r = vec![0.0; N + 2];
        self.full(u, p, &mut r)?;
        let m = self.model(u[N + 1], p)?;
        let mut x0 = [0.0; N];
        x0.copy_from_slice(&u[..N]);
        let size = self.scale.iter().fold(f64::INFINITY, |a, b| a.min(*b));
        let opts = options_for(&self.integration, size);
        let prof = profile(&m, &x0, u[N], self.amp, opts, self.integration.method)?;
        Ok(Analysed {
            info: FoldPoint {
                parameter: p,
                speed: u[N + 1],
                period: u[N],
                amplitude: prof.max.get(self.amp).copied().unwrap_or(f64::NAN),
                x0: x0.to_vec(),
                fold_test: r[N + 1],
            },
            tests: vec![],
            residual: r.iter().fold(0.0f64, |a, b| a.max(b.abs())),
        })
    }

    fn weights(&self, u: &[f64], p: f64, w: &mut [f64]) {
        w.copy_from_slice(&self.scales(u, p)[..N + 2]);
    }

    fn accept(&mut self, u: &[f64], p: f64) {
        let mut x0 = [0.0; N];
        x0.copy_from_slice(&u[..N]);
        self.set_section(&x0, u[N + 1], p);
        if let Some(a) = self
            .shoot(u, p)
            .ok()
            .and_then(|(_, fu)| self.test_matrix(&fu))
        {
            let (b, cb) = null_vectors(&a);
            self.b = b;
            self.cb = cb;
        }
    }
}

/// Where the fold curve starts: a fold orbit `(x0, period)` at `speed` for `parameter = p0`.
#[derive(Debug, Clone, PartialEq)]
pub struct FoldStart<const N: usize> {
    /// The second parameter's name.
    pub parameter: String,
    /// Its value at the start.
    pub p0: f64,
    /// The speed of the fold there.
    pub speed: f64,
    /// The orbit's state on its section.
    pub x0: [f64; N],
    /// Its period.
    pub period: f64,
}

/// Follows the fold curve through `start` in both directions within `range` (see the module
/// docs). `settings` are the continuation settings (the range is set from `range`).
///
/// # Errors
/// Bad input, or a first point that does not converge. Each direction that ends early is
/// reported in [`FoldCurve::stops`], with the points computed.
#[allow(clippy::too_many_arguments)]
pub fn fold_curve<S, const N: usize, const D: usize>(
    sys: &S,
    speed: &str,
    start: &FoldStart<N>,
    symmetry: Option<[[f64; N]; N]>,
    integration: Integration,
    amp: usize,
    range: (f64, f64),
    settings: Settings,
) -> Result<FoldCurve, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    let task = (integration, amp, range, settings);
    condition_curve::<S, N, D>(sys, speed, start, Condition::Fold, symmetry, task)
}

/// Follows the curve of `condition` (a fold, symmetry-breaking, period-doubling or grazing
/// point of a periodic branch, see the module docs) through `start` (an orbit on the
/// condition) in both directions; `task` is the integration, the amplitude component, the
/// range of `p` and the continuation settings, as for [`fold_curve`]. The curve's
/// `fold_test` values are the condition's residuals.
///
/// # Errors
/// Bad input (a symmetry-breaking curve without a symmetry), or a first point that does not
/// converge. Each direction that ends early is reported in [`FoldCurve::stops`].
pub fn condition_curve<S, const N: usize, const D: usize>(
    sys: &S,
    speed: &str,
    start: &FoldStart<N>,
    condition: Condition,
    symmetry: Option<[[f64; N]; N]>,
    (integration, amp, range, settings): (Integration, usize, (f64, f64), Settings),
) -> Result<FoldCurve, CriticalError>
where
    S: System<N> + Parametric + Clone,
{
    if condition == Condition::SymmetryBreaking && symmetry.is_none() {
        return Err(CriticalInput::Condition {
            condition: condition.name(),
            why: "needs the symmetric (half-period) formulation",
        }
        .into());
    }
    if !(range.0 < range.1 && start.p0 >= range.0 && start.p0 <= range.1) || amp >= N {
        return Err(CriticalInput::FoldStart {
            start: start.p0,
            range,
        }
        .into());
    }
    let m = with_parameter(
        &with_parameter(sys, speed, start.speed)?,
        &start.parameter,
        start.p0,
    )?;
    let opts = options_for(&integration, 1e-6);
    let prof = profile(&m, &start.x0, start.period, amp, opts, integration.method)?;
    let big = prof
        .max
        .iter()
        .zip(&prof.min)
        .fold(0.0f64, |a, (x, y)| a.max(x.abs()).max(y.abs()));
    let mut scale = [0.0; N];
    for k in 0..N {
        scale[k] = prof.max[k].abs().max(prof.min[k].abs()).max(1e-3 * big);
    }
    let border = condition.border(N).unwrap_or(N + 1);
    let mut problem = FoldProblem::<S, N, D> {
        cond: condition,
        sys: sys.clone(),
        speed: speed.into(),
        param: start.parameter.clone(),
        sym: symmetry,
        integration,
        amp,
        p: start.p0,
        c: start.x0,
        n: [0.0; N],
        scale,
        t_scale: start.period,
        b: DVector::from_element(border, 1.0),
        cb: DVector::from_element(border, 1.0),
    };
    let mut u0: Vec<f64> = start.x0.to_vec();
    u0.push(start.period);
    u0.push(start.speed);
    problem.accept(&u0, start.p0);
    let mut s = settings;
    s.p_min = range.0;
    s.p_max = range.1;
    let mut e_p = vec![0.0; N + 3];
    e_p[N + 2] = 1.0;
    let mut halves = Vec::new();
    for sign in [-1.0, 1.0] {
        let mut engine = Continuation::new(problem.clone(), s);
        let orient: Vec<f64> = e_p.iter().map(|v| v * sign).collect();
        let first = engine.first_point(&u0, start.p0, &e_p, &orient)?;
        let branch = engine.follow(first);
        halves.push((
            branch.points,
            super::stop_words_in(&branch.stop, &start.parameter),
        ));
    }
    let (up, up_stop) = halves.pop().unwrap_or_default();
    let (down, down_stop) = halves.pop().unwrap_or_default();
    let points = down
        .into_iter()
        .rev()
        .chain(up.into_iter().skip(1))
        .map(|p| p.info)
        .collect();
    Ok(FoldCurve {
        parameter: start.parameter.clone(),
        points,
        stops: (down_stop, up_stop),
    })
}
