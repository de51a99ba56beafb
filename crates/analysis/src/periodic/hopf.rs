//! The start of a periodic branch at a Hopf point (Knudsen et al. 1992, section 5): the
//! critical eigenvector `v = a + i b` of the Jacobian `J` for the eigenvalue `i omega` and
//! the small-amplitude orbit `x(t) = A (a cos wt - b sin wt)` of the linearisation.

use nalgebra::DMatrix;

/// The critical eigenvector `v = a + i b` of `J` for the eigenvalue `i omega`, from the null
/// space of `[[J, omega I], [-omega I, J]]` (`J a + omega b = 0`, `J b - omega a = 0`).
pub fn critical_eigenvector<const N: usize>(
    jac: &[[f64; N]; N],
    omega: f64,
) -> ([f64; N], [f64; N]) {
    let big = DMatrix::from_fn(2 * N, 2 * N, |i, j| {
        let (bi, bj) = (i / N, j / N);
        let (ii, jj) = (i % N, j % N);
        match (bi, bj) {
            (0, 0) | (1, 1) => jac[ii][jj],
            (0, 1) => {
                if ii == jj {
                    omega
                } else {
                    0.0
                }
            }
            _ => {
                if ii == jj {
                    -omega
                } else {
                    0.0
                }
            }
        }
    });
    let svd = big.svd(false, true);
    let vt = svd.v_t.expect("requested");
    let (k, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))
        .expect("non-empty");
    let mut a = [0.0; N];
    let mut b = [0.0; N];
    for i in 0..N {
        a[i] = vt[(k, i)];
        b[i] = vt[(k, N + i)];
    }
    (a, b)
}

/// The small-amplitude orbit of the linearisation at a Hopf point: `x(t) = A (a cos wt - b
/// sin wt)` with the phase chosen so that component `amp` is at its maximum `amplitude` at
/// `t = 0` (so `b[amp] = 0`). Returns `(a, b)` scaled to that amplitude.
pub fn hopf_orbit<const N: usize>(
    jac: &[[f64; N]; N],
    omega: f64,
    amp: usize,
    amplitude: f64,
) -> ([f64; N], [f64; N]) {
    let (a, b) = critical_eigenvector(jac, omega);
    // v e^{-i theta} with theta = arg(v_amp): the amp component becomes real positive.
    let theta = b[amp].atan2(a[amp]);
    let r = a[amp].hypot(b[amp]).max(f64::MIN_POSITIVE);
    let (c, s) = (theta.cos(), theta.sin());
    let mut ar = [0.0; N];
    let mut br = [0.0; N];
    for i in 0..N {
        // (a + i b)(c - i s) = (a c + b s) + i (b c - a s)
        ar[i] = (a[i] * c + b[i] * s) * amplitude / r;
        br[i] = (b[i] * c - a[i] * s) * amplitude / r;
    }
    (ar, br)
}
