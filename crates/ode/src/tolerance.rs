//! Error tolerances and the weighted RMS norm used by every step-size controller.
//!
//! For a local error estimate `e` of a step from `x0` to `x1` the norm is
//! `||e|| = sqrt( (1/N) sum_i (e_i / (atol + rtol max(|x0_i|, |x1_i|)))^2 )`;
//! a step is accepted when `||e|| <= 1` (Hairer, Norsett & Wanner, *Solving ODEs I*, II.4).

use serde::{Deserialize, Serialize};

/// Relative and absolute tolerance, applied componentwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    /// Relative tolerance (dimensionless).
    pub rtol: f64,
    /// Absolute tolerance (in the units of the state).
    pub atol: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-12,
        }
    }
}

impl Tolerances {
    /// Tolerances with the given relative and absolute parts.
    pub fn new(rtol: f64, atol: f64) -> Self {
        Self { rtol, atol }
    }

    /// Whether a step controller can work to these tolerances: both finite and not negative,
    /// not both zero, and `rtol < 1` (at `rtol >= 1` a step may be wrong by as much as the
    /// solution itself, and the controller's steps are set by whatever bounds the error
    /// estimate, not by accuracy: slow and meaningless).
    pub fn is_usable(&self) -> bool {
        self.rtol.is_finite()
            && self.atol.is_finite()
            && self.rtol >= 0.0
            && self.atol >= 0.0
            && self.rtol + self.atol > 0.0
            && self.rtol < 1.0
    }

    /// Weighted RMS norm of the error `err` of a step from `x0` to `x1`.
    #[inline]
    pub fn norm<const N: usize>(&self, err: &[f64; N], x0: &[f64; N], x1: &[f64; N]) -> f64 {
        let mut s = 0.0;
        for i in 0..N {
            let sc = self.atol + self.rtol * x0[i].abs().max(x1[i].abs());
            let r = err[i] / sc;
            s += r * r;
        }
        (s / N as f64).sqrt()
    }
}
