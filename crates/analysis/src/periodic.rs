//! Periodic orbits by shooting: fixed points of a Poincare map, found by integration plus
//! Newton iteration (as the program PATH of Knudsen, Feldberg & True 1992, section 4), with
//! Floquet multipliers, for continuation in a parameter.
//!
//! ## Equations
//! The unknowns are the states `x_1, ..., x_m` at the starts of `m` segments and the period
//! `T`; segment `j` lasts `tau_j T` (or `tau_j T / 2` for a symmetric orbit), `sum tau_j = 1`.
//! With `phi_t` the flow of `x' = f(x; p)`:
//!
//! ```text
//! phi_{tau_j T}(x_j) - x_{j+1} = 0                  j = 1 .. m-1
//! phi_{tau_m T}(x_m) - x_1     = 0   (general orbit: the full period)
//! S phi_{tau_m T/2}(x_m) - x_1 = 0   (symmetric orbit x(t + T/2) = S x(t): half period)
//! n . (x_1 - c)                = 0   (the section through c normal to n = f(c))
//! ```
//!
//! The last equation fixes the phase: `x_1` lies on the hyperplane section through the
//! previous solution `c` normal to the flow there, the "sufficiently transversal" section
//! PATH chose. Eliminating `T` and `x_2, ..., x_m` turns the system into the fixed-point
//! equation of the Poincare map on that section (simple shooting, `m = 1`, is exactly
//! Newton on the map, with its Jacobian `(I - f n^T / n.f) M` projected on the section).
//! The equations are scaled by the sizes of the orbit so that the residual is relative.
//!
//! The Jacobian comes from the variational equations `Phi' = J Phi` integrated together
//! with the state under the same error control ([`hunting_ode::Variational`]): `A_j = Phi`
//! over segment `j`, and `d/dT = tau_j f(phi(x_j))`. The flow is continuous across the
//! switching surfaces (the flange kinks `x1 = +-delta` of eq. (8)) and the integrator
//! restarts on them, so no saltation matrix is needed. The parameter derivative is a
//! forward difference.
//!
//! ## Multipliers
//! The segment matrices (with `S` folded into the last one for a symmetric orbit) go to
//! [`crate::floquet::deflated_multipliers`]: the flow direction is split off, the nontrivial
//! multipliers come from the product in periodic Schur form, and the trivial multiplier's
//! distance from 1 is reported for every orbit. For a symmetric orbit these are the
//! multipliers `gamma` of the half-period map `G = S phi_{T/2}`; the full orbit's multipliers
//! are `gamma^2`. A real `gamma` through `-1` is the symmetry-breaking pitchfork (the full
//! multiplier goes through `+1` with an antisymmetric eigenvector): a generic crossing for
//! `G`, where it is degenerate for the full map (Swift & Wiesenfeld, Phys. Rev. Lett. 52
//! (1984) 705).
//!
//! ## Test functions ([`PeriodicTest`], in this order of the values)
//! - [`PeriodicTest::PlusOne`], `prod (gamma_i - 1)`: a real multiplier through `+1` (fold,
//!   or a branch point);
//! - [`PeriodicTest::MinusOne`], `prod (gamma_i + 1)`: a real multiplier through `-1`
//!   (period doubling of a general orbit, symmetry breaking of a symmetric one);
//! - [`PeriodicTest::NeimarkSacker`], `prod_{i<j} (gamma_i gamma_j - 1)`: a complex pair
//!   through the unit circle (Neimark-Sacker) or a real reciprocal pair (filtered out by the
//!   classification);
//! - [`PeriodicTest::Grazing`], one per switching surface `s_k` of the system: the signed
//!   value of the local extremum of `s_k` along the orbit nearest to zero: it vanishes where
//!   the orbit grazes the surface (the flange contact begins or ends; no multiplier crosses
//!   there).
//!
//! Factors are divided by `1 + |gamma|` so that huge multipliers do not dominate the secant
//! location of the zeros.

use hunting_models::Parametric;
use hunting_ode::{Options, System};
use nalgebra::{Complex, DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::AnalysisError;
use crate::continuation::{Analysed, ContinuationProblem, Linearisation};
use crate::flow::apply;
pub use crate::flow::{
    Integration, Profile, away_from_surfaces, flow, flow_variational, matrix_of, maxima_in,
    options_for, profile, retry_without_kinks,
};

mod hopf;

use crate::error::{InvalidInput, NewtonFailure};
use crate::floquet::{Multiplier, deflated_multipliers};
pub use hopf::{critical_eigenvector, hopf_orbit};

/// Data of a converged periodic orbit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitInfo {
    /// Period `T` (s).
    pub period: f64,
    /// The state on the section (`x_1`).
    pub x0: Vec<f64>,
    /// Whether the orbit was computed as a symmetric orbit (`x(t + T/2) = S x(t)`).
    pub symmetric: bool,
    /// Nontrivial multipliers of the full period, by decreasing modulus.
    pub multipliers: Vec<Multiplier>,
    /// Nontrivial multipliers of the map that was solved for (the half-period map `S
    /// phi_{T/2}` of a symmetric orbit, else the same as `multipliers`).
    pub map_multipliers: Vec<Multiplier>,
    /// The trivial multiplier (of the map solved for).
    pub trivial: Multiplier,
    /// `|trivial - 1|`.
    pub trivial_error: f64,
    /// Defect of the periodic Schur form.
    pub schur_defect: f64,
    /// Scaled residual (max norm, relative to the orbit's size).
    pub residual: f64,
    /// Whether all nontrivial multipliers lie inside the unit circle.
    pub stable: bool,
    /// Number of nontrivial multipliers outside the unit circle.
    pub unstable_dimension: usize,
    /// Measures over one period.
    pub profile: Profile,
    /// Segment matrices and flow vectors are not stored; the number of segments is.
    pub segments: usize,
}

/// The shooting problem for periodic orbits of `sys`, continued in the parameter `param`.
#[derive(Debug, Clone)]
pub struct PeriodicProblem<S, const N: usize, const D: usize> {
    sys: S,
    param: String,
    current: f64,
    sym: Option<[[f64; N]; N]>,
    fractions: Vec<f64>,
    c: [f64; N],
    n: [f64; N],
    scale: [f64; N],
    t_scale: f64,
    /// Integration settings.
    pub integration: Integration,
    /// The component whose extrema measure the amplitude (0: `x1` for the wheelset).
    pub amp: usize,
}

impl<S, const N: usize, const D: usize> PeriodicProblem<S, N, D>
where
    S: System<N> + Parametric + Clone,
{
    /// A problem for orbits of `sys` in `param` with `segments` equal segments, and the
    /// phase condition and scales taken from the guess `(x0, period)`. `symmetry` is the
    /// matrix of `S` for symmetric orbits (`x(t + T/2) = S x(t)`), `None` for general ones.
    pub fn new(
        sys: S,
        param: &str,
        x0: &[f64; N],
        period: f64,
        segments: usize,
        symmetry: Option<[[f64; N]; N]>,
        integration: Integration,
    ) -> Result<Self, AnalysisError> {
        if segments == 0 || segments > 64 {
            return Err(InvalidInput::OutOfRange {
                what: "the number of shooting segments",
                value: segments,
                min: 1,
                max: 64,
                why: "",
            }
            .into());
        }
        InvalidInput::require(
            period.is_finite() && period > 0.0,
            "period",
            period,
            "",
            "positive and finite",
        )?;
        if !(integration.rtol > 0.0 && integration.rtol < 1e-3 && integration.atol_scale > 0.0) {
            return Err(InvalidInput::Tolerances {
                rtol: integration.rtol,
                atol_scale: integration.atol_scale,
            }
            .into());
        }
        let current = sys.get(param)?;
        let mut me = Self {
            sys,
            param: param.to_string(),
            current,
            sym: symmetry,
            fractions: vec![1.0 / segments as f64; segments],
            c: *x0,
            n: [0.0; N],
            scale: [1.0; N],
            t_scale: period,
            integration,
            amp: 0,
        };
        let size = x0.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-12);
        me.scale = [size; N];
        me.set_section(x0);
        Ok(me)
    }

    /// The system (with the parameter last set).
    pub fn system(&self) -> &S {
        &self.sys
    }

    /// The parameter name.
    pub fn parameter(&self) -> &str {
        &self.param
    }

    /// The matrix of the symmetry `S` of the symmetric formulation.
    pub fn symmetry_matrix(&self) -> Option<[[f64; N]; N]> {
        self.sym
    }

    /// Whether the problem is the symmetric (half-period) formulation.
    pub fn is_symmetric(&self) -> bool {
        self.sym.is_some()
    }

    /// Number of segments.
    pub fn segments(&self) -> usize {
        self.fractions.len()
    }

    /// Sets the durations of the segments as fractions of the period (normalised to sum 1),
    /// e.g. one segment per return to a section for an orbit seeded from recorded returns.
    ///
    /// # Errors
    /// A length other than the number of segments, a fraction that is not positive and
    /// finite.
    pub fn set_fractions(&mut self, fractions: &[f64]) -> Result<(), AnalysisError> {
        let sum: f64 = fractions.iter().sum();
        if fractions.len() != self.fractions.len()
            || !fractions.iter().all(|f| f.is_finite() && *f > 0.0)
            || !(sum.is_finite() && sum > 0.0)
        {
            return Err(InvalidInput::Fractions {
                fractions: fractions.to_vec(),
                want: self.fractions.len(),
            }
            .into());
        }
        self.fractions = fractions.iter().map(|f| f / sum).collect();
        Ok(())
    }

    /// Sets the parameter of the system.
    pub fn set_parameter(&mut self, p: f64) -> Result<(), AnalysisError> {
        if p != self.current {
            self.sys.set(&self.param, p)?;
            self.current = p;
        }
        Ok(())
    }

    fn options(&self) -> Options {
        let smallest = self.scale.iter().fold(f64::INFINITY, |m, v| m.min(*v));
        Options {
            max_steps: self.integration.max_steps,
            ..Options::with_tol(
                self.integration.rtol,
                self.integration.rtol * self.integration.atol_scale * smallest,
            )
        }
    }

    fn set_section(&mut self, x: &[f64; N]) {
        let mut f = [0.0; N];
        self.sys.rhs(0.0, x, &mut f);
        let mut norm = 0.0;
        for k in 0..N {
            self.n[k] = f[k] / self.scale[k];
            norm += self.n[k] * self.n[k];
        }
        let norm = norm.sqrt();
        if norm > 0.0 {
            for v in &mut self.n {
                *v /= norm;
            }
        } else {
            self.n = [0.0; N];
            self.n[0] = 1.0;
        }
        self.c = *x;
    }

    /// Sets the scales of the state from an orbit profile (the largest `|x_k|` on the orbit,
    /// at least `1e-3` times the largest scale) and of the period.
    pub fn set_scales(&mut self, prof: &Profile, period: f64) {
        let mut s = [0.0; N];
        for k in 0..N {
            s[k] = prof.max[k].abs().max(prof.min[k].abs());
        }
        let big = s.iter().fold(0.0f64, |m, v| m.max(*v)).max(1e-300);
        for k in 0..N {
            self.scale[k] = s[k].max(1e-3 * big);
        }
        self.t_scale = period.abs().max(1e-300);
    }

    /// Moves the phase condition to the section through `x` normal to the flow there.
    pub fn set_phase(&mut self, x: &[f64; N]) {
        self.set_section(x);
    }

    fn durations(&self, period: f64) -> impl Iterator<Item = f64> + '_ {
        let half = if self.sym.is_some() { 0.5 } else { 1.0 };
        self.fractions.iter().map(move |f| f * period * half)
    }

    fn state(u: &[f64], j: usize) -> [f64; N] {
        let mut x = [0.0; N];
        x.copy_from_slice(&u[j * N..(j + 1) * N]);
        x
    }

    /// An initial unknown vector `(x_1, ..., x_m, T)` for the orbit through `x0` with period
    /// `period`, by integrating the segments at the current parameter.
    pub fn initial_guess(&self, x0: &[f64; N], period: f64) -> Result<Vec<f64>, AnalysisError> {
        let m = self.fractions.len();
        let mut u = Vec::with_capacity(m * N + 1);
        let mut x = *x0;
        let opts = self.options();
        for (j, d) in self.durations(period).enumerate() {
            u.extend_from_slice(&x);
            if j + 1 < m {
                x = flow(&self.sys, &x, d, opts, self.integration.method)?;
            }
        }
        u.push(period);
        Ok(u)
    }

    /// The state on the section and the period of an unknown vector.
    pub fn orbit_of(u: &[f64]) -> ([f64; N], f64) {
        (Self::state(u, 0), u[u.len() - 1])
    }

    /// The [`Profile`] of the orbit through `x0` of period `period` at the current parameter.
    fn profile_at(&self, x0: &[f64; N], period: f64) -> Result<Profile, AnalysisError> {
        profile(
            &self.sys,
            x0,
            period,
            self.amp,
            self.options(),
            self.integration.method,
        )
    }

    /// Sets the parameter to `p` and reads the period `T = u[m N]` of the unknowns: the number
    /// `m` of segments, the integration options and the segment durations; a period that is
    /// not finite and positive is [`NewtonFailure::Period`].
    fn segments_at(
        &mut self,
        u: &[f64],
        p: f64,
    ) -> Result<(usize, Options, Vec<f64>), AnalysisError> {
        self.set_parameter(p)?;
        let m = self.fractions.len();
        let period = u[m * N];
        if !(period.is_finite() && period > 0.0) {
            return Err(NewtonFailure::Period { period }.into());
        }
        Ok((m, self.options(), self.durations(period).collect()))
    }

    /// Residual at `(u, p)` (plain integration) into `r`.
    fn eval_residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError> {
        let (m, opts, durs) = self.segments_at(u, p)?;
        for j in 0..m {
            let xj = Self::state(u, j);
            let mut y = flow(&self.sys, &xj, durs[j], opts, self.integration.method)?;
            let next = if j + 1 < m { j + 1 } else { 0 };
            if j + 1 == m
                && let Some(s) = &self.sym
            {
                y = apply(s, &y);
            }
            for k in 0..N {
                r[j * N + k] = (y[k] - u[next * N + k]) / self.scale[k];
            }
        }
        r[m * N] = self.phase(u);
        Ok(())
    }

    fn phase(&self, u: &[f64]) -> f64 {
        let mut g = 0.0;
        for k in 0..N {
            g += self.n[k] * (u[k] - self.c[k]) / self.scale[k];
        }
        g
    }

    /// Residual and segment data: `(A_j with S folded in last, f(x_j), output ends)`.
    #[allow(clippy::type_complexity)]
    fn eval_segments(
        &mut self,
        u: &[f64],
        p: f64,
        r: &mut [f64],
    ) -> Result<(Vec<[[f64; N]; N]>, Vec<[f64; N]>, Vec<[f64; N]>), AnalysisError> {
        let (m, opts, durs) = self.segments_at(u, p)?;
        let mut mats = Vec::with_capacity(m);
        let mut fstart = Vec::with_capacity(m);
        let mut fend = Vec::with_capacity(m);
        for j in 0..m {
            let xj = Self::state(u, j);
            let mut f0 = [0.0; N];
            self.sys.rhs(0.0, &xj, &mut f0);
            fstart.push(f0);
            let (mut y, mut a) = flow_variational::<S, N, D>(
                &self.sys,
                &xj,
                durs[j],
                opts,
                self.integration.method,
            )?;
            let mut fy = [0.0; N];
            self.sys.rhs(0.0, &y, &mut fy);
            if j + 1 == m
                && let Some(s) = &self.sym
            {
                y = apply(s, &y);
                fy = apply(s, &fy);
                let mut sa = [[0.0; N]; N];
                for i in 0..N {
                    for l in 0..N {
                        for k in 0..N {
                            sa[i][l] += s[i][k] * a[k][l];
                        }
                    }
                }
                a = sa;
            }
            let next = if j + 1 < m { j + 1 } else { 0 };
            for k in 0..N {
                r[j * N + k] = (y[k] - u[next * N + k]) / self.scale[k];
            }
            mats.push(a);
            fend.push(fy);
        }
        r[m * N] = self.phase(u);
        Ok((mats, fstart, fend))
    }

    /// The matrix of the map solved for (`DG = S A` for a symmetric orbit, else the
    /// monodromy), formed explicitly from the segment matrices at `(u, p)`: for eigenvectors
    /// in branch switching.
    pub fn map_matrix(&mut self, u: &[f64], p: f64) -> Result<DMatrix<f64>, AnalysisError> {
        let mut r = vec![0.0; self.dim()];
        let (mats, _, _) = self.eval_segments(u, p, &mut r)?;
        let mut prod = DMatrix::<f64>::identity(N, N);
        for a in &mats {
            prod = DMatrix::from_fn(N, N, |i, j| a[i][j]) * prod;
        }
        Ok(prod)
    }

    /// Propagates a perturbation `v` of `x_1` through the segments (for multiple shooting
    /// guesses): returns the perturbations at each segment start.
    pub fn propagate_perturbation(
        &mut self,
        u: &[f64],
        p: f64,
        v: &[f64; N],
    ) -> Result<Vec<[f64; N]>, AnalysisError> {
        let mut r = vec![0.0; self.dim()];
        let (mats, _, _) = self.eval_segments(u, p, &mut r)?;
        let mut out = vec![*v];
        let mut w = *v;
        for a in mats.iter().take(mats.len() - 1) {
            w = apply(a, &w);
            out.push(w);
        }
        Ok(out)
    }
}

/// The test functions of the periodic problem, watched for sign changes along a branch of
/// periodic orbits (values from the nontrivial multipliers `gamma_i` of the shooting map and
/// the orbit's profile, in this order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PeriodicTest {
    /// `Re prod_i (gamma_i - 1) / (1 + |gamma_i|)`: a multiplier through +1 (fold, branch
    /// point, pitchfork).
    PlusOne,
    /// `Re prod_i (gamma_i + 1) / (1 + |gamma_i|)`: a multiplier through -1 (period doubling;
    /// in the symmetric formulation, where `gamma` are those of the half-period map, a
    /// symmetry-breaking pitchfork).
    MinusOne,
    /// `Re prod_{i<j} (gamma_i gamma_j - 1) / ((1 + |gamma_i|)(1 + |gamma_j|))`: a complex
    /// pair through the unit circle (Neimark-Sacker).
    NeimarkSacker,
    /// The nearest extremum of the contact measure of a surface: a grazing contact.
    Grazing {
        /// The contact surface, from 0.
        surface: usize,
    },
}

impl PeriodicTest {
    /// The test function at `index` of the values.
    pub fn at(index: usize) -> Self {
        match index {
            0 => Self::PlusOne,
            1 => Self::MinusOne,
            2 => Self::NeimarkSacker,
            k => Self::Grazing { surface: k - 3 },
        }
    }
}

/// The values of the [`PeriodicTest`] functions, in their order.
fn test_functions(gamma: &[Multiplier], prof: &Profile) -> Vec<f64> {
    let c = |g: &Multiplier| Complex::new(g.re, g.im);
    let mut plus = Complex::new(1.0, 0.0);
    let mut minus = Complex::new(1.0, 0.0);
    let mut ns = Complex::new(1.0, 0.0);
    for (i, g) in gamma.iter().enumerate() {
        let s = 1.0 + g.abs();
        plus *= (c(g) - 1.0) / s;
        minus *= (c(g) + 1.0) / s;
        for h in &gamma[i + 1..] {
            ns *= (c(g) * c(h) - 1.0) / (s * (1.0 + h.abs()));
        }
    }
    let mut t = vec![plus.re, minus.re, ns.re];
    t.extend(prof.nearest_extremum.iter().copied());
    t
}

impl<S, const N: usize, const D: usize> ContinuationProblem for PeriodicProblem<S, N, D>
where
    S: System<N> + Parametric + Clone,
{
    type Info = OrbitInfo;
    type Test = PeriodicTest;

    fn test(&self, index: usize) -> PeriodicTest {
        PeriodicTest::at(index)
    }

    fn dim(&self) -> usize {
        self.fractions.len() * N + 1
    }

    fn residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError> {
        self.eval_residual(u, p, r)
    }

    fn jacobian(&mut self, u: &[f64], p: f64, out: Linearisation<'_>) -> Result<(), AnalysisError> {
        let Linearisation { r, fu, fp } = out;
        let m = self.fractions.len();
        let half = if self.sym.is_some() { 0.5 } else { 1.0 };
        let (mats, _, fend) = self.eval_segments(u, p, r)?;
        fu.fill(0.0);
        for j in 0..m {
            let next = if j + 1 < m { j + 1 } else { 0 };
            for k in 0..N {
                let row = j * N + k;
                for l in 0..N {
                    fu[(row, j * N + l)] += mats[j][k][l] / self.scale[k];
                }
                fu[(row, next * N + k)] -= 1.0 / self.scale[k];
                fu[(row, m * N)] = self.fractions[j] * half * fend[j][k] / self.scale[k];
            }
        }
        for k in 0..N {
            fu[(m * N, k)] = self.n[k] / self.scale[k];
        }
        // Parameter derivative by a central difference of plain integrations.
        let h = p.abs().max(1.0) * self.integration.rtol.sqrt().max(1e-7);
        let mut rp = vec![0.0; r.len()];
        let mut rm = vec![0.0; r.len()];
        let res = self
            .eval_residual(u, p + h, &mut rp)
            .and_then(|_| self.eval_residual(u, p - h, &mut rm));
        self.set_parameter(p)?;
        res?;
        for i in 0..r.len() {
            fp[i] = (rp[i] - rm[i]) / (2.0 * h);
        }
        Ok(())
    }

    fn analyse(&mut self, u: &[f64], p: f64) -> Result<Analysed<OrbitInfo>, AnalysisError> {
        let mut r = vec![0.0; self.dim()];
        let (mats, fstart, _) = self.eval_segments(u, p, &mut r)?;
        let residual = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let a: Vec<DMatrix<f64>> = mats
            .iter()
            .map(|a| DMatrix::from_fn(N, N, |i, j| a[i][j]))
            .collect();
        let f: Vec<DVector<f64>> = fstart
            .iter()
            .map(|f| DVector::from_column_slice(f))
            .collect();
        let d = deflated_multipliers(&a, &f).ok_or(NewtonFailure::NoMultipliers { p })?;
        let (x0, period) = Self::orbit_of(u);
        let prof = self.profile_at(&x0, period)?;
        let multipliers: Vec<Multiplier> = if self.sym.is_some() {
            let mut v: Vec<Multiplier> = d.nontrivial.iter().map(|g| g.square()).collect();
            v.sort_by(|a, b| b.abs().total_cmp(&a.abs()));
            v
        } else {
            d.nontrivial.clone()
        };
        let unstable = d.nontrivial.iter().filter(|g| g.abs() > 1.0).count();
        let tests = test_functions(&d.nontrivial, &prof);
        Ok(Analysed {
            info: OrbitInfo {
                period,
                x0: x0.to_vec(),
                symmetric: self.sym.is_some(),
                multipliers,
                map_multipliers: d.nontrivial,
                trivial: d.trivial,
                trivial_error: d.trivial_error,
                schur_defect: d.schur_defect,
                residual,
                stable: unstable == 0,
                unstable_dimension: unstable,
                profile: prof,
                segments: self.fractions.len(),
            },
            tests,
            residual,
        })
    }

    fn weights(&self, _u: &[f64], _p: f64, w: &mut [f64]) {
        let m = self.fractions.len();
        for j in 0..m {
            w[j * N..(j + 1) * N].copy_from_slice(&self.scale);
        }
        w[m * N] = self.t_scale;
    }

    fn accept(&mut self, u: &[f64], p: f64) {
        let (x0, period) = Self::orbit_of(u);
        if self.set_parameter(p).is_ok()
            && let Ok(prof) = self.profile_at(&x0, period)
        {
            self.set_scales(&prof, period);
        }
        self.set_section(&x0);
    }
}

#[cfg(test)]
mod tests;
