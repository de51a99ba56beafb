//! Lyapunov exponents of a flow from its variational equations.
//!
//! ## Method
//! The state `x` and the fundamental matrix `Phi` are integrated together,
//! `x' = f(x)`, `Phi' = J(x) Phi` ([`Variational`], one error control for both), after a
//! transient on the attractor. Every so often the columns of `Phi` are re-orthonormalised,
//! `Phi = Q R` by modified Gram-Schmidt (applied twice, "twice is enough"; Giraud et al.,
//! Numer. Math. 101 (2005) 87-100), `Phi <- Q`, and `ln R_ii` is accumulated. Over a time `T`
//! the `i`-th exponent is `lambda_i = (1/T) sum ln R_ii` (Benettin, Galgani, Giorgilli &
//! Strelcyn, Meccanica 15 (1980) 9-30; Shimada & Nagashima, Prog. Theor. Phys. 61 (1979)
//! 1605). The QR order is the order of the spectrum, `lambda_1 >= ... >= lambda_N`.
//!
//! Re-orthonormalisation happens at the end of every `interval`, and earlier when a column's
//! norm leaves `[1/growth, growth]`, so that the columns stay well conditioned and well above
//! the absolute tolerance whatever the exponents. Before the averaging starts, `align` seconds
//! with re-orthonormalisation but no averaging turn `Q` towards the Lyapunov vectors (the bias
//! of the initial orientation decays like `exp(-(lambda_i - lambda_{i+1}) t)`).
//!
//! ## Error estimate
//! The averaging time is cut into `K` consecutive segments of equal length `L = T / K`; each
//! gives its own exponents `lambda_i^(k)`. The reported exponent is their mean (which equals the
//! exponent over the whole time `T`), its error the standard error
//! `s_i / sqrt(K)` with `s_i` the sample standard deviation over the segments. Segments longer
//! than the correlation time of the attractor are close to independent; for the exponent of the
//! flow direction on a periodic orbit the segment values are boundary terms
//! `ln(|f(x_end)| / |f(x_start)|) / L` that telescope, so the mean is far below the error bar.
//!
//! ## Checks
//! * The exponent along the flow direction is zero for any bounded non-equilibrium
//!   trajectory; the exponent closest to zero is reported as that check
//!   ([`Spectrum::zero_exponent`]).
//! * Liouville's formula `det Phi(t) = exp(int tr J dt)` makes the sum of the exponents equal
//!   the time average of the divergence `tr J(x(t))` of the vector field. The divergence is
//!   integrated independently of `Phi`, by Simpson's rule on every accepted step (the midpoint
//!   from the cubic Hermite interpolant of the step), so [`Spectrum::sum_mismatch`] measures the
//!   accuracy of the variational integration. Steps never straddle a declared switching
//!   surface (for the wheelset the flange kinks `|x1| = delta`, eq. (8) of Knudsen, Feldberg &
//!   True 1992): the integrator restarts on the far side, so the Jacobian in both the
//!   variational equations and the quadrature is that of the side the solution is on.
//!
//! ## Kinks
//! Across a switching surface `J` jumps, so `Phi' = J Phi` is continuous only piecewise and a
//! step that straddles the surface has a first-order error in `Phi`. The integrator stops on
//! every surface and restarts on its far side; where a step nevertheless ends exactly on a
//! surface (after rounding) or within `1e-12 (1 + |t|)` of time before one with the solution
//! heading into it, this module crosses it itself by two explicit Euler steps (near-side then
//! far-side Jacobian) and restarts the integrator past it, so that no later step starts with
//! the Jacobian of the wrong side ([`Spectrum::surface_nudges`] counts these).
//!
//! ## Scans
//! [`lyapunov_scan`] computes the spectrum at every value of a parameter (the speed `V` of the
//! wheelset), each value independently from the same initial state, in parallel with rayon;
//! results come back in the order of the values, identical for any number of threads.
//!
//! Nothing inside the integration loop allocates: states, `Phi`, Jacobians and the
//! accumulators are stack arrays; the per-segment results go into vectors allocated before it.

use std::sync::atomic::{AtomicUsize, Ordering};

use hunting_models::Parametric;
use hunting_ode::{MethodKind, NoEvents, Options, Stats, System, Variational};
use rayon::prelude::*;
use serde::Serialize;
use serde::ser::SerializeStruct;

use crate::AnalysisError;
use crate::error::InvalidInput;
use crate::flow::{Run, drive};

mod tangent;

#[cfg(test)]
use tangent::qr_target;
use tangent::{Tangent, Transient, rhs};

/// Settings of a Lyapunov-spectrum computation. Times in the units of the system (seconds for
/// the wheelset).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LyapunovOptions {
    /// Transient integrated (state only) before the tangent dynamics start.
    pub transient: f64,
    /// Time with re-orthonormalisation but without averaging, to align the tangent basis.
    pub align: f64,
    /// Averaging time `T` (after transient and alignment).
    pub duration: f64,
    /// Number `K >= 2` of consecutive segments of length `T / K` for the error estimate.
    pub segments: usize,
    /// Longest time between two re-orthonormalisations.
    pub interval: f64,
    /// Re-orthonormalise early when a column norm of `Phi` exceeds `growth` or falls below
    /// `1 / growth` (`growth > 1`).
    pub growth: f64,
    /// Integration method (for the transient and the variational equations).
    pub method: MethodKind,
    /// Integrator options (tolerances apply to `x` and `Phi` alike).
    pub opts: Options,
}

impl Default for LyapunovOptions {
    /// Settings for the wheelset: 1000 s transient, 100 s alignment, 2000 s averaging in 10
    /// segments, re-orthonormalisation at least every second or at a column growth of `1e3`,
    /// Verner 6(5) at `rtol = 1e-9`, `atol = 1e-12`.
    fn default() -> Self {
        Self {
            transient: 1000.0,
            align: 100.0,
            duration: 2000.0,
            segments: 10,
            interval: 1.0,
            growth: 1e3,
            method: MethodKind::Verner65,
            opts: Options::with_tol(1e-9, 1e-12),
        }
    }
}

impl LyapunovOptions {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`AnalysisError::InvalidInput`] naming the first bad setting.
    pub fn validate(&self) -> Result<(), AnalysisError> {
        for (what, value, rule, ok) in [
            (
                "Lyapunov transient",
                self.transient,
                "finite and not negative",
                self.transient >= 0.0,
            ),
            (
                "Lyapunov alignment time",
                self.align,
                "finite and not negative",
                self.align >= 0.0,
            ),
            (
                "Lyapunov averaging duration",
                self.duration,
                "positive and finite",
                self.duration > 0.0,
            ),
        ] {
            InvalidInput::require(value.is_finite() && ok, what, value, "", rule)?;
        }
        if self.segments < 2 {
            return Err(InvalidInput::too_few(
                "segments",
                self.segments,
                2,
                " for an error estimate",
            ));
        }
        if self.segments > 1_000_000 {
            return Err(InvalidInput::too_many(
                "segments",
                self.segments,
                1_000_000,
                "",
            ));
        }
        InvalidInput::require(
            self.interval.is_finite() && self.interval > 0.0,
            "re-orthonormalisation interval",
            self.interval,
            "",
            "positive and finite",
        )?;
        InvalidInput::require(
            self.growth.is_finite() && self.growth > 1.0,
            "re-orthonormalisation growth threshold",
            self.growth,
            "",
            "finite and above 1",
        )?;
        Ok(())
    }

    /// Length of one segment, `duration / segments`.
    pub fn segment_length(&self) -> f64 {
        self.duration / self.segments as f64
    }
}

/// The Lyapunov spectrum of one trajectory with its error estimate and checks.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum<const N: usize> {
    /// The exponents `lambda_1 >= ... >= lambda_N` (QR order), mean over the segments
    /// (1 / time unit).
    pub exponents: [f64; N],
    /// Standard errors of the exponents over the segments.
    pub stderr: [f64; N],
    /// The exponents of each segment.
    pub segments: Vec<[f64; N]>,
    /// Time average of the divergence `tr J` over each segment.
    pub segment_divergence: Vec<f64>,
    /// Time average of the divergence `tr J` over the averaging time.
    pub mean_divergence: f64,
    /// Standard error of the mean divergence over the segments.
    pub divergence_stderr: f64,
    /// Averaging time actually used.
    pub averaging_time: f64,
    /// Number of QR re-orthonormalisations (alignment included).
    pub reorthonormalisations: u64,
    /// Switching surfaces crossed by this module rather than the integrator because a step
    /// ended on or a hair before one (see the module documentation).
    pub surface_nudges: u64,
    /// Counters of the variational integration (alignment and averaging).
    pub stats: Stats,
    /// Steps of the transient integration.
    pub transient_steps: u64,
    /// The state at the start of the tangent dynamics (after the transient).
    pub start_state: [f64; N],
    /// The state at the end.
    pub final_state: [f64; N],
}

impl<const N: usize> Spectrum<N> {
    /// Sum of the exponents.
    pub fn sum(&self) -> f64 {
        self.exponents.iter().sum()
    }

    /// `(sum of exponents - mean divergence) / |mean divergence|` (absolute difference where
    /// the divergence is exactly zero).
    pub fn sum_mismatch(&self) -> f64 {
        let d = self.sum() - self.mean_divergence;
        if self.mean_divergence == 0.0 {
            d
        } else {
            d / self.mean_divergence.abs()
        }
    }

    /// The exponent closest to zero: `(index, exponent, standard error)`, the check of the
    /// flow direction's zero exponent.
    pub fn zero_exponent(&self) -> (usize, f64, f64) {
        let mut k = 0;
        for i in 1..N {
            if self.exponents[i].abs() < self.exponents[k].abs() {
                k = i;
            }
        }
        (k, self.exponents[k], self.stderr[k])
    }

    /// The largest exponent and its standard error.
    pub fn largest(&self) -> (f64, f64) {
        (self.exponents[0], self.stderr[0])
    }

    /// The Kaplan-Yorke dimension `j + (lambda_1 + ... + lambda_j) / |lambda_{j+1}|`, `j` the
    /// largest index with a non-negative partial sum (Kaplan & Yorke 1979); 0 when
    /// `lambda_1 < 0`, `N` when all partial sums are non-negative.
    pub fn kaplan_yorke_dimension(&self) -> f64 {
        let mut s = 0.0;
        for j in 0..N {
            let next = s + self.exponents[j];
            if next < 0.0 {
                return j as f64 + s / self.exponents[j].abs();
            }
            s = next;
        }
        N as f64
    }
}

impl<const N: usize> Serialize for Spectrum<N> {
    fn serialize<Ser: serde::Serializer>(&self, s: Ser) -> Result<Ser::Ok, Ser::Error> {
        let (zi, zl, ze) = self.zero_exponent();
        let segments: Vec<&[f64]> = self.segments.iter().map(|v| &v[..]).collect();
        let mut st = s.serialize_struct("Spectrum", 19)?;
        st.serialize_field("exponents", &self.exponents[..])?;
        st.serialize_field("stderr", &self.stderr[..])?;
        st.serialize_field("sum", &self.sum())?;
        st.serialize_field("mean_divergence", &self.mean_divergence)?;
        st.serialize_field("divergence_stderr", &self.divergence_stderr)?;
        st.serialize_field("sum_mismatch", &self.sum_mismatch())?;
        st.serialize_field("zero_index", &zi)?;
        st.serialize_field("zero_exponent", &zl)?;
        st.serialize_field("zero_stderr", &ze)?;
        st.serialize_field("kaplan_yorke_dimension", &self.kaplan_yorke_dimension())?;
        st.serialize_field("averaging_time", &self.averaging_time)?;
        st.serialize_field("reorthonormalisations", &self.reorthonormalisations)?;
        st.serialize_field("surface_nudges", &self.surface_nudges)?;
        st.serialize_field("stats", &self.stats)?;
        st.serialize_field("transient_steps", &self.transient_steps)?;
        st.serialize_field("start_state", &self.start_state[..])?;
        st.serialize_field("final_state", &self.final_state[..])?;
        st.serialize_field("segments", &segments)?;
        st.serialize_field("segment_divergence", &self.segment_divergence)?;
        st.end()
    }
}

/// The Lyapunov spectrum of `sys` along the trajectory from `x0` at `t = 0`: transient, then
/// alignment, then `opts.duration` of averaging in `opts.segments` segments (see the module
/// documentation). `D` must equal `N (N + 1)` (checked at compile time), e.g.
/// `spectrum::<_, 3, 12>(&lorenz, x0, &opts)`.
///
/// # Errors
/// [`AnalysisError::InvalidInput`] for bad settings or a non-finite initial state, or when the
/// tangent vectors become numerically dependent; [`AnalysisError::Integration`] when the
/// integration fails (with the time).
pub fn spectrum<S: System<N>, const N: usize, const D: usize>(
    sys: &S,
    x0: [f64; N],
    opts: &LyapunovOptions,
) -> Result<Spectrum<N>, AnalysisError> {
    opts.validate()?;
    InvalidInput::finite_state(&x0)?;
    let (x, transient_steps) = if opts.transient > 0.0 {
        let run = Run {
            sys,
            t0: 0.0,
            x0,
            opts: opts.opts,
            events: &NoEvents,
        };
        drive(opts.method, run, Transient::to(opts.transient))?
    } else {
        (x0, 0)
    };
    let run = Run {
        sys: Variational::<&S, N, D>::new(sys),
        t0: opts.transient,
        x0: Variational::<&S, N, D>::initial(&x),
        opts: opts.opts,
        events: &NoEvents,
    };
    drive(
        opts.method,
        run,
        Tangent::new(sys, x, opts.transient, opts, transient_steps),
    )
}

/// A step that ends on a switching surface, or a hair before one with the solution heading
/// into it, leaves the variational equations with the Jacobian of the side the solution is
/// leaving: every following step then straddles the jump of `J` (for the wheelset the flange
/// stiffness, `k0 / m ~ 1.8e4 / s^2`) and is rejected down to step-size underflow. (A kink
/// restart can end exactly on the surface after rounding, and a step redone to end on a
/// crossing can stop `1e-15` short of it.) When the linearised time to a surface,
/// `t* = -s_i / (ds_i/dt)`, lies in `[0, kappa]`, `kappa = 1e-12 (1 + |t|)`, this crosses it by
/// two explicit Euler steps of the variational equations: to the surface with the Jacobian of
/// the near side, then a few ulps of `t` past it (doubling, at most 30 times, until `s_i` has
/// the sign of the motion) with the Jacobian of the far side. The error is
/// `O(kappa^2 |J|^2)`, far below the tolerances. Returns whether it moved the solution.
fn cross_imminent_surface<S: System<N>, const N: usize, const D: usize>(
    sys: &S,
    t: &mut f64,
    y: &mut [f64; D],
) -> bool {
    let m = sys.surface_count();
    if m == 0 {
        return false;
    }
    let mut x = [0.0; N];
    x.copy_from_slice(&y[..N]);
    let f = rhs(sys, *t, &x);
    let kappa = 1e-12 * (1.0 + t.abs());
    let mut xk = x;
    for i in 0..N {
        xk[i] = x[i] + kappa * f[i];
    }
    // The surface reached first within kappa: (index, t*, direction of motion).
    let mut first: Option<(usize, f64, f64)> = None;
    for i in 0..m {
        let s = sys.surface(i, *t, &x);
        let ds = (sys.surface(i, *t + kappa, &xk) - s) / kappa;
        if ds == 0.0 || !ds.is_finite() {
            continue;
        }
        let ts = if s == 0.0 { 0.0 } else { -s / ds };
        if (0.0..=kappa).contains(&ts) && first.is_none_or(|(_, t0, _)| ts < t0) {
            first = Some((i, ts, ds.signum()));
        }
    }
    let Some((i, ts, dir)) = first else {
        return false;
    };
    let euler = |y: &mut [f64; D], t: f64, h: f64, jac_at: &[f64; N]| {
        let mut x = [0.0; N];
        x.copy_from_slice(&y[..N]);
        let f = rhs(sys, t, &x);
        let mut jac = [[0.0; N]; N];
        sys.jacobian(t, jac_at, &mut jac);
        let mut dphi = [0.0; D];
        for j in 0..N {
            for r in 0..N {
                let mut d = 0.0;
                for k in 0..N {
                    d += jac[r][k] * y[N + j * N + k];
                }
                dphi[N + j * N + r] = d;
            }
        }
        for r in 0..N {
            y[r] = x[r] + h * f[r];
        }
        for k in N..D {
            y[k] += h * dphi[k];
        }
    };
    // To the surface, with the Jacobian of the near side (at the current point).
    if ts > 0.0 {
        euler(y, *t, ts, &x);
        *t += ts;
    }
    // Just past it, with the Jacobian of the far side.
    let mut xa = [0.0; N];
    xa.copy_from_slice(&y[..N]);
    let fa = rhs(sys, *t, &xa);
    let mut tau = 4.0 * f64::EPSILON * t.abs().max(1.0);
    let mut xb = xa;
    for _ in 0..30 {
        for r in 0..N {
            xb[r] = xa[r] + tau * fa[r];
        }
        if sys.surface(i, *t + tau, &xb) * dir > 0.0 {
            break;
        }
        tau *= 2.0;
    }
    euler(y, *t, tau, &xb);
    *t += tau;
    true
}

/// Modified Gram-Schmidt, applied twice, on the columns of `Phi` (column-major after `x` in
/// `y`): `Phi <- Q`, `logs[j] += ln R_jj`. Fails with the column index when a column
/// vanishes or is not finite.
fn reorthonormalise<const N: usize, const D: usize>(
    y: &mut [f64; D],
    logs: &mut [f64; N],
) -> Result<(), usize> {
    let col = |j: usize| N + j * N;
    for j in 0..N {
        let cj = col(j);
        let r0 = (0..N).map(|k| y[cj + k] * y[cj + k]).sum::<f64>().sqrt();
        let mut r = 0.0;
        for _ in 0..2 {
            for i in 0..j {
                let ci = col(i);
                let mut d = 0.0;
                for k in 0..N {
                    d += y[ci + k] * y[cj + k];
                }
                for k in 0..N {
                    y[cj + k] -= d * y[ci + k];
                }
            }
        }
        for k in 0..N {
            r += y[cj + k] * y[cj + k];
        }
        let r = r.sqrt();
        // A column that lost all but a few digits to its projections is numerically dependent.
        if !(r.is_finite() && r > 1e-13 * r0) {
            return Err(j);
        }
        for k in 0..N {
            y[cj + k] /= r;
        }
        logs[j] += r.ln();
    }
    Ok(())
}

/// `points` evenly spaced values from `a` to `b` inclusive, `a < b`, `points >= 2`.
///
/// # Errors
/// [`AnalysisError::InvalidInput`] for a non-finite, empty or reversed range or fewer than two
/// points.
///
/// ```
/// let v = hunting_analysis::lyapunov::grid(10.0, 11.0, 5).unwrap();
/// assert_eq!(v, [10.0, 10.25, 10.5, 10.75, 11.0]);
/// assert!(hunting_analysis::lyapunov::grid(10.0, 11.0, 1).is_err());
/// ```
pub fn grid(a: f64, b: f64, points: usize) -> Result<Vec<f64>, AnalysisError> {
    InvalidInput::range("range", a, b, true)?;
    if points < 2 {
        return Err(InvalidInput::too_few("points", points, 2, " for a range"));
    }
    if points > 10_000_000 {
        return Err(InvalidInput::too_many("points", points, 10_000_000, ""));
    }
    let n = (points - 1) as f64;
    Ok((0..points)
        .map(|i| {
            if i + 1 == points {
                b
            } else {
                a + (b - a) * (i as f64 / n)
            }
        })
        .collect())
}

/// The spectrum at one value of a scan, or why it failed.
#[derive(Debug, Clone)]
pub struct ScanPoint<const N: usize> {
    /// The parameter value.
    pub value: f64,
    /// The spectrum, or the error at this value.
    pub outcome: Result<Spectrum<N>, AnalysisError>,
}

/// Progress of a scan, passed to the callback after every finished value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanProgress {
    /// Values finished so far.
    pub done: usize,
    /// Values in total.
    pub total: usize,
    /// The value just finished.
    pub value: f64,
}

/// The spectrum at every value of parameter `parameter` (e.g. `"V"`) in `values`, each from
/// `x0` with the settings `opts`, in parallel on the current rayon pool. Results are in the
/// order of `values` and do not depend on the number of threads; a value whose computation
/// fails gets its error in [`ScanPoint::outcome`] and the others go on. `progress` is called
/// (from worker threads) after every finished value.
///
/// # Errors
/// [`AnalysisError::InvalidInput`] for no values, a non-finite value or bad settings;
/// [`AnalysisError::Param`] for an unknown parameter name or a first value the model refuses.
pub fn lyapunov_scan<S, P, const N: usize, const D: usize>(
    model: &S,
    parameter: &str,
    values: &[f64],
    x0: [f64; N],
    opts: &LyapunovOptions,
    progress: P,
) -> Result<Vec<ScanPoint<N>>, AnalysisError>
where
    S: System<N> + Parametric + Clone + Sync,
    P: Fn(ScanProgress) + Sync,
{
    opts.validate()?;
    if values.is_empty() {
        return Err(InvalidInput::NoValues.into());
    }
    if let Some(v) = values.iter().find(|v| !v.is_finite()) {
        return Err(InvalidInput::value("scan value", *v, "", "finite"));
    }
    model.clone().set(parameter, values[0])?;
    let done = AtomicUsize::new(0);
    let total = values.len();
    Ok(values
        .par_iter()
        .map(|&value| {
            let mut m = model.clone();
            let outcome = m
                .set(parameter, value)
                .map_err(AnalysisError::from)
                .and_then(|()| spectrum::<S, N, D>(&m, x0, opts));
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            progress(ScanProgress {
                done: d,
                total,
                value,
            });
            ScanPoint { value, outcome }
        })
        .collect())
}

#[cfg(test)]
mod tests;
