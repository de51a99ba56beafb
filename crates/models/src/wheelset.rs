//! The rolling railway wheelset of Knudsen, Feldberg & True (1992), eqs (1)-(14).
//!
//! State `x = (x1, x2, x3, x4) = (x, dx/dt, phi, dphi/dt)`: lateral displacement (m), lateral
//! velocity (m/s), yaw angle (rad), yaw rate (rad/s). With the creepages (1)-(2),
//!
//! ```text
//! xi_x = x2 / V - x3,            p = xi_x / Psi,
//! xi_y = a x4 / V + lambda x1 / r0,   q = xi_y / Phi,
//! ```
//!
//! the creep forces `(F_x, F_y) = F(p, q)` of a [`CreepLaw`] (default eqs (3)-(7)) and the flange
//! force `F_T(x1)` of a [`FlangeLaw`] (default eq (8)), the equations of motion (9)-(10) in first
//! order form (11)-(14) are
//!
//! ```text
//! x1' = x2,
//! x2' = -2 (k1/m) x1 - (2/m) F_x - (1/m) F_T(x1),
//! x3' = x4,
//! x4' = -2 (k2 d1^2 / I) x3 - 2 (a/I) F_y.
//! ```
//!
//! The analytic Jacobian follows by the chain rule through `p` and `q`
//! (`dp/dx2 = 1/(V Psi)`, `dp/dx3 = -1/Psi`, `dq/dx1 = lambda/(r0 Phi)`, `dq/dx4 = a/(V Phi)`).
//! The vector field is continuous; its Jacobian jumps on the flange law's kinks, declared as the
//! switching surfaces `x1 - delta = 0` and `x1 + delta = 0` (exactly on a surface the Jacobian
//! takes the flange law's documented side: the dead band for [`DeadBandSpring`]; the integrator
//! restarts off the surface, so this matters only for a state placed on it). With odd laws the
//! field is equivariant under `S x = -x` ([`Symmetry`]). At the trivial solution `x = 0` the Jacobian is
//! the linearisation [`Wheelset::linearised_jacobian`], whose eigenvalues cross the imaginary
//! axis at the Hopf speed (10.0504 m/s for table 1).

use hunting_ode::System;

use crate::creep::{CreepLaw, VermeulenJohnson};
use crate::error::ParamError;
use crate::flange::{DeadBandSpring, FlangeLaw};
pub use crate::params::Params;
use crate::params::{PARAMETER_NAMES, parameter_index};
use crate::traits::{Parametric, Symmetry};

/// Coefficients of eqs (1)-(2) and (11)-(14), precomputed from [`Params`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Coefficients {
    /// `1 / (V Psi)`: `dp/dx2`.
    p_x2: f64,
    /// `1 / Psi`: `-dp/dx3`.
    p_x3: f64,
    /// `lambda / (r0 Phi)`: `dq/dx1`.
    q_x1: f64,
    /// `a / (V Phi)`: `dq/dx4`.
    q_x4: f64,
    /// `2 k1 / m`.
    spring_x: f64,
    /// `2 / m`.
    creep_x: f64,
    /// `1 / m`.
    flange_x: f64,
    /// `2 k2 d1^2 / I`.
    spring_yaw: f64,
    /// `2 a / I`.
    creep_yaw: f64,
}

impl Coefficients {
    fn new(p: &Params) -> Self {
        Self {
            p_x2: 1.0 / (p.v * p.psi),
            p_x3: 1.0 / p.psi,
            q_x1: p.lambda / (p.r0 * p.phi),
            q_x4: p.a / (p.v * p.phi),
            spring_x: 2.0 * p.k1 / p.m,
            creep_x: 2.0 / p.m,
            flange_x: 1.0 / p.m,
            spring_yaw: 2.0 * p.k2 * p.d1 * p.d1 / p.inertia,
            creep_yaw: 2.0 * p.a / p.inertia,
        }
    }
}

/// The wheelset model, generic over its creep and flange laws; a validated parameter set.
///
/// `Wheelset::new(params)` builds the paper's model ([`VermeulenJohnson`],
/// [`DeadBandSpring`]); [`Wheelset::with_laws`] any other combination, e.g.
/// `Wheelset::<LinearKalker>::with_laws(params)`.
#[derive(Debug, Clone)]
pub struct Wheelset<C: CreepLaw = VermeulenJohnson, F: FlangeLaw = DeadBandSpring> {
    params: Params,
    creep: C,
    flange: F,
    k: Coefficients,
}

impl Wheelset {
    /// The paper's model (Vermeulen-Johnson creep, dead-band flange spring) with `params`.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] for the first parameter outside its range.
    pub fn new(params: Params) -> Result<Self, ParamError> {
        Self::with_laws(params)
    }
}

impl<C: CreepLaw, F: FlangeLaw> Wheelset<C, F> {
    /// The model with creep law `C` and flange law `F`, both built from `params`.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] for the first parameter outside its range.
    pub fn with_laws(params: Params) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            creep: C::from_params(&params),
            flange: F::from_params(&params),
            k: Coefficients::new(&params),
            params,
        })
    }

    /// The (validated) parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Replaces all parameters after validating them; on error nothing changes.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] for the first parameter outside its range.
    pub fn set_params(&mut self, params: Params) -> Result<(), ParamError> {
        *self = Self::with_laws(params)?;
        Ok(())
    }

    /// The creep force law in use.
    pub fn creep_law(&self) -> &C {
        &self.creep
    }

    /// The flange force law in use.
    pub fn flange_law(&self) -> &F {
        &self.flange
    }

    /// The normalised creepages `(p, q) = (xi_x / Psi, xi_y / Phi)` at state `x`, eqs (1)-(3).
    #[inline]
    pub fn creepages(&self, x: &[f64; 4]) -> (f64, f64) {
        let k = &self.k;
        let p = x[1] * k.p_x2 - x[2] * k.p_x3;
        let q = x[3] * k.q_x4 + x[0] * k.q_x1;
        (p, q)
    }

    /// The vector field, eqs (11)-(14), with the flange force `ft` (eq (8), or its continued
    /// piece): the creep forces enter through [`CreepLaw::opposed`].
    #[inline]
    fn field(&self, x: &[f64; 4], ft: f64, dx: &mut [f64; 4]) {
        let k = &self.k;
        let (p, q) = self.creepages(x);
        let [d1, d3] = self.creep.opposed(
            p,
            q,
            [k.creep_x, k.creep_yaw],
            [-k.spring_x * x[0] - k.flange_x * ft, -k.spring_yaw * x[2]],
        );
        dx[0] = x[1];
        dx[1] = d1;
        dx[2] = x[3];
        dx[3] = d3;
    }

    /// The Jacobian of the vector field at the trivial solution `x = 0`: the linearisation whose
    /// eigenvalues decide the linear stability (section 5 of the paper). Equal to
    /// [`System::jacobian`] at `x = 0`.
    pub fn linearised_jacobian(&self) -> [[f64; 4]; 4] {
        let k = &self.k;
        let c = self.creep.force_with_derivatives(0.0, 0.0);
        let ft = self.flange.derivative(0.0);
        // Linearised forces: F_x = c11 p + c12 q, F_y = c21 p + c22 q.
        let (c11, c12, c21, c22) = (c.dfx_dp, c.dfx_dq, c.dfy_dp, c.dfy_dq);
        [
            [0.0, 1.0, 0.0, 0.0],
            [
                -k.spring_x - k.creep_x * c12 * k.q_x1 - k.flange_x * ft,
                -k.creep_x * c11 * k.p_x2,
                k.creep_x * c11 * k.p_x3,
                -k.creep_x * c12 * k.q_x4,
            ],
            [0.0, 0.0, 0.0, 1.0],
            [
                -k.creep_yaw * c22 * k.q_x1,
                -k.creep_yaw * c21 * k.p_x2,
                -k.spring_yaw + k.creep_yaw * c21 * k.p_x3,
                -k.creep_yaw * c22 * k.q_x4,
            ],
        ]
    }
}

impl<C: CreepLaw, F: FlangeLaw> System<4> for Wheelset<C, F> {
    #[inline]
    fn rhs(&self, _t: f64, x: &[f64; 4], dx: &mut [f64; 4]) {
        self.field(x, self.flange.force(x[0]), dx);
    }

    #[inline]
    fn jacobian(&self, _t: f64, x: &[f64; 4], jac: &mut [[f64; 4]; 4]) {
        let k = &self.k;
        let (p, q) = self.creepages(x);
        let c = self.creep.force_with_derivatives(p, q);
        let ft = self.flange.derivative(x[0]);
        *jac = [
            [0.0, 1.0, 0.0, 0.0],
            [
                -k.spring_x - k.creep_x * c.dfx_dq * k.q_x1 - k.flange_x * ft,
                -k.creep_x * c.dfx_dp * k.p_x2,
                k.creep_x * c.dfx_dp * k.p_x3,
                -k.creep_x * c.dfx_dq * k.q_x4,
            ],
            [0.0, 0.0, 0.0, 1.0],
            [
                -k.creep_yaw * c.dfy_dq * k.q_x1,
                -k.creep_yaw * c.dfy_dp * k.p_x2,
                -k.spring_yaw + k.creep_yaw * c.dfy_dp * k.p_x3,
                -k.creep_yaw * c.dfy_dq * k.q_x4,
            ],
        ];
    }

    /// The flange law's pieces continue ([`FlangeLaw::continues_pieces`]); the creep law has no
    /// kinks.
    fn continues_pieces(&self) -> bool {
        self.flange.continues_pieces() && self.flange.kink_count() <= 64
    }

    /// Eqs (11)-(14) with the flange force of the piece `mode` (bit `i`: `x1 > kink_i`),
    /// continued beyond its kinks ([`FlangeLaw::force_in_piece`]).
    #[inline]
    fn rhs_in_mode(&self, _t: f64, x: &[f64; 4], mode: u64, dx: &mut [f64; 4]) {
        self.field(x, self.flange.force_in_piece(x[0], mode), dx);
    }

    #[inline]
    fn jacobian_in_mode(&self, t: f64, x: &[f64; 4], mode: u64, jac: &mut [[f64; 4]; 4]) {
        self.jacobian(t, x, jac);
        let jump = self.flange.derivative_in_piece(x[0], mode) - self.flange.derivative(x[0]);
        jac[1][0] -= self.k.flange_x * jump;
    }

    /// The surfaces `x1 - kink_i` are affine.
    fn surfaces_affine(&self) -> bool {
        true
    }

    /// One surface per kink of the flange law (2 for [`DeadBandSpring`]).
    fn surface_count(&self) -> usize {
        self.flange.kink_count()
    }

    /// `x1 - kink_i`: for [`DeadBandSpring`], surface 0 is `x1 - delta`, surface 1 `x1 + delta`.
    ///
    /// # Panics
    /// If `i >= surface_count()` (a programmer error).
    fn surface(&self, i: usize, _t: f64, x: &[f64; 4]) -> f64 {
        x[0] - self.flange.kink(i)
    }

    /// The equations (11)-(14) do not contain `t`.
    fn autonomous(&self) -> bool {
        true
    }

    /// `jacobian` and `jacobian_in_mode` above are analytic.
    fn has_analytic_jacobian(&self) -> bool {
        true
    }

    /// Every surface is a level of `x1`: `(0, kink_i)`.
    fn surface_axis(&self, i: usize) -> Option<(usize, f64)> {
        Some((0, self.flange.kink(i)))
    }
}

impl<C: CreepLaw, F: FlangeLaw> Symmetry<4> for Wheelset<C, F> {
    /// `S x = -x`: the track is symmetric and the laws are odd.
    fn symmetry(&self, x: &[f64; 4]) -> [f64; 4] {
        [-x[0], -x[1], -x[2], -x[3]]
    }
}

impl<C: CreepLaw, F: FlangeLaw> Parametric for Wheelset<C, F> {
    fn parameter_names(&self) -> &'static [&'static str] {
        &PARAMETER_NAMES
    }

    fn get(&self, name: &str) -> Result<f64, ParamError> {
        self.params.get(name)
    }

    /// Sets one parameter (validated) and rebuilds the laws and coefficients; on error nothing
    /// changes.
    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let index = parameter_index(name)?;
        let mut params = self.params;
        params.set_value(index, value)?;
        self.creep = C::from_params(&params);
        self.flange = F::from_params(&params);
        self.k = Coefficients::new(&params);
        self.params = params;
        Ok(())
    }
}
