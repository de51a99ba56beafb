//! The study's estimators end to end on the Ishigami function, and the spec's errors.

use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

use super::design::Plan;
use super::rows::{Row, RowFault, parse_rows, rows_csv};
use super::spec::{FieldFault, Refusal, StudySpec};
use super::{Computed, StudyError, analyse, compute_rows};

const A: f64 = 7.0;
const B: f64 = 0.1;

/// Ishigami & Homma (1990): `f = sin x1 + a sin^2 x2 + b x3^4 sin x1`, `x_i ~ U(-pi, pi)`.
fn ishigami(x: &[f64]) -> f64 {
    x[0].sin() + A * x[1].sin().powi(2) + B * x[2].powi(4) * x[0].sin()
}

/// The analytic indices (S1, S2, S3) and (ST1, ST2, ST3) from the closed-form variance
/// decomposition: `V1 = (1 + b pi^4 / 5)^2 / 2`, `V2 = a^2 / 8`, `V3 = 0`,
/// `V13 = b^2 pi^8 (1/18 - 1/50) = 8 b^2 pi^8 / 225`, `V = V1 + V2 + V13`
/// (`= a^2/8 + b pi^4/5 + b^2 pi^8/18 + 1/2`).
fn analytic() -> ([f64; 3], [f64; 3]) {
    let v1 = 0.5 * (1.0 + B * PI.powi(4) / 5.0).powi(2);
    let v2 = A * A / 8.0;
    let v13 = 8.0 * B * B * PI.powi(8) / 225.0;
    let v = v1 + v2 + v13;
    let closed = A * A / 8.0 + B * PI.powi(4) / 5.0 + B * B * PI.powi(8) / 18.0 + 0.5;
    assert!((v - closed).abs() < 1e-12 * v, "{v} {closed}");
    ([v1 / v, v2 / v, 0.0], [(v1 + v13) / v, v2 / v, v13 / v])
}

fn ishigami_spec(samples: usize) -> StudySpec {
    let mut toml = format!(
        "quantities = [\"V_L\"]\n[design]\nkind = \"saltelli\"\nsamples = {samples}\nseed = 42\n[statistics]\nbootstrap = 500\n"
    );
    for name in ["x1", "x2", "x3"] {
        toml.push_str(&format!(
            "[[parameter]]\nname = \"{name}\"\ndistribution = \"uniform\"\nlow = {}\nhigh = {}\n",
            -PI, PI
        ));
    }
    StudySpec::from_toml(&toml).unwrap()
}

fn ishigami_rows(spec: &StudySpec, indices: &[usize]) -> Vec<Row> {
    let plan = Plan::new(spec).unwrap();
    compute_rows(
        &plan,
        1,
        indices,
        |x| {
            Ok::<_, StudyError>(Computed {
                values: vec![ishigami(x)],
                note: String::new(),
            })
        },
        |_| {},
    )
}

#[test]
fn ishigami_indices_lie_in_their_bootstrap_intervals() {
    let (s, st) = analytic();
    // The published values, as a check of the closed form above.
    assert!((s[0] - 0.3139).abs() < 1e-4 && (s[1] - 0.4424).abs() < 1e-4);
    assert!((st[0] - 0.5576).abs() < 1e-4 && (st[2] - 0.2437).abs() < 1e-4);
    let spec = ishigami_spec(4096);
    let all: Vec<usize> = (0..spec.evaluations()).collect();
    let mut rows = ishigami_rows(&spec, &all);
    let r = analyse(&spec, &mut rows).unwrap();
    let idx = r.quantities[0].sobol.as_ref().unwrap();
    assert_eq!(r.quantities[0].sobol_rows, 4096);
    for i in 0..3 {
        let e = &idx[i];
        for (name, value, ci) in [("S", s[i], e.first_ci), ("ST", st[i], e.total_ci)] {
            assert!(
                ci.0 <= value && value <= ci.1,
                "{name}{}: {value} not in {ci:?} ({e:?})",
                i + 1
            );
        }
        // The intervals are informative: narrower than 0.1.
        assert!(
            e.first_ci.1 - e.first_ci.0 < 0.1 && e.total_ci.1 - e.total_ci.0 < 0.1,
            "{e:?}"
        );
    }
    // The mean of f is a / 2 (E sin^2 = 1/2, E sin x1 = 0).
    let m = r.quantities[0].summary.as_ref().unwrap();
    assert!((m.mean - A / 2.0).abs() < 4.0 * m.mean_error, "{m:?}");
}

#[test]
fn parts_in_any_order_give_the_results_of_one_run() {
    let spec = ishigami_spec(64);
    let n = spec.evaluations();
    let all: Vec<usize> = (0..n).collect();
    let mut whole = ishigami_rows(&spec, &all);
    let one = analyse(&spec, &mut whole).unwrap();
    // Three parts, item % 3, written, read back and concatenated in reverse order.
    let mut merged = Vec::new();
    for k in (0..3).rev() {
        let mine: Vec<usize> = all.iter().copied().filter(|i| i % 3 == k).collect();
        let text = rows_csv(&spec, &ishigami_rows(&spec, &mine));
        merged.extend(parse_rows(&text, &spec, false).unwrap());
    }
    assert_eq!(rows_csv(&spec, &whole), {
        let mut m = merged.clone();
        super::check_complete(&spec, &mut m).unwrap();
        rows_csv(&spec, &m)
    });
    assert_eq!(analyse(&spec, &mut merged).unwrap(), one);
    // A missing and a duplicated row are named.
    let mut gap: Vec<Row> = whole.iter().filter(|r| r.index != 7).cloned().collect();
    gap.push(whole[3].clone());
    match analyse(&spec, &mut gap) {
        Err(StudyError::Incomplete {
            first_missing,
            first_duplicated,
            ..
        }) => {
            assert_eq!((first_missing, first_duplicated), (vec![7], vec![3]));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn rows_read_back_exactly_and_failures_keep_their_reason() {
    let spec = ishigami_spec(4);
    let plan = Plan::new(&spec).unwrap();
    let calls = AtomicUsize::new(0);
    let rows = compute_rows(
        &plan,
        1,
        &[0, 1, 2],
        |x| {
            calls.fetch_add(1, Ordering::Relaxed);
            if x[0] > 0.0 {
                Err(StudyError::Field {
                    field: "x".into(),
                    fault: FieldFault::Inadmissible(Refusal::IsTheSpeed(
                        "V, with a comma\nand a line".into(),
                    )),
                })
            } else {
                Ok(Computed {
                    values: vec![ishigami(x) / 3.0],
                    note: String::new(),
                })
            }
        },
        |_| {},
    );
    assert_eq!(calls.into_inner(), 3);
    let back = parse_rows(&rows_csv(&spec, &rows), &spec, false).unwrap();
    for (a, b) in rows.iter().zip(&back) {
        assert_eq!(
            a.x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            b.x.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        assert_eq!(
            a.values[0].to_bits() == b.values[0].to_bits(),
            !a.values[0].is_nan() || b.values[0].is_nan()
        );
        assert_eq!(
            (a.status, &a.reason.replace('\n', " ")),
            (b.status, &b.reason)
        );
    }
    // A torn last line (a killed writer) is dropped only when tolerated.
    let mut text = rows_csv(&spec, &rows);
    text.push_str("3,AB1,0.5");
    assert_eq!(parse_rows(&text, &spec, true).unwrap().len(), 3);
    let e = parse_rows(&text, &spec, false).unwrap_err();
    assert!(
        matches!(
            e,
            StudyError::Rows {
                fault: RowFault::Columns { found: 3, .. },
                ..
            }
        ),
        "{e}"
    );
    // A bad status is named, with the line.
    let csv = rows_csv(&spec, &rows);
    let mut lines: Vec<String> = csv.lines().map(str::to_string).collect();
    let status = 2 + spec.parameters.len() + spec.quantities.len();
    let mut fields: Vec<&str> = lines[1].split(',').collect();
    fields[status] = "maybe";
    lines[1] = fields.join(",");
    let text = lines.join("\n") + "\n";
    let e = parse_rows(&text, &spec, false).unwrap_err();
    assert!(
        matches!(&e, StudyError::Rows { fault: RowFault::Status(s), .. } if s == "maybe"),
        "{e}"
    );
    assert!(
        e.to_string()
            .ends_with(": status 'maybe' is neither ok nor failed"),
        "{e}"
    );
}

fn field_of(src: &str) -> String {
    match StudySpec::from_toml(src) {
        Err(StudyError::Field { field, .. }) => field,
        Err(StudyError::Toml(e)) => e.to_string(),
        other => panic!("{other:?}"),
    }
}

#[test]
fn spec_errors_name_the_field() {
    let head = "quantities = [\"V_NL\"]\n[design]\nkind = \"sobol\"\nsamples = 16\n";
    let p = "[[parameter]]\nname = \"k2\"\n";
    let e = field_of(&format!(
        "{head}{p}distribution = \"uniform\"\nlow = 2.0\nhigh = 1.0\n"
    ));
    assert_eq!(e, "parameter[0] (k2).high");
    let e = field_of(&format!(
        "{head}{p}distribution = \"log-uniform\"\nlow = 0.0\nhigh = 1.0\n"
    ));
    assert_eq!(e, "parameter[0] (k2).low");
    let e = field_of(&format!(
        "{head}{p}distribution = \"normal\"\nmean = 1.0\nsd = -1.0\n"
    ));
    assert_eq!(e, "parameter[0] (k2).sd");
    let e = field_of(&format!(
        "{head}{p}distribution = \"uniform\"\nlow = 1.0\nhihg = 2.0\n"
    ));
    assert!(e.contains("hihg"), "{e}");
    let e = field_of(&format!(
        "{head}{p}distribution = \"triangular\"\nlow = 1.0\nhigh = 2.0\n"
    ));
    assert!(e.contains("triangular"), "{e}");
    let e = field_of(
        "quantities = [\"V_X\"]\n[design]\nkind = \"sobol\"\nsamples = 4\n[[parameter]]\nname = \"k2\"\ndistribution = \"uniform\"\nlow = 1.0\nhigh = 2.0\n",
    );
    assert_eq!(e, "quantities[0]");
    let e = field_of(&format!(
        "{}{p}distribution = \"uniform\"\nlow = 1.0\nhigh = 2.0\n",
        head.replace("16", "0")
    ));
    assert_eq!(e, "design.samples");
    let e = field_of(&format!(
        "{}{p}distribution = \"uniform\"\nlow = 1.0\nhigh = 2.0\n",
        head.replace("sobol", "grid")
    ));
    assert_eq!(e, "design.kind");
    let e = field_of(&format!(
        "{head}[critical]\nfrom = 50.0\nto = 10.0\n{p}distribution = \"uniform\"\nlow = 1.0\nhigh = 2.0\n"
    ));
    assert_eq!(e, "critical.from");
    let e = field_of(&format!("{head}desing = 1\n"));
    assert!(e.contains("desing"), "{e}");
    // The model's ranges: an unknown name and a support outside the admissible range.
    let mut s = StudySpec::from_toml(&format!(
        "{head}{p}distribution = \"normal\"\nmean = 1.0\nsd = 2.0\n"
    ))
    .unwrap();
    let range = |n: &str| {
        if n == "k2" {
            Ok((f64::MIN_POSITIVE, f64::INFINITY))
        } else {
            Err(Refusal::Unknown(hunting_models::ParamError::UnknownName {
                name: n.into(),
                valid: "k2".into(),
            }))
        }
    };
    s.check_parameters(range).unwrap();
    assert!(
        matches!(s.parameters[0].distribution, super::dist::Distribution::Normal { low, .. } if low == f64::MIN_POSITIVE)
    );
    let mut s = StudySpec::from_toml(&format!(
        "{head}{p}distribution = \"uniform\"\nlow = -1.0\nhigh = 1.0\n"
    ))
    .unwrap();
    match s.check_parameters(range) {
        Err(StudyError::Field { field, .. }) => assert_eq!(field, "parameter[0] (k2)"),
        other => panic!("{other:?}"),
    }
    let mut s = StudySpec::from_toml(&format!(
        "{head}[[parameter]]\nname = \"k9\"\ndistribution = \"uniform\"\nlow = 1.0\nhigh = 2.0\n"
    ))
    .unwrap();
    assert!(
        matches!(s.check_parameters(range), Err(StudyError::Field { field, .. }) if field == "parameter[0].name")
    );
}
