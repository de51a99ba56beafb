//! Stage sums of explicit Runge-Kutta tableaux, shared by [`super::Dop853`] and
//! [`super::Verner65`]: the stage arguments `Y_i = x + h sum_{j<i} a_ij k_j`, the solution
//! `x1 = x + h sum_j b_j k_j` and the error sums `sum_j e_j k_j`.
//!
//! The stages are written out one by one ([`unrolled`]) rather than looped over: with the
//! stage index a constant, each stage sum has a constant length and constant coefficients,
//! so the compiler drops the tableau's zeros and unrolls it into straight-line code (DOP853's
//! stages 2-12 use 50 nonzero `a_ij` of 66). The sums are the same operations in the same
//! order as a loop over the stages would perform. Each sum runs over the components innermost
//! (contiguous `[f64; N]` rows, so it vectorises) and skips the tableau's zeros; a stage is
//! evaluated into its row of the stage array in place ([`stage`]). DOP853's two error norms
//! share one weight vector ([`norm_pair`]). All of these keep every component's additions in
//! the order of the plain loops, so the results are the same bit for bit (dropping a zero
//! coefficient is exact for finite stages: a sum started at `+0` never becomes `-0`, and adding
//! `+-0` leaves any other value as it is).
//!
//! [`LastStep`] is the bookkeeping both pairs keep of their last attempted step: its start
//! `(t0, x0)`, size `h` and end `x1`, the stiffness estimate `h ||f(Y_a) - f(Y_b)|| /
//! ||Y_a - Y_b||` over two stages of equal abscissa (Hairer & Wanner, *Solving ODEs II*, IV.2),
//! and the end points `theta = 0` (no step yet) and `theta = 1` at which the dense output
//! returns the stored states exactly.

use super::{Attempt, AttemptFailure, Evaluations};
use crate::{System, Tolerances};

/// Expands `$body` once for each stage index listed, with `$i` bound to it as a constant.
macro_rules! unrolled {
    ($i:ident in [$($n:literal)*] $body:block) => {
        $( { let $i: usize = $n; $body } )*
    };
}
pub(super) use unrolled;

/// `x + h sum_j a[j] k[j]`, accumulated as `x + sum_j (h a[j]) k[j]` in increasing `j`: when
/// the last stage arrives, only one product and one addition remain to be done.
#[inline(always)]
pub(super) fn combine<const N: usize>(x: &[f64; N], h: f64, a: &[f64], k: &[[f64; N]]) -> [f64; N] {
    let mut y = *x;
    for (&aj, kj) in a.iter().zip(k) {
        if aj != 0.0 {
            let w = h * aj;
            for n in 0..N {
                y[n] += w * kj[n];
            }
        }
    }
    y
}

/// Stage `i = a.len()` of an explicit tableau in place: `Y_i = x + h sum_{j<i} a[j] k[j]`
/// ([`combine`]), then `k[i] = f(t + c h, Y_i)`, written into `k[i]` after zeroing it (the
/// right-hand side sees the zeroed array it would see in a fresh one). Returns `Y_i`.
#[inline(always)]
pub(super) fn stage<const N: usize, S: System<N>>(
    sys: &S,
    (t, c, h): (f64, f64, f64),
    x: &[f64; N],
    a: &[f64],
    k: &mut [[f64; N]],
) -> [f64; N] {
    let (done, rest) = k.split_at_mut(a.len());
    let y = combine(x, h, a, done);
    let ki = &mut rest[0];
    *ki = [0.0; N];
    sys.rhs(t + c * h, &y, ki);
    y
}

/// `[tol.norm(e1, x0, x1), tol.norm(e2, x0, x1)]` ([`Tolerances::norm`]) with the weights
/// `atol + rtol max(|x0_i|, |x1_i|)` computed once: the componentwise quotients first (they
/// vectorise), then the two sums of squares in increasing `i`, as there (the same results bit
/// for bit).
#[inline(always)]
pub(super) fn norm_pair<const N: usize>(
    tol: &Tolerances,
    (e1, e2): (&[f64; N], &[f64; N]),
    x0: &[f64; N],
    x1: &[f64; N],
) -> [f64; 2] {
    let mut r1 = [0.0; N];
    let mut r2 = [0.0; N];
    for i in 0..N {
        let sc = tol.atol + tol.rtol * x0[i].abs().max(x1[i].abs());
        r1[i] = e1[i] / sc;
        r2[i] = e2[i] / sc;
    }
    let (mut s1, mut s2) = (0.0, 0.0);
    for i in 0..N {
        s1 += r1[i] * r1[i];
        s2 += r2[i] * r2[i];
    }
    [(s1 / N as f64).sqrt(), (s2 / N as f64).sqrt()]
}

/// `sum_j a[j] k[j]`, stage by stage over the components (contiguous, so the additions
/// vectorise), skipping the tableau's zeros; the same sums in the same order as a loop over
/// all `j` per component.
#[inline]
pub(super) fn weighted_sum<const N: usize>(a: &[f64], k: &[[f64; N]]) -> [f64; N] {
    let mut s = [0.0; N];
    for (&aj, kj) in a.iter().zip(k) {
        if aj != 0.0 {
            for n in 0..N {
                s[n] += aj * kj[n];
            }
        }
    }
    s
}

/// Euclidean distance of two states.
#[inline]
pub(super) fn dist<const N: usize>(u: &[f64; N], v: &[f64; N]) -> f64 {
    let mut s = 0.0;
    for n in 0..N {
        let d = u[n] - v[n];
        s += d * d;
    }
    s.sqrt()
}

/// The last attempted step of an explicit pair, shared by [`super::Dop853`] and
/// [`super::Verner65`].
#[derive(Debug, Clone)]
pub(super) struct LastStep<const N: usize> {
    /// Start and end state.
    pub x0: [f64; N],
    pub x1: [f64; N],
    /// Start time and size.
    pub t0: f64,
    pub h: f64,
    /// Whether an attempt has been made since construction or the last reset.
    pub have_step: bool,
    /// Whether the dense-output coefficients belong to this step.
    pub dense_ready: bool,
    /// `h rho` estimate of this step.
    pub stiffness: Option<f64>,
    /// Right-hand-side evaluations so far.
    pub evals: Evaluations,
}

impl<const N: usize> LastStep<N> {
    /// No step yet, zeroed counters.
    pub fn new() -> Self {
        Self {
            x0: [0.0; N],
            x1: [0.0; N],
            t0: 0.0,
            h: 0.0,
            have_step: false,
            dense_ready: false,
            stiffness: None,
            evals: Evaluations::default(),
        }
    }

    /// Starts an attempt of size `h` from `(t, x)`.
    #[inline(always)]
    pub fn begin(&mut self, t: f64, x: &[f64; N], h: f64) {
        self.have_step = true;
        self.dense_ready = false;
        self.stiffness = None;
        self.x0 = *x;
        self.t0 = t;
        self.h = h;
    }

    /// Ends the attempt at `x1` with `f1 = f(t + h, x1)` and the error norm `error`:
    /// [`AttemptFailure::NonFinite`] unless `error`, `x1`, `f1` are finite and `finite` holds;
    /// otherwise records the stiffness estimate `|h| ||fa - fb|| / ||ya - yb||` (when the
    /// denominator is positive and the quotient finite).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn finish(
        &mut self,
        x1: [f64; N],
        f1: [f64; N],
        error: f64,
        finite: bool,
        (fa, fb): (&[f64; N], &[f64; N]),
        (ya, yb): (&[f64; N], &[f64; N]),
    ) -> Result<Attempt<N>, AttemptFailure> {
        self.x1 = x1;
        if !error.is_finite() || !finite || x1.iter().chain(f1.iter()).any(|v| !v.is_finite()) {
            return Err(AttemptFailure::NonFinite);
        }
        let den = dist(ya, yb);
        if den > 0.0 {
            let est = self.h.abs() * dist(fa, fb) / den;
            if est.is_finite() {
                self.stiffness = Some(est);
            }
        }
        Ok(Attempt { x1, f1, error })
    }

    /// Component `n` of the cubic Hermite interpolant of `x0, f0, x1, f1` at `theta` (`f0`, `f1`
    /// component `n` of the end slopes): `x0 + s (d + (1 - s) (a + s b))` with `s = theta`,
    /// `d = x1 - x0`, `a = h f0 - d`, `b = d - h f1 - a`.
    #[inline(always)]
    pub fn hermite(&self, theta: f64, n: usize, f0: f64, f1: f64) -> f64 {
        let (s, s1) = (theta, 1.0 - theta);
        let d = self.x1[n] - self.x0[n];
        let a = self.h * f0 - d;
        let b = d - self.h * f1 - a;
        self.x0[n] + s * (d + s1 * (a + s * b))
    }

    /// Whether [`super::Method::prepare_dense`] has work to do.
    #[inline(always)]
    pub fn needs_dense(&self) -> bool {
        self.have_step && !self.dense_ready
    }

    /// The dense output where it is a stored state: `x0` before any step, `x1` at `theta = 1`.
    #[inline(always)]
    pub fn endpoint(&self, theta: f64) -> Option<&[f64; N]> {
        if !self.have_step {
            Some(&self.x0)
        } else if theta == 1.0 {
            Some(&self.x1)
        } else {
            None
        }
    }

    /// A step of size `h = 1` from `x0 = 0` ending at `x1 = (b, 0, ...)`, for reading the dense
    /// weights off an implementation in tests.
    #[cfg(test)]
    pub fn unit_step(&mut self, b: &[f64]) {
        self.have_step = true;
        self.h = 1.0;
        self.x1[..b.len()].copy_from_slice(b);
    }

    /// Forgets the last step (the counters stay).
    pub fn reset(&mut self) {
        self.have_step = false;
        self.dense_ready = false;
        self.stiffness = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic values of mixed sign and magnitude (a linear congruential sequence).
    fn values<const N: usize>(seed: u64) -> [f64; N] {
        let mut s = seed;
        std::array::from_fn(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi((s % 7) as i32 - 3)
        })
    }

    #[test]
    fn norm_pair_is_two_norms_bit_for_bit() {
        let tol = Tolerances::new(1e-8, 1e-11);
        for seed in 0..50 {
            let (e1, e2) = (values::<14>(seed), values::<14>(seed + 100));
            let (x0, x1) = (values::<14>(seed + 200), values::<14>(seed + 300));
            let [n1, n2] = norm_pair(&tol, (&e1, &e2), &x0, &x1);
            assert_eq!(n1.to_bits(), tol.norm(&e1, &x0, &x1).to_bits());
            assert_eq!(n2.to_bits(), tol.norm(&e2, &x0, &x1).to_bits());
        }
    }

    /// `x' = -x` componentwise, writing only the components it is given (so a stale `k[i]`
    /// would show).
    struct Decay;
    impl System<3> for Decay {
        fn rhs(&self, _t: f64, x: &[f64; 3], dx: &mut [f64; 3]) {
            for (d, v) in dx.iter_mut().zip(x) {
                *d += -v;
            }
        }
    }

    #[test]
    fn stage_writes_a_fresh_stage_and_returns_its_argument() {
        let x = [1.0, -2.0, 0.5];
        let mut k = [[0.3, 0.1, -0.2], [7.0, 7.0, 7.0], [9.0; 3]];
        let a = [0.25, 0.0];
        let y = stage(&Decay, (0.0, 0.25, 0.1), &x, &a, &mut k[..]);
        assert_eq!(y, combine(&x, 0.1, &a, &k[..2]));
        assert_eq!(k[2], [-y[0], -y[1], -y[2]]);
        assert_eq!(k[1], [7.0; 3]);
    }
}
