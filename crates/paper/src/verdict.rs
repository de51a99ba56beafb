//! The verdict of one comparison with the paper: agreement within a stated tolerance, or a
//! difference with its reason. A computed value `ours` agrees with a printed value `paper`
//! when `|ours - paper| <= tol`, `tol` being half a unit in the paper's last printed digit
//! unless the claim says otherwise (paper-claims.md: 3-4 significant digits).

use std::fmt;

/// What an agreement was measured against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// `|difference| <= tol`, the paper's printed precision (said in the verdict).
    Printed(f64),
    /// `|difference| <= tol`, the tolerance stated in the table's caption (not repeated).
    Stated(f64),
    /// Equal (integers, matrices, formulas).
    Exact,
    /// Equal, without saying so (a formula compared as text).
    Same,
    /// Every member of a set agrees (the words say which set).
    Every(&'static str),
}

/// The verdict of one row of the validation table.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Ours agrees with the paper.
    Agrees {
        /// Within what.
        tolerance: Tolerance,
    },
    /// Ours differs from the paper.
    Differs {
        /// By how much, in m/s, where a speed was compared.
        by: Option<f64>,
        /// Why, with the evidence.
        reason: String,
    },
    /// Not compared in this run.
    NotCompared {
        /// Why.
        reason: String,
    },
}

impl Verdict {
    /// `Agrees { Printed(tol) }` when `|difference| <= tol`, else `Differs { reason }`.
    pub fn printed(difference: f64, tol: f64, reason: &str) -> Self {
        if difference.abs() <= tol {
            Verdict::Agrees {
                tolerance: Tolerance::Printed(tol),
            }
        } else {
            Verdict::differs(reason)
        }
    }

    /// `Agrees { tolerance }` when `ok`, else `Differs { reason }`.
    pub fn when(ok: bool, tolerance: Tolerance, reason: &str) -> Self {
        if ok {
            Verdict::Agrees { tolerance }
        } else {
            Verdict::differs(reason)
        }
    }

    /// A difference with its reason.
    pub fn differs(reason: impl Into<String>) -> Self {
        Verdict::Differs {
            by: None,
            reason: reason.into(),
        }
    }

    /// Whether this is an agreement.
    pub fn agrees(&self) -> bool {
        matches!(self, Verdict::Agrees { .. })
    }
}

impl fmt::Display for Verdict {
    /// `agrees (...)`, `differs: reason`, `differs by +0.0123 m/s: reason`, `not compared (...)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Verdict::Agrees { tolerance } => match tolerance {
                Tolerance::Printed(t) => write!(
                    f,
                    "agrees (|difference| <= {t}, the paper's printed precision)"
                ),
                Tolerance::Stated(_) | Tolerance::Same => write!(f, "agrees"),
                Tolerance::Exact => write!(f, "agrees (exactly)"),
                Tolerance::Every(what) => write!(f, "agrees (every {what})"),
            },
            Verdict::Differs {
                by: Some(d),
                reason,
            } => write!(f, "differs by {d:+.4} m/s: {reason}"),
            Verdict::Differs { by: None, reason } => write!(f, "differs: {reason}"),
            Verdict::NotCompared { reason } => write!(f, "not compared ({reason})"),
        }
    }
}

/// Serialises a verdict as its words (the JSON of `hunting follow` keeps them as text).
pub fn as_words<S: serde::Serializer>(v: &Verdict, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words() {
        assert_eq!(
            Verdict::printed(0.0004, 0.0005, "x").to_string(),
            "agrees (|difference| <= 0.0005, the paper's printed precision)"
        );
        assert_eq!(
            Verdict::printed(0.001, 0.0005, "why").to_string(),
            "differs: why"
        );
        let d = Verdict::Differs {
            by: Some(0.02),
            reason: "r".into(),
        };
        assert_eq!(d.to_string(), "differs by +0.0200 m/s: r");
        assert!(!d.agrees());
    }
}
