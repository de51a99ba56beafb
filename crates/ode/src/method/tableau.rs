//! Stage sums of explicit Runge-Kutta tableaux, shared by [`super::Dop853`] and
//! [`super::Verner65`]: the stage arguments `Y_i = x + h sum_{j<i} a_ij k_j`, the solution
//! `x1 = x + h sum_j b_j k_j` and the error sums `sum_j e_j k_j`.
//!
//! The stages are written out one by one ([`unrolled`]) rather than looped over: with the
//! stage index a constant, each stage sum has a constant length and constant coefficients,
//! so the compiler drops the tableau's zeros and unrolls it into straight-line code (DOP853's
//! stages 2-12 use 50 nonzero `a_ij` of 66). The sums are the same operations in the same
//! order as a loop over the stages would perform.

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
