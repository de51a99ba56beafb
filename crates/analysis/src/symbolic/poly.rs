//! The characteristic polynomial `p(x) = det(xI - A)` of a transition matrix (integer
//! coefficients from Newton's identities on the traces) and the trace recursion that
//! Cayley-Hamilton gives (module docs of [`crate::symbolic`]).

use std::fmt;

use num_bigint::{BigInt, BigUint};

/// The characteristic polynomial `det(xI - A) = sum_{i=0}^{n} c_i x^(n-i)`, `c_0 = 1`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CharPoly {
    /// `c_0 = 1, c_1, ..., c_n`.
    pub coefficients: Vec<BigInt>,
}

impl CharPoly {
    /// The degree `n`.
    pub fn degree(&self) -> usize {
        self.coefficients.len() - 1
    }

    /// Multiplicity `m` of the root 0 (number of trailing zero coefficients).
    pub fn zero_root_multiplicity(&self) -> usize {
        self.coefficients
            .iter()
            .rev()
            .take_while(|c| **c == BigInt::ZERO)
            .count()
    }

    /// The value at `x` in `f64` (Horner; coefficients rounded to `f64`).
    pub fn evaluate(&self, x: f64) -> f64 {
        self.coefficients
            .iter()
            .fold(0.0, |acc, c| acc * x + bigint_to_f64(c))
    }

    /// The trace recursion implied by Cayley-Hamilton (see the module docs).
    pub fn recursion(&self) -> TraceRecursion {
        let d = self.degree() - self.zero_root_multiplicity();
        TraceRecursion {
            coefficients: self.coefficients[1..=d].iter().map(|c| -c).collect(),
            valid_from: d + 1,
        }
    }
}

pub(super) fn bigint_to_f64(c: &BigInt) -> f64 {
    match i128::try_from(c) {
        Ok(v) => v as f64,
        Err(_) => c.to_string().parse().unwrap_or(f64::NAN),
    }
}

/// Writes `coef * term` as the next term of a sum (`first` for the leading term).
fn write_term(f: &mut fmt::Formatter<'_>, first: bool, coef: &BigInt, term: &str) -> fmt::Result {
    let negative = *coef < BigInt::ZERO;
    let magnitude = coef.magnitude();
    match (first, negative) {
        (true, true) => f.write_str("-")?,
        (true, false) => {}
        (false, true) => f.write_str(" - ")?,
        (false, false) => f.write_str(" + ")?,
    }
    if term.is_empty() {
        write!(f, "{magnitude}")
    } else if *magnitude == BigUint::from(1u8) {
        f.write_str(term)
    } else {
        write!(f, "{magnitude}{term}")
    }
}

impl fmt::Display for CharPoly {
    /// As the paper would write it, e.g. `x^5 - 3x^4 + x^3 - 3x^2 + x`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.degree();
        let mut first = true;
        for (i, c) in self.coefficients.iter().enumerate() {
            if *c == BigInt::ZERO {
                continue;
            }
            let term = match n - i {
                0 => String::new(),
                1 => "x".to_string(),
                p => format!("x^{p}"),
            };
            write_term(f, first, c, &term)?;
            first = false;
        }
        Ok(())
    }
}

/// `tr(A^k) = sum_{i=1}^{d} a_i tr(A^(k-i))` for `k >= valid_from = d + 1`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TraceRecursion {
    /// `a_1, ..., a_d` (`a_i = -c_i`).
    pub coefficients: Vec<BigInt>,
    /// The smallest `k` for which the recursion holds (`d + 1`).
    pub valid_from: usize,
}

impl TraceRecursion {
    /// The order `d` of the recursion.
    pub fn order(&self) -> usize {
        self.coefficients.len()
    }

    /// The next trace from the `d` previous ones, `previous = [tr(A^(k-d)), ..., tr(A^(k-1))]`;
    /// `None` if `previous` does not have length `d`.
    pub fn next(&self, previous: &[BigInt]) -> Option<BigInt> {
        let d = self.order();
        if previous.len() != d {
            return None;
        }
        let mut s = BigInt::ZERO;
        for (i, a) in self.coefficients.iter().enumerate() {
            s += a * &previous[d - 1 - i];
        }
        Some(s)
    }
}

impl fmt::Display for TraceRecursion {
    /// As the paper writes it, e.g.
    /// `tr(A^k) = 3 tr(A^{k-1}) - tr(A^{k-2}) + 3 tr(A^{k-3}) - tr(A^{k-4}), k > 4`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("tr(A^k) = ")?;
        let mut first = true;
        for (i, a) in self.coefficients.iter().enumerate() {
            if *a == BigInt::ZERO {
                continue;
            }
            let magnitude_one = *a.magnitude() == BigUint::from(1u8);
            let term = if magnitude_one {
                format!("tr(A^{{k-{}}})", i + 1)
            } else {
                format!(" tr(A^{{k-{}}})", i + 1)
            };
            write_term(f, first, a, &term)?;
            first = false;
        }
        if first {
            f.write_str("0")?;
        }
        write!(f, ", k > {}", self.valid_from - 1)
    }
}
