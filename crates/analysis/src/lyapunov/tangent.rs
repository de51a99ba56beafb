//! The two integrations of a Lyapunov spectrum as observers of the crate's one step loop
//! ([`crate::flow::drive`]): the transient of the state alone ([`Transient`]), then the state
//! with the fundamental matrix, `x' = f(x)`, `Phi' = J(x) Phi` ([`Tangent`]), in phases: the
//! alignment, then `K` segments of the averaging time. Within a phase the columns of `Phi` are
//! re-orthonormalised at least every `interval`, when a column norm leaves
//! `[1/growth, growth]`, and at the phase's end, accumulating `ln R_ii`; the divergence
//! `tr J` is integrated by Simpson's rule on every accepted step (see the parent module).

use hunting_ode::{Integrator, Method, NoEvent, StepOutcome, System};

use super::{LyapunovOptions, Spectrum, cross_imminent_surface, reorthonormalise};
use crate::AnalysisError;
use crate::error::InvalidInput;
use crate::flow::Observer;

/// Integrates the state alone to `t_end`; the end state and the number of accepted steps.
pub(super) struct Transient {
    t_end: f64,
    reached: bool,
}

impl Transient {
    /// A transient up to `t_end`.
    pub(super) fn to(t_end: f64) -> Self {
        Self {
            t_end,
            reached: false,
        }
    }
}

impl<const N: usize> Observer<N, NoEvent> for Transient {
    type Output = ([f64; N], u64);

    fn target(&mut self, _t: f64) -> Result<Option<f64>, AnalysisError> {
        Ok((!self.reached).then_some(self.t_end))
    }

    fn on_step<S: System<N>, M: Method<N>>(
        &mut self,
        _it: &mut Integrator<S, M, N>,
        outcome: &StepOutcome<N>,
    ) -> Result<(), AnalysisError> {
        self.reached = matches!(outcome, StepOutcome::Reached);
        Ok(())
    }

    fn finish<S: System<N>, M: Method<N>>(
        self,
        it: &Integrator<S, M, N>,
    ) -> Result<([f64; N], u64), AnalysisError> {
        Ok((*it.x(), it.stats().accepted))
    }
}

/// Running sums of one phase (alignment or a segment).
#[derive(Clone, Copy)]
struct Sums<const N: usize> {
    logs: [f64; N],
    divergence: f64,
}

impl<const N: usize> Sums<N> {
    const ZERO: Self = Self {
        logs: [0.0; N],
        divergence: 0.0,
    };
}

/// The state of the quadrature of `tr J` at the end of the last step.
struct Quad<const N: usize> {
    t: f64,
    x: [f64; N],
    f: [f64; N],
    trace: f64,
}

/// Integrates state and tangent dynamics (state `y = (x, Phi)` of size `D = N (N + 1)`) with
/// re-orthonormalisation, phase by phase; the spectrum.
pub(super) struct Tangent<'a, S, const N: usize> {
    sys: &'a S,
    cfg: &'a LyapunovOptions,
    start_state: [f64; N],
    transient_steps: u64,
    quad: Quad<N>,
    reorth: u64,
    nudges: u64,
    /// The phase under way: `None` the alignment, `Some(s)` segment `s`.
    phase: Option<usize>,
    /// End time of the phase.
    phase_end: f64,
    /// The phase's sums so far.
    sums: Sums<N>,
    /// Time of the last re-orthonormalisation.
    t_qr: f64,
    /// The target of the step under way (a re-orthonormalisation time).
    target: f64,
    /// Start of the averaging, and of the segment under way.
    t_avg: f64,
    t_start: f64,
    segments: Vec<[f64; N]>,
    segment_divergence: Vec<f64>,
}

impl<'a, S: System<N>, const N: usize> Tangent<'a, S, N> {
    /// The tangent dynamics from `x` at `t0` (after a transient of `transient_steps` steps):
    /// the alignment first (over no time when `cfg.align` is zero).
    pub(super) fn new(
        sys: &'a S,
        x: [f64; N],
        t0: f64,
        cfg: &'a LyapunovOptions,
        transient_steps: u64,
    ) -> Self {
        Self {
            sys,
            cfg,
            start_state: x,
            transient_steps,
            quad: Quad {
                t: t0,
                x,
                f: rhs(sys, t0, &x),
                trace: trace(sys, t0, &x),
            },
            reorth: 0,
            nudges: 0,
            phase: None,
            phase_end: t0 + cfg.align,
            sums: Sums::ZERO,
            t_qr: t0,
            target: t0,
            t_avg: t0,
            t_start: t0,
            segments: Vec::with_capacity(cfg.segments),
            segment_divergence: Vec::with_capacity(cfg.segments),
        }
    }

    /// End time of segment `s`.
    fn segment_end(&self, s: usize) -> f64 {
        if s + 1 == self.cfg.segments {
            self.t_avg + self.cfg.duration
        } else {
            self.t_avg + (s + 1) as f64 * self.cfg.segment_length()
        }
    }

    /// Ends the phase under way at time `t` (its sums discarded for the alignment, a
    /// segment's exponents and divergence recorded) and starts the next; `false` after the
    /// last segment.
    fn next_phase(&mut self, t: f64) -> bool {
        let s = match self.phase {
            None => {
                self.t_avg = t;
                self.t_start = t;
                0
            }
            Some(s) => {
                let len = self.phase_end - self.t_start;
                let mut lam = [0.0; N];
                for i in 0..N {
                    lam[i] = self.sums.logs[i] / len;
                }
                self.segments.push(lam);
                self.segment_divergence.push(self.sums.divergence / len);
                self.t_start = self.phase_end;
                if s + 1 == self.cfg.segments {
                    return false;
                }
                s + 1
            }
        };
        self.phase = Some(s);
        self.phase_end = self.segment_end(s);
        self.sums = Sums::ZERO;
        self.t_qr = t;
        true
    }

    /// Simpson's rule for `tr J` on the accepted step ending at `(t1, x1)`, the midpoint from
    /// the cubic Hermite interpolant through `(x0, f0, x1, f1)`.
    fn quadrature(&mut self, t1: f64, x1: [f64; N]) {
        let sys = self.sys;
        let quad = &self.quad;
        let f1 = rhs(sys, t1, &x1);
        let tr1 = trace(sys, t1, &x1);
        let h = t1 - quad.t;
        if h > 0.0 {
            let mut xm = [0.0; N];
            for i in 0..N {
                xm[i] = 0.5 * (quad.x[i] + x1[i]) + 0.125 * h * (quad.f[i] - f1[i]);
            }
            let trm = trace(sys, quad.t + 0.5 * h, &xm);
            self.sums.divergence += h / 6.0 * (quad.trace + 4.0 * trm + tr1);
        }
        self.quad = Quad {
            t: t1,
            x: x1,
            f: f1,
            trace: tr1,
        };
    }

    /// Whether the squared norm of a column of `Phi` in `y` lies outside
    /// `[1/growth^2, growth^2]`.
    fn out_of_range<const D: usize>(&self, y: &[f64; D]) -> bool {
        let g2 = self.cfg.growth * self.cfg.growth;
        let (hi, lo) = (g2, 1.0 / g2);
        (0..N).any(|j| {
            let n2: f64 = y[N + j * N..N + (j + 1) * N].iter().map(|v| v * v).sum();
            !(lo..=hi).contains(&n2)
        })
    }
}

impl<S: System<N>, const N: usize, const D: usize> Observer<D, NoEvent> for Tangent<'_, S, N> {
    type Output = Spectrum<N>;

    /// The next re-orthonormalisation time of the phase under way, after ending the phases
    /// that `t` has reached.
    fn target(&mut self, t: f64) -> Result<Option<f64>, AnalysisError> {
        while t >= self.phase_end {
            if !self.next_phase(t) {
                return Ok(None);
            }
        }
        self.target = qr_target(self.t_qr, self.cfg.interval, self.phase_end);
        if self.target <= t {
            return Err(InvalidInput::TimeResolution {
                interval: self.cfg.interval,
                t,
            }
            .into());
        }
        Ok(Some(self.target))
    }

    /// The quadrature of the step, a surface crossed by hand where the step ended on or just
    /// before one, and the re-orthonormalisation when due.
    fn on_step<Sys: System<D>, M: Method<D>>(
        &mut self,
        it: &mut Integrator<Sys, M, D>,
        outcome: &StepOutcome<D>,
    ) -> Result<(), AnalysisError> {
        let mut t1 = it.t();
        let mut y = *it.x();
        let nudged = cross_imminent_surface(self.sys, &mut t1, &mut y);
        let mut x1 = [0.0; N];
        x1.copy_from_slice(&y[..N]);
        self.quadrature(t1, x1);
        let reached = matches!(outcome, StepOutcome::Reached) || t1 >= self.target;
        let due = reached || self.out_of_range(&y);
        if nudged {
            self.nudges += 1;
            if !due {
                it.restart(t1, y)?;
            }
        }
        if due {
            reorthonormalise::<N, D>(&mut y, &mut self.sums.logs).map_err(|j| {
                AnalysisError::from(InvalidInput::DependentTangent {
                    vector: j + 1,
                    t: t1,
                })
            })?;
            it.restart(t1, y)?;
            self.reorth += 1;
            self.t_qr = t1;
        }
        Ok(())
    }

    fn finish<Sys: System<D>, M: Method<D>>(
        self,
        it: &Integrator<Sys, M, D>,
    ) -> Result<Spectrum<N>, AnalysisError> {
        let kf = self.cfg.segments as f64;
        let mut exponents = [0.0; N];
        let mut stderr = [0.0; N];
        for i in 0..N {
            let segments = &self.segments;
            let mean = segments.iter().map(|s| s[i]).sum::<f64>() / kf;
            let var = segments.iter().map(|s| (s[i] - mean).powi(2)).sum::<f64>() / (kf - 1.0);
            exponents[i] = mean;
            stderr[i] = (var / kf).sqrt();
        }
        let mean_divergence = self.segment_divergence.iter().sum::<f64>() / kf;
        let dvar = self
            .segment_divergence
            .iter()
            .map(|d| (d - mean_divergence).powi(2))
            .sum::<f64>()
            / (kf - 1.0);
        let mut final_state = [0.0; N];
        final_state.copy_from_slice(&it.x()[..N]);
        Ok(Spectrum {
            exponents,
            stderr,
            segments: self.segments,
            segment_divergence: self.segment_divergence,
            mean_divergence,
            divergence_stderr: (dvar / kf).sqrt(),
            averaging_time: self.cfg.duration,
            reorthonormalisations: self.reorth,
            surface_nudges: self.nudges,
            stats: it.stats(),
            transient_steps: self.transient_steps,
            start_state: self.start_state,
            final_state,
        })
    }
}

/// `f(t, x)` of the base system.
#[inline]
pub(super) fn rhs<S: System<N>, const N: usize>(sys: &S, t: f64, x: &[f64; N]) -> [f64; N] {
    let mut f = [0.0; N];
    sys.rhs(t, x, &mut f);
    f
}

/// The divergence `tr J(t, x)` of the base system.
#[inline]
fn trace<S: System<N>, const N: usize>(sys: &S, t: f64, x: &[f64; N]) -> f64 {
    let mut jac = [[0.0; N]; N];
    sys.jacobian(t, x, &mut jac);
    (0..N).map(|i| jac[i][i]).sum()
}

/// The next re-orthonormalisation time, `t_qr + interval`, at most `t_end`, and `t_end` itself
/// when it is only a sliver beyond: the interval times are sums that round, and a target a few
/// ulps short of `t_end` would leave a last step below the integrator's resolution
/// (`8 eps |t|`, a step-size underflow). The sliver is `1e-6 interval` or `64 eps |t_end|`,
/// whichever is larger; an interval stretched by that much changes nothing.
pub(super) fn qr_target(t_qr: f64, interval: f64, t_end: f64) -> f64 {
    let target = (t_qr + interval).min(t_end);
    let sliver = (1e-6 * interval).max(64.0 * f64::EPSILON * t_end.abs());
    if t_end - target <= sliver {
        t_end
    } else {
        target
    }
}
