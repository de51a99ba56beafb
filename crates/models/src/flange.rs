//! Flange contact laws: the lateral restoring force of the flanges.
//!
//! A [`FlangeLaw`] gives the flange force `F_T(x1)` on the wheelset, its derivative, and the
//! positions where the derivative jumps (the kinks), which the wheelset declares as switching
//! surfaces `x1 - kink_i = 0` so that the integrator restarts there.
//!
//! The default is [`DeadBandSpring`], eq (8) of Knudsen, Feldberg & True (1992): a stiff linear
//! spring with a dead band,
//!
//! ```text
//! F_T(x) = k0 (x - delta)   for  x > delta,
//!          0                for -delta <= x <= delta,
//!          k0 (x + delta)   for  x < -delta.
//! ```
//!
//! It is continuous (0 at both edges of the dead band) and odd; its derivative jumps from 0 to
//! `k0` at `|x| = delta`. On a kink the derivative returned is the dead-band value 0, the side
//! that eq (8)'s closed interval assigns to the point itself.
//!
//! A law is built from its own parameters, [`FlangeParams`] (`k0`, `delta`), so that every
//! vehicle applies the same code to each of its wheelsets; [`FlangeLaw::from_params`] reads
//! them from the wheelset's [`Params`].

use crate::params::Params;

/// The parameters a flange law is built from, independent of the vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlangeParams {
    /// Flange (rail) lateral stiffness `k0`, N/m.
    pub k0: f64,
    /// Flange clearance (dead band) `delta`, m.
    pub delta: f64,
}

/// A lateral flange force law `x1 -> F_T(x1)`.
///
/// Implementations must be odd (`F_T(-x) = -F_T(x)`) for the wheelset's [`crate::Symmetry`] to
/// hold, continuous everywhere, and smooth except at the [`FlangeLaw::kink`] positions.
pub trait FlangeLaw: Clone + core::fmt::Debug {
    /// Builds the law from its parameters. Called again whenever a parameter changes.
    fn from_flange_params(params: &FlangeParams) -> Self;

    /// Builds the law from the wheelset parameters: [`FlangeLaw::from_flange_params`] of
    /// [`Params::flange_params`] (`k0`, `delta`).
    fn from_params(params: &Params) -> Self {
        Self::from_flange_params(&params.flange_params())
    }

    /// The flange force `F_T(x)`, N, at lateral displacement `x`, m.
    fn force(&self, x: f64) -> f64;

    /// `dF_T / dx`, N/m, at `x` (on a kink: the value of a documented side).
    fn derivative(&self, x: f64) -> f64;

    /// Number of kinks.
    fn kink_count(&self) -> usize;

    /// Position of kink `i < kink_count()`, m.
    ///
    /// # Panics
    /// May panic if `i >= kink_count()` (a programmer error).
    fn kink(&self, i: usize) -> f64;

    /// Whether [`FlangeLaw::force_in_piece`] continues each smooth piece of the law beyond
    /// its kinks (default `false`: it is then [`FlangeLaw::force`]).
    fn continues_pieces(&self) -> bool {
        false
    }

    /// The force of the smooth piece named by `piece` (bit `i` set: the side `x > kink(i)`),
    /// continued smoothly beyond its kinks; equal to [`FlangeLaw::force`] on the piece itself.
    fn force_in_piece(&self, x: f64, _piece: u64) -> f64 {
        self.force(x)
    }

    /// The derivative of [`FlangeLaw::force_in_piece`].
    fn derivative_in_piece(&self, x: f64, _piece: u64) -> f64 {
        self.derivative(x)
    }
}

/// Eq (8): a linear spring of stiffness `k0` acting outside the dead band `|x| <= delta`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeadBandSpring {
    /// Flange stiffness `k0`, N/m.
    pub k0: f64,
    /// Dead band `delta`, m.
    pub delta: f64,
}

impl DeadBandSpring {
    /// The spring of stiffness `k0` (N/m) outside the dead band `|x| <= delta` (m).
    pub fn new(k0: f64, delta: f64) -> Self {
        Self { k0, delta }
    }
}

impl FlangeLaw for DeadBandSpring {
    fn from_flange_params(params: &FlangeParams) -> Self {
        Self::new(params.k0, params.delta)
    }

    #[inline]
    fn force(&self, x: f64) -> f64 {
        if x > self.delta {
            self.k0 * (x - self.delta)
        } else if x < -self.delta {
            self.k0 * (x + self.delta)
        } else {
            0.0
        }
    }

    #[inline]
    fn derivative(&self, x: f64) -> f64 {
        if x.abs() > self.delta { self.k0 } else { 0.0 }
    }

    fn kink_count(&self) -> usize {
        2
    }

    /// Kink 0 is at `+delta`, kink 1 at `-delta`.
    ///
    /// # Panics
    /// If `i >= 2`.
    #[inline]
    fn kink(&self, i: usize) -> f64 {
        match i {
            0 => self.delta,
            1 => -self.delta,
            _ => panic!("DeadBandSpring has kinks 0 and 1, not {i}"),
        }
    }

    /// The three pieces continue as straight lines: `k0 (x - delta)` (bit 0 set, `x > delta`),
    /// `k0 (x + delta)` (bit 1 clear, `x < -delta`), 0 (the dead band) otherwise.
    fn continues_pieces(&self) -> bool {
        true
    }

    #[inline]
    fn force_in_piece(&self, x: f64, piece: u64) -> f64 {
        if piece & 1 != 0 {
            self.k0 * (x - self.delta)
        } else if piece & 2 == 0 {
            self.k0 * (x + self.delta)
        } else {
            0.0
        }
    }

    #[inline]
    fn derivative_in_piece(&self, _x: f64, piece: u64) -> f64 {
        if piece & 1 != 0 || piece & 2 == 0 {
            self.k0
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn law() -> DeadBandSpring {
        DeadBandSpring::from_params(&Params::default())
    }

    #[test]
    fn table_values_and_kinks() {
        let f = law();
        assert_eq!((f.k0, f.delta), (14.60e6, 9.1e-3));
        assert_eq!(f.kink_count(), 2);
        assert_eq!((f.kink(0), f.kink(1)), (9.1e-3, -9.1e-3));
        assert_eq!(f.force(0.0), 0.0);
        assert_eq!(f.force(f.delta), 0.0);
        assert_eq!(f.force(-f.delta), 0.0);
        assert_eq!(f.derivative(f.delta), 0.0);
        assert!((f.force(0.01) - 14.60e6 * (0.01 - 9.1e-3)).abs() < 1e-6);
        assert_eq!(f.derivative(0.01), 14.60e6);
        assert_eq!(f.derivative(-0.01), 14.60e6);
    }

    #[test]
    fn continuous_at_both_kinks() {
        let f = law();
        for edge in [f.delta, -f.delta] {
            for k in 6..15 {
                let h = 10f64.powi(-k);
                let left = f.force(edge - h);
                let right = f.force(edge + h);
                // |F_T| <= k0 h on both sides (up to the rounding of edge +- h): continuity
                // with the right modulus.
                let bound = f.k0 * (h + 2.0 * f64::EPSILON * f.delta);
                assert!(left.abs() <= bound, "{edge} {h}");
                assert!(right.abs() <= bound, "{edge} {h}");
                assert!((left - right).abs() <= bound);
            }
        }
    }

    #[test]
    fn pieces_agree_with_the_law_on_their_side() {
        let f = law();
        for k in -40..=40 {
            let x = 1e-3 * k as f64 * 0.5;
            let piece = u64::from(x > f.kink(0)) | (u64::from(x > f.kink(1)) << 1);
            assert_eq!(f.force_in_piece(x, piece), f.force(x), "{x}");
            assert_eq!(f.derivative_in_piece(x, piece), f.derivative(x), "{x}");
        }
        // Continued beyond the kinks: straight lines.
        assert_eq!(f.force_in_piece(0.0, 0b01), -f.k0 * f.delta);
        assert_eq!(f.force_in_piece(0.0, 0b00), f.k0 * f.delta);
        assert_eq!(f.force_in_piece(0.02, 0b10), 0.0);
    }

    proptest! {
        #[test]
        fn odd_and_derivative_consistent(x in -0.05f64..0.05) {
            let f = law();
            prop_assert_eq!(f.force(-x), -f.force(x));
            prop_assert_eq!(f.derivative(-x), f.derivative(x));
            let h = 1e-8;
            prop_assume!((x.abs() - f.delta).abs() > 2.0 * h);
            let fd = (f.force(x + h) - f.force(x - h)) / (2.0 * h);
            prop_assert!((fd - f.derivative(x)).abs() <= 1e-6 * f.k0);
        }
    }
}
