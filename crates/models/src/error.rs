//! Errors of parameter handling.
//!
//! Every way a parameter set can be rejected is a variant of [`ParamError`] that says *what*
//! (which parameter, which value, which rule) and *where* (the line of a parameter file, the
//! text of a `--set NAME=VALUE` override). The rules themselves are listed with their reasons in
//! [`crate::params::PARAMETERS`].

use std::fmt;

/// The admissible range of a parameter.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Finite and strictly positive.
    Positive,
    /// Finite and non-negative.
    NonNegative,
    /// Exactly `+1` or `-1` (a sign switch).
    Sign,
}

impl Rule {
    /// Whether `value` satisfies the rule.
    pub fn admits(self, value: f64) -> bool {
        value.is_finite()
            && match self {
                Rule::Positive => value > 0.0,
                Rule::NonNegative => value >= 0.0,
                Rule::Sign => value == 1.0 || value == -1.0,
            }
    }
}

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rule::Positive => f.write_str("finite and > 0"),
            Rule::NonNegative => f.write_str("finite and >= 0"),
            Rule::Sign => f.write_str("+1 or -1"),
        }
    }
}

/// Why a parameter set, a parameter file or an override was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A parameter name that the model does not know.
    #[error("unknown parameter `{name}`{}; valid names are: {valid}", did_you_mean(.name, .valid))]
    UnknownName {
        /// The name as given.
        name: String,
        /// The valid names, comma separated.
        valid: String,
    },
    /// A value outside the admissible range of its parameter.
    #[error("parameter `{name}` = {value} is invalid: it must be {rule} ({reason})")]
    Invalid {
        /// The parameter's external name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The rule it breaks.
        rule: Rule,
        /// Why the model needs the rule.
        reason: &'static str,
    },
    /// A parameter file that is not valid TOML.
    #[error("parameter file, line {line}, column {column}: invalid TOML: {message}")]
    Syntax {
        /// 1-based line of the error.
        line: usize,
        /// 1-based column (in characters) of the error.
        column: usize,
        /// The TOML parser's message.
        message: String,
    },
    /// A parameter file entry whose value is not a number.
    #[error("parameter file, line {line}: `{name}` must be a number, found a {found}")]
    NotANumber {
        /// The key.
        name: String,
        /// 1-based line of the value.
        line: usize,
        /// The TOML type found instead (`string`, `table`, ...).
        found: &'static str,
    },
    /// An error located on a line of a parameter file.
    #[error("parameter file, line {line}: {cause}")]
    InFile {
        /// 1-based line of the offending entry.
        line: usize,
        /// What is wrong with it (part of the message, so not also a `source()`: a chain
        /// printer would say it twice).
        cause: Box<ParamError>,
    },
    /// A `--set` override without `=`.
    #[error("override `{input}` is not of the form NAME=VALUE (missing `=`)")]
    MissingEquals {
        /// The override as given.
        input: String,
    },
    /// A `--set` override whose value does not parse as a number.
    #[error("override `{input}`: `{value}` is not a number")]
    BadNumber {
        /// The override as given.
        input: String,
        /// The value part.
        value: String,
    },
    /// An error in a `--set` override.
    #[error("override `{input}`: {cause}")]
    InOverride {
        /// The override as given.
        input: String,
        /// What is wrong with it (part of the message, so not also a `source()`: a chain
        /// printer would say it twice).
        cause: Box<ParamError>,
    },
}

/// ` (did you mean `k0`?)` for the valid name (of the comma-separated `valid`) nearest to
/// `name` in edit distance, when it is within a third of the name's length (at least 1);
/// empty when none is that near.
fn did_you_mean(name: &str, valid: &str) -> String {
    let limit = (name.chars().count() / 3).max(1);
    valid
        .split(',')
        .map(str::trim)
        .filter(|v| !v.is_empty())
        .map(|v| (edit_distance(&name.to_lowercase(), &v.to_lowercase()), v))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, v)| format!(" (did you mean `{v}`?)"))
        .unwrap_or_default()
}

/// The Levenshtein distance of `a` and `b`: the fewest insertions, deletions and
/// substitutions of characters that turn one into the other (one row of the dynamic
/// programme, d[i][j] = min(d[i-1][j] + 1, d[i][j-1] + 1, d[i-1][j-1] + [a_i != b_j])).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(diagonal + usize::from(ca != cb));
            diagonal = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod suggestion_tests {
    use super::*;

    #[test]
    fn a_near_name_is_suggested() {
        assert_eq!(edit_distance("k00", "k0"), 1);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        let e = ParamError::UnknownName {
            name: "k00".into(),
            valid: "m, I, k0, k1".into(),
        };
        assert!(e.to_string().contains("(did you mean `k0`?)"), "{e}");
        let far = ParamError::UnknownName {
            name: "speed".into(),
            valid: "m, I, V".into(),
        };
        assert!(!far.to_string().contains("did you mean"), "{far}");
    }
}
