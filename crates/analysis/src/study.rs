//! Parameter studies of the critical speeds: how uncertain `V_L` and `V_NL` are when
//! parameters are uncertain, and which parameters they are sensitive to (Bigoni, True &
//! Engsig-Karup, VSD 52 suppl. (2014): Monte Carlo, quasi Monte Carlo and Sobol indices of
//! the critical speed).
//!
//! A study ([`spec::StudySpec`], read from TOML) varies named parameters of a model, each with
//! a distribution ([`dist`]), over a design ([`design`]: plain Monte Carlo, a scrambled Sobol
//! sequence ([`sobol`]), Saltelli's matrices A, B, AB_i for Sobol indices, or a grid). Each
//! design point is one evaluation of [`evaluate`]: the model with the point's parameters, its
//! Hopf point `V_L` (and with the branch [`crate::critical::critical_speeds`], `V_NL`, the
//! bistable width `V_L - V_NL`, the orbit at `V_NL`). The estimators ([`estimate`]) turn the
//! values into the mean, standard deviation and quantiles, and the first-order and total
//! Sobol indices with bootstrap intervals.
//!
//! ## Rows, then results
//! The work is split in two functions so that it can be spread over machines:
//! [`compute_rows`] computes the rows ([`rows::Row`]) of any subset of the design's indices
//! (a point depends only on the spec and its index), and [`analyse`] turns the complete set
//! of rows, in any order, into the results. The rows are written so that they read back
//! exactly ([`rows`]); the results of merged parts are those of one run.
//!
//! ## Variance decomposition
//! For `Y = f(X_1, .., X_d)` with independent `X_i`, the first-order index is
//! `S_i = Var(E[Y | X_i]) / Var(Y)` (the share of the variance due to `X_i` alone) and the
//! total index `S_Ti = E[Var(Y | X_~i)] / Var(Y)` (its share with all interactions, Homma &
//! Saltelli 1996); `sum S_i <= 1 <= sum S_Ti`.

pub mod design;
pub mod dist;
pub mod estimate;
pub mod rng;
pub mod rows;
pub mod sobol;
pub mod spec;

#[cfg(test)]
mod tests;

use hunting_models::Parametric;
use hunting_ode::System;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::ErrorChain;
use crate::critical::{
    Bound, CriticalConfig, CriticalError, critical_speeds, linear_critical_speed, with_parameter,
};
use design::{Block, Plan};
use estimate::{Bootstrap, SaltelliValues, SobolIndex, Summary, sobol_indices, summary};
use rows::{Row, RowFault, Status};
use spec::{DesignKind, FieldFault, Quantity, StudySpec};

/// Why a study cannot be read, set up or finished.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StudyError {
    /// The spec is not valid TOML or does not have the spec's structure.
    #[error("study spec: {0}")]
    Toml(toml::de::Error),
    /// A field of the spec has a value that is not allowed.
    #[error("study spec, {field}: {fault}")]
    Field {
        /// The field, as a path (`parameter[1].high`).
        field: String,
        /// What is wrong.
        fault: FieldFault,
    },
    /// A Sobol sequence in more dimensions than supported.
    #[error("a Sobol sequence in {dims} dimensions: 1 to {max} are supported")]
    Dimensions {
        /// The dimensions asked for.
        dims: usize,
        /// The most supported.
        max: usize,
    },
    /// A row that does not read.
    #[error("rows, line {line}: {fault}")]
    Rows {
        /// The line number.
        line: usize,
        /// What is wrong.
        fault: RowFault,
    },
    /// The rows do not cover the design exactly once.
    #[error(
        "the rows do not cover the design of {evaluations} points: {missing} missing (first: {first_missing:?}), {duplicated} duplicated (first: {first_duplicated:?})"
    )]
    Incomplete {
        /// The number of design points.
        evaluations: usize,
        /// How many indices have no row.
        missing: usize,
        /// The first few of them.
        first_missing: Vec<usize>,
        /// How many indices have more than one row.
        duplicated: usize,
        /// The first few of them.
        first_duplicated: Vec<usize>,
    },
}

/// Why one sample could not be computed.
#[derive(Debug, Clone, thiserror::Error)]
pub enum SampleError {
    /// The critical-speed computation failed.
    #[error(transparent)]
    Critical(#[from] CriticalError),
    /// The branch has no stable orbit: no `V_NL`.
    #[error("no stable orbit on the branch from the Hopf point: no V_NL ({notes})")]
    NoStableOrbit {
        /// The remarks of the computation.
        notes: String,
    },
}

/// What one evaluation computed: the quantities and a remark (empty when there is none).
#[derive(Debug, Clone, PartialEq)]
pub struct Computed {
    /// The quantities in the order of the spec.
    pub values: Vec<f64>,
    /// A remark (e.g. `V_NL` only bounded).
    pub note: String,
}

/// The critical-speed settings of a spec.
pub fn critical_config(spec: &StudySpec) -> CriticalConfig {
    let c = &spec.critical;
    let mut config = CriticalConfig {
        search: (c.from, c.to),
        convergence: c.convergence,
        ..CriticalConfig::default()
    };
    config.diagram.integration.rtol = c.rtol;
    config.diagram.continuation.dp_max = c.max_step;
    config
}

/// The quantities of `spec` for the model `sys` with the varied parameters set to `x` (in
/// the spec's order): only the Hopf point when no quantity needs the branch.
///
/// # Errors
/// A parameter the model refuses, no Hopf point, a branch that cannot start, no stable orbit.
pub fn evaluate<S, const N: usize, const D: usize>(
    sys: &S,
    symmetry: Option<[[f64; N]; N]>,
    spec: &StudySpec,
    config: &CriticalConfig,
    x: &[f64],
) -> Result<Computed, SampleError>
where
    S: System<N> + Parametric + Clone,
{
    let mut m = sys.clone();
    for (name, &v) in spec.names().iter().zip(x) {
        m = with_parameter(&m, name, v)?;
    }
    if !spec.needs_branch() {
        let h = linear_critical_speed(&m, config)?;
        let values = spec
            .quantities
            .iter()
            .map(|q| match q {
                Quantity::HopfPeriod => h.period,
                _ => h.value,
            })
            .collect();
        return Ok(Computed {
            values,
            note: String::new(),
        });
    }
    let c = critical_speeds::<S, N, D>(&m, symmetry, config)?;
    let Some(v) = &c.nonlinear else {
        return Err(SampleError::NoStableOrbit {
            notes: c.notes.join("; "),
        });
    };
    let values = spec
        .quantities
        .iter()
        .map(|q| match q {
            Quantity::LinearSpeed => c.hopf.value,
            Quantity::HopfPeriod => c.hopf.period,
            Quantity::NonlinearSpeed => v.speed,
            Quantity::Width => c.hopf.value - v.speed,
            Quantity::NonlinearError => v.error,
            Quantity::Amplitude => v.amplitude,
            Quantity::Period => v.period,
        })
        .collect();
    let note = match v.bound {
        Bound::Located => String::new(),
        b => format!("V_NL only bounded ({b:?}): {}", v.detail),
    };
    Ok(Computed { values, note })
}

/// The rows of the design points `indices` of `plan`, each from `eval` of its parameters, in
/// parallel; `on_row` sees every row as soon as it is computed (a journal, a progress bar).
/// Errors are kept per row. The result is in the order of `indices`.
pub fn compute_rows<E, F, G>(
    plan: &Plan,
    quantities: usize,
    indices: &[usize],
    eval: F,
    on_row: G,
) -> Vec<Row>
where
    E: std::error::Error,
    F: Fn(&[f64]) -> Result<Computed, E> + Sync,
    G: Fn(&Row) + Sync,
{
    indices
        .par_iter()
        .map(|&i| {
            let p = plan.point(i);
            let (values, status, reason) = match eval(&p.x) {
                Ok(c) => (c.values, Status::Ok, c.note),
                Err(e) => (
                    vec![f64::NAN; quantities],
                    Status::Failed,
                    ErrorChain(&e).to_string(),
                ),
            };
            let row = Row {
                index: i,
                block: p.block,
                x: p.x,
                values,
                status,
                reason,
            };
            on_row(&row);
            row
        })
        .collect()
}

/// The results of one quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct QuantityResult {
    /// The quantity.
    pub quantity: Quantity,
    /// Its statistics over the independent samples (Saltelli: the rows of A and B).
    pub summary: Option<Summary>,
    /// Its Sobol indices per parameter (Saltelli's design only).
    pub sobol: Option<Vec<SobolIndex>>,
    /// The base rows the indices use (those with every evaluation computed).
    pub sobol_rows: usize,
}

/// The results of a whole study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyResults {
    /// The spec's fingerprint.
    pub fingerprint: String,
    /// The number of design points.
    pub evaluations: usize,
    /// How many were computed.
    pub ok: usize,
    /// How many failed.
    pub failed: usize,
    /// How many computed ones carry a remark (e.g. `V_NL` only bounded).
    pub noted: usize,
    /// Per quantity.
    pub quantities: Vec<QuantityResult>,
}

/// Sorts `rows` by index and checks that they cover the design of `spec` exactly once.
///
/// # Errors
/// [`StudyError::Incomplete`] naming the missing and duplicated indices.
pub fn check_complete(spec: &StudySpec, rows: &mut [Row]) -> Result<(), StudyError> {
    rows.sort_by_key(|r| r.index);
    let n = spec.evaluations();
    let mut count = vec![0usize; n];
    rows.iter().for_each(|r| count[r.index] += 1);
    let missing: Vec<usize> = (0..n).filter(|&i| count[i] == 0).collect();
    let dup: Vec<usize> = (0..n).filter(|&i| count[i] > 1).collect();
    if missing.is_empty() && dup.is_empty() {
        return Ok(());
    }
    Err(StudyError::Incomplete {
        evaluations: n,
        missing: missing.len(),
        first_missing: missing.into_iter().take(8).collect(),
        duplicated: dup.len(),
        first_duplicated: dup.into_iter().take(8).collect(),
    })
}

/// The results of a complete set of rows (in any order): the function of the rows alone
/// that every output is made from.
///
/// # Errors
/// Rows that do not cover the design exactly once.
pub fn analyse(spec: &StudySpec, rows: &mut [Row]) -> Result<StudyResults, StudyError> {
    check_complete(spec, rows)?;
    let independent = |r: &&Row| matches!(r.block, Block::Sample | Block::A | Block::B);
    let quantities = spec
        .quantities
        .iter()
        .enumerate()
        .map(|(k, &quantity)| {
            let values: Vec<f64> = rows
                .iter()
                .filter(independent)
                .map(|r| r.values[k])
                .collect();
            let (sobol, sobol_rows) = if spec.design.kind == DesignKind::Saltelli {
                saltelli(spec, rows, k)
            } else {
                (None, 0)
            };
            QuantityResult {
                quantity,
                summary: summary(&values, &spec.statistics.quantiles),
                sobol,
                sobol_rows,
            }
        })
        .collect();
    Ok(StudyResults {
        fingerprint: spec.fingerprint(),
        evaluations: rows.len(),
        ok: rows.iter().filter(|r| r.status == Status::Ok).count(),
        failed: rows.iter().filter(|r| r.status == Status::Failed).count(),
        noted: rows
            .iter()
            .filter(|r| r.status == Status::Ok && !r.reason.is_empty())
            .count(),
        quantities,
    })
}

/// The Sobol indices of quantity `k` from sorted, complete Saltelli rows; base rows with a
/// missing value are left out.
fn saltelli(spec: &StudySpec, rows: &[Row], k: usize) -> (Option<Vec<SobolIndex>>, usize) {
    let d = spec.parameters.len();
    let mut v = SaltelliValues {
        a: Vec::new(),
        b: Vec::new(),
        ab: vec![Vec::new(); d],
    };
    for group in rows.chunks(d + 2) {
        let y: Vec<f64> = group.iter().map(|r| r.values[k]).collect();
        if y.iter().all(|v| v.is_finite()) {
            v.a.push(y[0]);
            v.b.push(y[1]);
            v.ab.iter_mut().zip(&y[2..]).for_each(|(ab, &y)| ab.push(y));
        }
    }
    let used = v.a.len();
    let boot = Bootstrap {
        resamples: spec.statistics.bootstrap,
        confidence: spec.statistics.confidence,
        seed: spec.design.seed ^ 0x5EED_B007,
    };
    (sobol_indices(&v, boot), used)
}
