//! Exact non-negative integers for the orbit counts of [`crate::symbolic`]: `tr(A^k)` grows
//! like `rho(A)^k`, beyond `u128` for the longer periods, so a count is a `u128` where it fits
//! and a [`BigUint`] beyond.

use std::cmp::Ordering;
use std::fmt;
use std::str::FromStr;

use num_bigint::BigUint;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Repr {
    Small(u128),
    /// Invariant: the value is larger than `u128::MAX`.
    Big(BigUint),
}

/// An exact non-negative integer: a `u128` where the value fits, a [`BigUint`] beyond.
///
/// Serialises as a decimal string (JSON numbers lose precision beyond 2^53).
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub struct Exact(Repr);

impl Exact {
    /// The value as an exact big integer.
    pub fn to_biguint(&self) -> BigUint {
        match &self.0 {
            Repr::Small(v) => BigUint::from(*v),
            Repr::Big(v) => v.clone(),
        }
    }

    /// The value as `u128`, or `None` when it does not fit.
    pub fn as_u128(&self) -> Option<u128> {
        match &self.0 {
            Repr::Small(v) => Some(*v),
            Repr::Big(_) => None,
        }
    }

    /// Whether the value fits in a `u128`.
    pub fn fits_u128(&self) -> bool {
        matches!(self.0, Repr::Small(_))
    }

    /// Number of significant bits (0 for zero).
    pub fn bits(&self) -> u64 {
        match &self.0 {
            Repr::Small(v) => u64::from(128 - v.leading_zeros()),
            Repr::Big(v) => v.bits(),
        }
    }

    /// Nearest `f64` (may be `inf` for astronomically large values).
    pub fn to_f64(&self) -> f64 {
        match &self.0 {
            Repr::Small(v) => *v as f64,
            Repr::Big(v) => v.to_string().parse().unwrap_or(f64::INFINITY),
        }
    }
}

impl From<BigUint> for Exact {
    fn from(v: BigUint) -> Self {
        match u128::try_from(&v) {
            Ok(s) => Exact(Repr::Small(s)),
            Err(_) => Exact(Repr::Big(v)),
        }
    }
}

impl From<u128> for Exact {
    fn from(v: u128) -> Self {
        Exact(Repr::Small(v))
    }
}

impl From<u64> for Exact {
    fn from(v: u64) -> Self {
        Exact(Repr::Small(u128::from(v)))
    }
}

impl From<Exact> for BigUint {
    fn from(v: Exact) -> Self {
        match v.0 {
            Repr::Small(s) => BigUint::from(s),
            Repr::Big(b) => b,
        }
    }
}

impl Ord for Exact {
    fn cmp(&self, other: &Self) -> Ordering {
        match (&self.0, &other.0) {
            (Repr::Small(a), Repr::Small(b)) => a.cmp(b),
            (Repr::Small(_), Repr::Big(_)) => Ordering::Less,
            (Repr::Big(_), Repr::Small(_)) => Ordering::Greater,
            (Repr::Big(a), Repr::Big(b)) => a.cmp(b),
        }
    }
}

impl PartialOrd for Exact {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl fmt::Display for Exact {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.0 {
            Repr::Small(v) => fmt::Display::fmt(v, f),
            Repr::Big(v) => fmt::Display::fmt(v, f),
        }
    }
}

impl FromStr for Exact {
    type Err = num_bigint::ParseBigIntError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Ok(Exact::from(BigUint::from_str(s)?))
    }
}

impl From<Exact> for String {
    fn from(v: Exact) -> Self {
        v.to_string()
    }
}

impl TryFrom<String> for Exact {
    type Error = num_bigint::ParseBigIntError;
    fn try_from(s: String) -> Result<Self, Self::Error> {
        Exact::from_str(&s)
    }
}
