//! `V_NL` at sample values of a second parameter: [`crate::critical::critical_speeds`] at each
//! value (the branch from the Hopf point followed across every fold), in parallel. This is
//! point-by-point branch following, not a continuation of the fold curve: it gives `V_NL(p)`
//! at the samples only, with each sample's method (Hopf point, fold, stability change), so a
//! change of the mechanism between samples is visible but not located.

use hunting_models::Parametric;
use hunting_ode::System;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::{CriticalConfig, Criticality, NonlinearSpeed, critical_speeds, with_parameter};
use crate::ErrorChain;
use crate::bifurcation::SpecialPoint;

/// `V_L` and `V_NL` at one value of the second parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// The parameter value.
    pub parameter: f64,
    /// `V_L`, when found.
    pub linear: Option<f64>,
    /// The criticality of the Hopf point.
    pub criticality: Option<Criticality>,
    /// `V_NL`, when found.
    pub nonlinear: Option<NonlinearSpeed>,
    /// The classified special points of the sample's branch (the starts of the
    /// two-parameter curves of [`super::fold_curve::condition_curve`]).
    pub special: Vec<SpecialPoint>,
    /// The error that stopped this sample, if one did.
    pub error: Option<String>,
}

/// [`critical_speeds`] at every value `p` of `values` of `parameter`, each with its own Hopf
/// search range (e.g. a narrow bracket around the Hopf curve's `V_L(p)`; `None`: that of
/// `config`). Errors are kept per sample.
pub fn nonlinear_samples<S, const N: usize, const D: usize>(
    sys: &S,
    symmetry: Option<[[f64; N]; N]>,
    config: &CriticalConfig,
    parameter: &str,
    values: &[(f64, Option<(f64, f64)>)],
) -> Vec<Sample>
where
    S: System<N> + Parametric + Clone + Send + Sync,
{
    values
        .par_iter()
        .map(|&(p, search)| {
            let c = CriticalConfig {
                search: search.unwrap_or(config.search),
                ..config.clone()
            };
            let r = with_parameter(sys, parameter, p)
                .and_then(|m| critical_speeds::<S, N, D>(&m, symmetry, &c));
            match r {
                Ok(c) => Sample {
                    parameter: p,
                    linear: Some(c.hopf.value),
                    criticality: Some(c.criticality),
                    nonlinear: c.nonlinear,
                    special: c.special,
                    error: None,
                },
                Err(e) => Sample {
                    parameter: p,
                    linear: None,
                    criticality: None,
                    nonlinear: None,
                    special: vec![],
                    error: Some(ErrorChain(&e).to_string()),
                },
            }
        })
        .collect()
}
