//! PLACEHOLDER: being written (replace this whole file).
use super::{Attempt, AttemptFailure, Evaluations, Family, Method};
use crate::{System, Tolerances};

/// Placeholder.
#[derive(Debug, Clone, Default)]
pub struct Auto<const N: usize>;

impl<const N: usize> Method<N> for Auto<N> {
    fn name(&self) -> &'static str { "auto" }
    fn error_exponent(&self) -> f64 { unimplemented!() }
    fn attempt<S: System<N>>(&mut self, _sys: &S, _t: f64, _x: &[f64; N], _fx: &[f64; N], _h: f64, _tol: &Tolerances) -> Result<Attempt<N>, AttemptFailure> { unimplemented!() }
    fn prepare_dense<S: System<N>>(&mut self, _sys: &S) { unimplemented!() }
    fn dense(&self, _theta: f64, _out: &mut [f64; N]) { unimplemented!() }
    fn dense_order(&self) -> usize { 0 }
    fn family(&self) -> Family { Family::Explicit }
    fn evaluations(&self) -> Evaluations { Evaluations::default() }
}
