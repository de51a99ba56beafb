//! A test problem with 14 states: a chain of 7 unit masses between fixed walls, linear springs
//! `k` between neighbours, a cubic spring `beta q_i^3` at each mass and linear damping `c`:
//! `q_i'' = k (q_(i-1) - 2 q_i + q_(i+1)) - beta q_i^3 - c q_i'` (`q_0 = q_8 = 0`), state
//! `x = (q_1..q_7, q_1'..q_7')`, with its analytic Jacobian (trace `-7 c` everywhere).
#![allow(dead_code)]

use hunting_ode::System;

/// Masses.
pub const M: usize = 7;
/// States.
pub const N: usize = 2 * M;
/// States with the variational equations.
pub const D: usize = N * (N + 1);
/// Spring between neighbours.
pub const K: f64 = 4.0;
/// Cubic spring at each mass.
pub const BETA: f64 = 2.0;
/// Damping.
pub const C: f64 = 0.1;

/// The chain.
pub struct Chain {
    /// Whether it declares its Jacobian analytic.
    pub analytic: bool,
}

impl System<N> for Chain {
    fn rhs(&self, _t: f64, x: &[f64; N], dx: &mut [f64; N]) {
        let q = |i: usize| if i < M { x[i] } else { 0.0 };
        for i in 0..M {
            let left = if i == 0 { 0.0 } else { q(i - 1) };
            dx[i] = x[M + i];
            dx[M + i] =
                K * (left - 2.0 * x[i] + q(i + 1)) - BETA * x[i] * x[i] * x[i] - C * x[M + i];
        }
    }
    fn jacobian(&self, t: f64, x: &[f64; N], jac: &mut [[f64; N]; N]) {
        if !self.analytic {
            // What the trait's default does (forward differences), written out because the
            // default cannot be called from an override.
            return Plain.jacobian(t, x, jac);
        }
        *jac = [[0.0; N]; N];
        for i in 0..M {
            jac[i][M + i] = 1.0;
            jac[M + i][i] = -2.0 * K - 3.0 * BETA * x[i] * x[i];
            if i > 0 {
                jac[M + i][i - 1] = K;
            }
            if i + 1 < M {
                jac[M + i][i + 1] = K;
            }
            jac[M + i][M + i] = -C;
        }
    }
    fn has_analytic_jacobian(&self) -> bool {
        self.analytic
    }
    fn autonomous(&self) -> bool {
        true
    }
}

/// The chain with the trait's default (finite-difference) Jacobian.
pub struct Plain;

impl System<N> for Plain {
    fn rhs(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]) {
        Chain { analytic: false }.rhs(t, x, dx)
    }
}

/// The start: a displaced first and fifth mass, large enough for the cubic springs to matter.
pub fn x0() -> [f64; N] {
    let mut x = [0.0; N];
    x[0] = 0.8;
    x[4] = -0.5;
    x[M + 2] = 0.3;
    x
}
