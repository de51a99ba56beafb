//! Equilibria, their eigenvalues, and the Hopf point of the trivial solution.
//!
//! For an equilibrium `x*` of `x' = f(x; V)` the linear stability is decided by the eigenvalues
//! of the Jacobian `J(x*; V)` (computed here by nalgebra's real Schur decomposition). The
//! wheelset's trivial solution `x* = 0` (rolling along the centre line, Knudsen et al. 1992,
//! section 5) is asymptotically stable while `max Re lambda < 0`; it loses stability at the
//! speed where a complex pair `+- i omega` crosses the imaginary axis (a Hopf bifurcation),
//! and the bifurcating periodic solution starts with period `2 pi / omega`.
//!
//! The Schur decomposition is backward stable: the computed eigenvalues are the exact ones of
//! `J + E` with `|E|_F` of order `N eps |J|_F` ([`backward_error`]). Where `max Re lambda` is
//! within that bound of zero (e.g. at speeds so low that the creep terms, `~ 1/V`, swamp the
//! slow kinematic pair), the stability is not decided by the computed eigenvalues.
//!
//! [`locate_hopf`] brackets that speed by a scan and refines it by bisection on
//! `max Re lambda(V)` until the bracket is narrower than the requested tolerance (default
//! `1e-8` m/s) or than the spacing of `f64` there, and reports the transversality
//! `d Re lambda / dV` from a central difference.
//! The vector field of the wheelset is only `C^1` at `x = 0`, so super/subcriticality is not
//! decided here from a normal-form coefficient but from the computed periodic branch
//! (continuation module).

use hunting_models::Parametric;
use hunting_ode::System;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

use crate::AnalysisError;
use crate::error::{InvalidInput, NoHopf, NonFiniteMatrix};

/// An eigenvalue `re + i im`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Eigenvalue {
    /// Real part (1/s).
    pub re: f64,
    /// Imaginary part (rad/s).
    pub im: f64,
}

/// The Jacobian `J(x*)` of `sys` at `x`.
pub fn jacobian<S: System<N>, const N: usize>(sys: &S, x: &[f64; N]) -> [[f64; N]; N] {
    let mut jac = [[0.0; N]; N];
    sys.jacobian(0.0, x, &mut jac);
    jac
}

/// The eigenvalues of `J(x*)`, sorted by decreasing real part (then decreasing imaginary part);
/// an error if `J` has a non-finite entry.
pub fn eigenvalues<S: System<N>, const N: usize>(
    sys: &S,
    x: &[f64; N],
) -> Result<Vec<Eigenvalue>, AnalysisError> {
    matrix_eigenvalues(&jacobian(sys, x))
}

/// Eigenvalues of a small dense matrix, sorted by decreasing real part; an error (instead of
/// the endless QR iteration that non-finite entries cause) if an entry is NaN or infinite.
pub fn matrix_eigenvalues<const N: usize>(
    a: &[[f64; N]; N],
) -> Result<Vec<Eigenvalue>, AnalysisError> {
    if let Some((row, col)) = (0..N * N)
        .map(|k| (k / N, k % N))
        .find(|&(i, j)| !a[i][j].is_finite())
    {
        return Err(NonFiniteMatrix {
            row,
            col,
            value: a[row][col],
            at: None,
        }
        .into());
    }
    let m = DMatrix::from_fn(N, N, |i, j| a[i][j]);
    let mut ev: Vec<Eigenvalue> = m
        .complex_eigenvalues()
        .iter()
        .map(|c| Eigenvalue { re: c.re, im: c.im })
        .collect();
    ev.sort_by(|p, q| q.re.total_cmp(&p.re).then(q.im.total_cmp(&p.im)));
    Ok(ev)
}

/// The size of the backward error of [`matrix_eigenvalues`]: `N eps |a|_F`. The computed
/// eigenvalues are those of a matrix within about this distance of `a`, so a real part smaller
/// in magnitude than this (for a well-conditioned eigenvalue) has no sign.
pub fn backward_error<const N: usize>(a: &[[f64; N]; N]) -> f64 {
    let frobenius = a.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
    N as f64 * f64::EPSILON * frobenius
}

/// The largest real part of the eigenvalues of `J(x*)`.
pub fn spectral_abscissa<S: System<N>, const N: usize>(
    sys: &S,
    x: &[f64; N],
) -> Result<f64, AnalysisError> {
    Ok(eigenvalues(sys, x)?
        .first()
        .map_or(f64::NEG_INFINITY, |e| e.re))
}

/// A located Hopf point of an equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HopfPoint {
    /// Parameter name (e.g. `"V"`).
    pub parameter: String,
    /// Parameter value at the crossing.
    pub value: f64,
    /// Half-width of the final bracket: the error bound of `value`.
    pub bracket: f64,
    /// Imaginary part `omega` of the critical pair (rad/s).
    pub omega: f64,
    /// Period `2 pi / omega` of the bifurcating periodic solution (s).
    pub period: f64,
    /// Transversality `d Re lambda / d parameter` at the crossing.
    pub transversality: f64,
    /// All eigenvalues at the crossing.
    pub eigenvalues: Vec<Eigenvalue>,
}

/// Locates where the equilibrium `x` of `sys` loses stability as `parameter` goes from `from`
/// to `to`: a scan of `scan` points brackets the first sign change of the spectral abscissa,
/// bisection narrows the bracket to `tol`.
///
/// The wheelset of Knudsen et al. (1992) with the parameters of table 1 loses stability at
/// `V = 10.0504 m/s` (§5):
///
/// ```
/// use hunting_analysis::equilibrium::locate_hopf;
/// use hunting_models::{Params, Wheelset};
///
/// let w = Wheelset::new(Params::default()).unwrap();
/// let h = locate_hopf(&w, &[0.0; 4], "V", 5.0, 20.0, 1e-8).unwrap();
/// assert!((h.value - 10.0504).abs() < 1e-4 && h.bracket <= 1e-8);
/// assert!(h.omega > 0.0 && (h.period - 2.0 * std::f64::consts::PI / h.omega).abs() < 1e-12);
/// ```
///
/// # Errors
/// [`AnalysisError::InvalidInput`] for a bad range or tolerance, [`AnalysisError::NoHopf`]
/// when the equilibrium is unstable at `from`, stays stable up to `to` or loses stability
/// through a real eigenvalue, [`AnalysisError::NonFinite`] for a non-finite Jacobian.
pub fn locate_hopf<S, const N: usize>(
    sys: &S,
    x: &[f64; N],
    parameter: &str,
    from: f64,
    to: f64,
    tol: f64,
) -> Result<HopfPoint, AnalysisError>
where
    S: System<N> + Parametric + Clone,
{
    InvalidInput::range("search range", from, to, true)?;
    InvalidInput::require(tol > 0.0, "tolerance", tol, "", "positive")?;
    let mut model = sys.clone();
    let mut abscissa = |v: f64| -> Result<f64, AnalysisError> {
        model.set(parameter, v)?;
        spectral_abscissa(&model, x).map_err(|e| match e {
            AnalysisError::NonFinite(m) => NonFiniteMatrix {
                at: Some((parameter.to_string(), v)),
                ..m
            }
            .into(),
            other => other,
        })
    };
    let scan = 64;
    let mut a = from;
    let mut fa = abscissa(a)?;
    if fa == 0.0 {
        return Err(NoHopf::Undecided {
            parameter: parameter.to_string(),
            from,
        }
        .into());
    }
    if fa >= 0.0 {
        return Err(NoHopf::AlreadyUnstable {
            parameter: parameter.to_string(),
            from,
            abscissa: fa,
        }
        .into());
    }
    let mut bracket = None;
    for k in 1..=scan {
        let b = from + (to - from) * k as f64 / scan as f64;
        let fb = abscissa(b)?;
        if fb >= 0.0 {
            bracket = Some((a, b));
            break;
        }
        a = b;
        fa = fb;
    }
    let _ = fa;
    let (mut lo, mut hi) = bracket.ok_or_else(|| NoHopf::StaysStable {
        parameter: parameter.to_string(),
        from,
        to,
    })?;
    while hi - lo > 2.0 * tol {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            // Adjacent floating-point numbers: the bracket cannot narrow further.
            break;
        }
        if abscissa(mid)? < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let value = 0.5 * (lo + hi);
    let dv = 1e-6 * value.abs().max(1.0);
    let transversality = (abscissa(value + dv)? - abscissa(value - dv)?) / (2.0 * dv);
    model.set(parameter, value)?;
    let ev = eigenvalues(&model, x)?;
    let omega = ev.first().map_or(0.0, |e| e.im.abs());
    if omega == 0.0 {
        return Err(NoHopf::RealCrossing {
            parameter: parameter.to_string(),
            value,
        }
        .into());
    }
    Ok(HopfPoint {
        parameter: parameter.to_string(),
        value,
        bracket: 0.5 * (hi - lo),
        omega,
        period: 2.0 * std::f64::consts::PI / omega,
        transversality,
        eigenvalues: ev,
    })
}
