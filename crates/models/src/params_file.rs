//! Parameter files (TOML) and command-line overrides.
//!
//! A parameter file is a flat TOML table whose keys are the external names of
//! [`crate::params::PARAMETERS`] and whose values are numbers (integers are accepted and
//! converted). Every key is optional: a missing key keeps its table-1 default. An unknown key,
//! a value that is not a number, or a value outside its parameter's range is an error that names
//! the key and its line; malformed TOML reports the line and column of the parser's span.
//!
//! [`Params::to_commented_toml`] writes a complete file with one comment per line (meaning and
//! unit). Values are written in Rust's shortest round-trip form, so the file reads back to the
//! same `Params` bit for bit.
//!
//! The reader, the override and the writer are generic ([`read_toml_onto`],
//! [`apply_override_to`] over any [`Parametric`] model, [`commented_toml`] over a parameter
//! table), so every vehicle's parameter files follow the same rules.

use std::collections::BTreeMap;

use toml::{Spanned, Value};

use crate::error::ParamError;
use crate::params::{PARAMETER_COUNT, PARAMETERS, ParamInfo, Params};
use crate::traits::Parametric;

/// 1-based (line, column) of byte offset `offset` in `src`.
fn line_column(src: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(src.len());
    let before = src.get(..offset).unwrap_or(src);
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[start..].chars().count() + 1;
    (line, column)
}

/// Reads a (possibly partial) flat TOML parameter table onto `target` through
/// [`Parametric::set`], in file order, so that every value is validated; the model-independent
/// reader behind [`Params::from_toml_str`] and [`crate::BogieParams::from_toml_str`].
///
/// # Errors
/// [`ParamError::Syntax`] (with line and column) for malformed TOML;
/// [`ParamError::InFile`] (with the line) wrapping [`ParamError::UnknownName`] or
/// [`ParamError::Invalid`]; [`ParamError::NotANumber`] for a non-numeric value.
pub fn read_toml_onto<T: Parametric>(src: &str, mut target: T) -> Result<T, ParamError> {
    let table: BTreeMap<Spanned<String>, Spanned<Value>> = toml::from_str(src).map_err(|e| {
        let (line, column) = e.span().map_or((1, 1), |s| line_column(src, s.start));
        ParamError::Syntax {
            line,
            column,
            message: e.message().trim().replace('\n', "; "),
        }
    })?;
    // Report errors in file order, not key order.
    let mut entries: Vec<_> = table.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    for (key, value) in entries {
        let key_line = line_column(src, key.span().start).0;
        let in_file = |e: ParamError| ParamError::InFile {
            line: key_line,
            cause: Box::new(e),
        };
        // The name first: an unknown key is reported as such whatever its value.
        target.get(key.get_ref()).map_err(in_file)?;
        let number = match value.get_ref() {
            Value::Float(x) => *x,
            Value::Integer(i) => *i as f64,
            other => {
                return Err(ParamError::NotANumber {
                    name: key.get_ref().clone(),
                    line: line_column(src, value.span().start).0,
                    found: other.type_str(),
                });
            }
        };
        target.set(key.get_ref(), number).map_err(in_file)?;
    }
    Ok(target)
}

/// Applies a command-line override `NAME=VALUE` to `target` through [`Parametric::set`]; on
/// error nothing changes. Blanks around `NAME` and `VALUE` are ignored.
///
/// # Errors
/// [`ParamError::MissingEquals`], [`ParamError::BadNumber`], or [`ParamError::InOverride`]
/// wrapping [`ParamError::UnknownName`] or [`ParamError::Invalid`].
pub fn apply_override_to<T: Parametric + ?Sized>(
    target: &mut T,
    assignment: &str,
) -> Result<(), ParamError> {
    let (name, value) = assignment
        .split_once('=')
        .ok_or_else(|| ParamError::MissingEquals {
            input: assignment.to_string(),
        })?;
    let (name, value) = (name.trim(), value.trim());
    let in_override = |e: ParamError| ParamError::InOverride {
        input: assignment.to_string(),
        cause: Box::new(e),
    };
    target.get(name).map_err(in_override)?;
    let number: f64 = value.parse().map_err(|_| ParamError::BadNumber {
        input: assignment.to_string(),
        value: value.to_string(),
    })?;
    target.set(name, number).map_err(in_override)
}

/// A complete TOML parameter file: `header` (comment lines), then one line per parameter of
/// `infos` with its value from `values` (same order) and a comment (meaning and unit). Values
/// are written in Rust's shortest round-trip form, so the file reads back bit for bit.
pub fn commented_toml(header: &str, infos: &[ParamInfo], values: &[f64]) -> String {
    let mut out = String::from(header);
    let width = infos.iter().map(|i| i.name.len()).max().unwrap_or(0);
    let values: Vec<String> = values.iter().map(|v| format!("{v:?}")).collect();
    let vwidth = values.iter().map(String::len).max().unwrap_or(0);
    for (info, value) in infos.iter().zip(&values) {
        out.push_str(&format!(
            "{:width$} = {:vwidth$}  # {} [{}]\n",
            info.name, value, info.meaning, info.unit
        ));
    }
    out
}

impl Params {
    /// Reads a (possibly partial) TOML parameter file on top of the defaults and validates the
    /// result ([`read_toml_onto`] the defaults).
    ///
    /// # Errors
    /// [`ParamError::Syntax`] (with line and column) for malformed TOML;
    /// [`ParamError::InFile`] (with the line) wrapping [`ParamError::UnknownName`] or
    /// [`ParamError::Invalid`]; [`ParamError::NotANumber`] for a non-numeric value.
    pub fn from_toml_str(src: &str) -> Result<Params, ParamError> {
        read_toml_onto(src, Params::default())
    }

    /// Applies a command-line override `NAME=VALUE` (as `--set m=1100`), with the same checks as
    /// a parameter file; on error nothing changes. Blanks around `NAME` and `VALUE` are ignored.
    ///
    /// # Errors
    /// [`ParamError::MissingEquals`], [`ParamError::BadNumber`], or [`ParamError::InOverride`]
    /// wrapping [`ParamError::UnknownName`] or [`ParamError::Invalid`].
    pub fn apply_override(&mut self, assignment: &str) -> Result<(), ParamError> {
        apply_override_to(self, assignment)
    }

    /// A complete TOML parameter file with these values, one comment per line (meaning and
    /// unit). [`Params::from_toml_str`] reads it back to `self` exactly.
    pub fn to_commented_toml(&self) -> String {
        let values: Vec<f64> = (0..PARAMETER_COUNT).map(|i| self.value(i)).collect();
        commented_toml(
            "# Wheelset parameters, Knudsen, Feldberg & True (1992), table 1, plus the speed V.\n\
             # SI units. Every key is optional: a missing key keeps its default.\n\
             # G = 808e6 N/m^2 (the paper's value) is ~100x below steel's shear modulus;\n\
             # mu enters the equations only through muN.\n",
            &PARAMETERS,
            &values,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::PARAMETER_NAMES;

    #[test]
    fn empty_and_partial_files() {
        assert_eq!(Params::from_toml_str("").unwrap(), Params::default());
        let p = Params::from_toml_str("# comment\nV = 10.5\nm = 1100 # integer\n").unwrap();
        assert_eq!(p.v, 10.5);
        assert_eq!(p.m, 1100.0);
        assert_eq!(
            Params {
                v: 10.5,
                m: 1100.0,
                ..Params::default()
            },
            p
        );
    }

    #[test]
    fn default_file_round_trips_bit_for_bit() {
        let p = Params::default();
        let text = p.to_commented_toml();
        let q = Params::from_toml_str(&text).unwrap();
        for i in 0..PARAMETER_COUNT {
            assert_eq!(
                p.value(i).to_bits(),
                q.value(i).to_bits(),
                "{}",
                PARAMETER_NAMES[i]
            );
        }
        for name in PARAMETER_NAMES {
            assert!(
                text.lines().any(|l| l.starts_with(name) && l.contains('#')),
                "{name}"
            );
        }
    }

    #[test]
    fn unknown_key_lists_valid_names_and_line() {
        let e = Params::from_toml_str("m = 1000\n\nmass = 3\n").unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, ParamError::InFile { line: 3, .. }), "{msg}");
        assert!(
            msg.contains("`mass`") && msg.contains("m, I, a, d1"),
            "{msg}"
        );
    }

    #[test]
    fn malformed_toml_reports_line() {
        let e = Params::from_toml_str("m = 1000\nI = 678\nk0 = = 3\n").unwrap_err();
        assert!(matches!(e, ParamError::Syntax { line: 3, .. }), "{e}");
        assert!(e.to_string().contains("line 3"), "{e}");
        let e = Params::from_toml_str("m = 1\nm = 2\n").unwrap_err();
        assert!(matches!(e, ParamError::Syntax { line: 2, .. }), "{e}");
    }

    #[test]
    fn bad_values_name_parameter_rule_and_line() {
        let e = Params::from_toml_str("V = 11\nm = -5.0\n").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("line 2") && msg.contains("`m`") && msg.contains("> 0"),
            "{msg}"
        );
        let e = Params::from_toml_str("G = nan\n").unwrap_err();
        assert!(
            e.to_string().contains("`G`") && e.to_string().contains("finite"),
            "{e}"
        );
        let e = Params::from_toml_str("k1 = -inf\n").unwrap_err();
        assert!(e.to_string().contains("`k1`"), "{e}");
        let e = Params::from_toml_str("\nPsi = \"big\"\n").unwrap_err();
        assert_eq!(
            e,
            ParamError::NotANumber {
                name: "Psi".into(),
                line: 2,
                found: "string"
            }
        );
        let e = Params::from_toml_str("m = 1\n[wheelset]\nm = 1\n").unwrap_err();
        assert!(matches!(e, ParamError::InFile { line: 2, .. }), "{e}");
        let e = Params::from_toml_str("V = { speed = 3 }\n").unwrap_err();
        assert!(
            matches!(e, ParamError::NotANumber { found: "table", .. }),
            "{e}"
        );
    }

    proptest::proptest! {
        /// Any admissible parameter set survives the commented file bit for bit, including
        /// values whose shortest form uses an exponent.
        #[test]
        fn any_valid_params_round_trip(
            mant in proptest::collection::vec(1.0f64..10.0, PARAMETER_COUNT),
            exp in proptest::collection::vec(-300i32..300, PARAMETER_COUNT),
        ) {
            let mut p = Params::default();
            for i in 0..PARAMETER_COUNT {
                p.set_value(i, mant[i] * 10f64.powi(exp[i])).unwrap();
            }
            let q = Params::from_toml_str(&p.to_commented_toml()).unwrap();
            for i in 0..PARAMETER_COUNT {
                proptest::prop_assert_eq!(p.value(i).to_bits(), q.value(i).to_bits());
            }
        }
    }

    #[test]
    fn overrides() {
        let mut p = Params::default();
        p.apply_override("V=10.3").unwrap();
        p.apply_override(" G = 8.08e10 ").unwrap();
        assert_eq!((p.v, p.g), (10.3, 8.08e10));
        let before = p;
        let e = p.apply_override("V10").unwrap_err();
        assert!(matches!(e, ParamError::MissingEquals { .. }), "{e}");
        let e = p.apply_override("V=fast").unwrap_err();
        assert!(e.to_string().contains("`fast` is not a number"), "{e}");
        let e = p.apply_override("speed=3").unwrap_err();
        assert!(e.to_string().contains("valid names are"), "{e}");
        let e = p.apply_override("m=-1").unwrap_err();
        assert!(
            e.to_string().contains("`m`") && e.to_string().contains("> 0"),
            "{e}"
        );
        let e = p.apply_override("V=NaN").unwrap_err();
        assert!(e.to_string().contains("`V`"), "{e}");
        assert_eq!(p, before, "failed overrides change nothing");
    }
}
