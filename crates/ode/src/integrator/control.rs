//! Step-size control (Hairer, Norsett & Wanner, *Solving ODEs I*, II.4).
//!
//! The elementary controller: after a step of size `h` with weighted error norm `err`,
//! `h_new = h min(5, max(0.2, 0.9 err^(-1/q)))`, with no growth (factor at most 1) right after a
//! rejection and `q` the method's [`Method::error_exponent`] (one more than the order of its
//! error estimator).
//!
//! The initial step follows Hairer's `hinit`: with the weighted RMS norms
//! `d0 = ||x0||`, `d1 = ||f(t0, x0)||`, a trial `h0 = 0.01 d0 / d1` (`1e-6` where either is
//! below `1e-5`), an explicit Euler step to `x0 + h0 f0` and `d2 = ||f(t0 + h0, x0 + h0 f0) -
//! f0|| / h0`, the first step is `min(100 h0, h1, h_max)` with
//! `h1 = (0.01 / max(d1, d2))^(1/q)` (or `max(1e-6, 1e-3 h0)` where both are at most `1e-15`).

use super::Integrator;
use crate::System;
use crate::method::Method;

impl<S: System<N>, M: Method<N>, const N: usize> Integrator<S, M, N> {
    pub(super) fn next_step_size(&self, h: f64, err: f64, rejected: bool) -> f64 {
        let q = self.method.error_exponent();
        let fac = if err.is_finite() && err > 0.0 {
            0.9 * inverse_root(err, q)
        } else if err == 0.0 {
            5.0
        } else {
            0.2
        };
        let upper = if rejected { 1.0 } else { 5.0 };
        h * fac.clamp(0.2, upper)
    }

    /// Hairer's initial step-size selection (*Solving ODEs I*, II.4).
    pub(super) fn initial_step(&mut self) -> f64 {
        let tol = self.opts.tol;
        let sc = |i: usize, x: &[f64; N]| tol.atol + tol.rtol * x[i].abs();
        let norm = |v: &[f64; N], x: &[f64; N]| {
            ((0..N).map(|i| (v[i] / sc(i, x)).powi(2)).sum::<f64>() / N as f64).sqrt()
        };
        let d0 = norm(&self.x, &self.x);
        let d1 = norm(&self.fx, &self.x);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let mut x1 = self.x;
        for i in 0..N {
            x1[i] += h0 * self.fx[i];
        }
        let mut f1 = [0.0; N];
        self.sys.rhs(self.t + h0, &x1, &mut f1);
        self.stats.driver_rhs += 1;
        let mut df = [0.0; N];
        for i in 0..N {
            df[i] = f1[i] - self.fx[i];
        }
        let d2 = norm(&df, &self.x) / h0;
        let q = self.method.error_exponent();
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / q)
        };
        (100.0 * h0).min(h1).min(self.opts.h_max)
    }
}

/// `err^(-1/q)`, by square (and cube) roots for the exponents of the methods here (several
/// times cheaper than `powf`, equal to it up to roundings).
#[inline]
fn inverse_root(err: f64, q: f64) -> f64 {
    let r = if q == 8.0 {
        err.sqrt().sqrt().sqrt()
    } else if q == 6.0 {
        err.sqrt().cbrt()
    } else if q == 4.0 {
        err.sqrt().sqrt()
    } else {
        return err.powf(-1.0 / q);
    };
    1.0 / r
}
