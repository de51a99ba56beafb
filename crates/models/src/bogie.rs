//! A Cooperrider-type two-axle bogie: 7 degrees of freedom, 14 first-order equations
//! (`reference/bogie-model.md`; N. K. Cooperrider 1972, as used by Kaas-Petersen 1986). **A
//! reconstruction**: Kaas-Petersen's parameter table and equations are not available
//! ([`RECONSTRUCTION_NOTE`]); the parameters come in three named sets ([`BogieSet`]).
//!
//! State `y = (q1, ..., q7, q1', ..., q7')`, SI units: leading wheelset lateral `q1` (m) and yaw
//! `q2` (rad), trailing wheelset lateral `q3` and yaw `q4`, frame lateral `q5`, yaw `q6` and
//! roll `q7`; `y_i' = y_{i+7}` for `i = 1..7`.
//!
//! Each wheelset `(q, psi)` (`(q1, q2)` and `(q3, q4)`) has the 1992 paper's laws, eqs (1)-(8):
//! the creepages (1)-(2) `xi_lat = q'/V - psi`, `xi_long = a psi'/V + lambda q / r0`, normalised
//! `p = xi_lat / Psi`, `s = xi_long / Phi`, the creep forces `(F_lat, F_long) = F(p, s)` of a
//! [`CreepLaw`] built from `C = GpiAeBe` and `muN` (default [`VermeulenJohnson`], eqs (3)-(7)),
//! and the flange force `F_T(q)` of a [`FlangeLaw`] built from `k0`, `delta` (default
//! [`DeadBandSpring`], eq (8)): the wheelset's own law code. With the spring deflections
//!
//! ```text
//! e1 = q1 - q5 - b q6 - s1 h1 q7,   e3 = q3 - q5 + b q6 - s1 h1 q7,
//! w2 = q2 - q6,   w4 = q4 - q6,     es = q5 + s2 h2 q7,
//! ```
//!
//! the equations of motion are (per-side spring constants, per-wheel creep forces, as (9)-(10))
//!
//! ```text
//! m_w  q1'' = -2 k_py e1 - 2 F_lat,1 - F_T(q1)
//! I_wz q2'' = -2 k_px d1^2 w2 - 2 a F_long,1
//! m_w  q3'' = -2 k_py e3 - 2 F_lat,3 - F_T(q3)
//! I_wz q4'' = -2 k_px d1^2 w4 - 2 a F_long,3
//! m_f  q5'' =  2 k_py (e1 + e3) - 2 k_sy es - 2 D_sy es'
//! I_fz q6'' =  2 b k_py (e1 - e3) + 2 k_px d1^2 (w2 + w4) - 2 k_sx d2^2 q6
//! I_fx q7'' =  2 s1 h1 k_py (e1 + e3) - 2 s2 h2 (k_sy es + D_sy es') - 2 k_sz d2^2 q7
//!              - 2 D_sz d2^2 q7'
//! ```
//!
//! The suspension forces are `-dU/dq - dR/dq'` of the spring energy
//! `U = k_py (e1^2 + e3^2) + k_px d1^2 (w2^2 + w4^2) + k_sy es^2 + k_sx d2^2 q6^2 + k_sz d2^2 q7^2`
//! and the dissipation function `R = D_sy es'^2 + D_sz d2^2 q7'^2`; the Jacobian's suspension
//! block is built from these (`-M^{-1} K`, `-M^{-1} D` with `K = sum k_j g_j g_j^T` over the
//! deflections `e_j = g_j . q`), so `K` and `D` are symmetric by construction, and the field
//! above is checked against it by finite differences. The creep rows add, by the chain rule as
//! for the wheelset, `dp/dq' = 1/(V Psi)`, `dp/dpsi = -1/Psi`, `ds/dq = lambda/(r0 Phi)`,
//! `ds/dpsi' = a/(V Phi)`.
//!
//! The field is continuous; its Jacobian jumps on the flange law's kinks, declared as the four
//! switching surfaces `q1 - delta`, `q1 + delta`, `q3 - delta`, `q3 + delta` (surfaces `0..K`
//! are the kinks of the leading wheelset, `K..2K` of the trailing one, `K` =
//! [`FlangeLaw::kink_count`]). The Vermeulen-Johnson law is C^2 at its saturation circle and
//! C^1 at zero creepage (see [`crate::creep`]), so it needs no surface. With odd laws the field
//! is equivariant under `S y = -y` ([`Symmetry`]).

pub mod params;
pub mod sets;

use hunting_ode::System;

use crate::creep::{CreepForce, CreepLaw, VermeulenJohnson};
use crate::error::ParamError;
use crate::flange::{DeadBandSpring, FlangeLaw};
use crate::traits::{Parametric, Symmetry};
use params::BOGIE_PARAMETER_NAMES;
pub use params::BogieParams;
pub use sets::{BogieSet, RECONSTRUCTION_NOTE};

/// Number of degrees of freedom.
const DOF: usize = 7;

/// The flange contacts of the bogie's switching surfaces (with [`DeadBandSpring`]), surface `i`
/// as entry `i`: `(enter_rising, letter)`, whether a rising crossing of the surface function
/// enters the contact, and the contact's letter. Surfaces 0, 1: the leading wheelset at
/// `q1 = +-delta` (`R`, `L`); 2, 3: the trailing one at `q3 = +-delta` (`r`, `l`).
pub const BOGIE_CONTACTS: [(bool, u8); 4] =
    [(true, b'R'), (false, b'L'), (true, b'r'), (false, b'l')];

/// Names of the 14 state components: the coordinates `q1..q7`, then their rates `dq1..dq7`.
pub const BOGIE_STATE_NAMES: [&str; 14] = [
    "q1", "q2", "q3", "q4", "q5", "q6", "q7", "dq1", "dq2", "dq3", "dq4", "dq5", "dq6", "dq7",
];

/// Units of the 14 state components, in the order of [`BOGIE_STATE_NAMES`].
pub const BOGIE_STATE_UNITS: [&str; 14] = [
    "m", "rad", "m", "rad", "m", "rad", "rad", "m/s", "rad/s", "m/s", "rad/s", "m/s", "rad/s",
    "rad/s",
];

/// Coefficients of the equations of motion, precomputed from [`BogieParams`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Coefficients {
    /// `1 / (V Psi)`, `1 / Psi`, `lambda / (r0 Phi)`, `a / (V Phi)`: the creepage derivatives.
    p_v: f64,
    p_yaw: f64,
    s_q: f64,
    s_yaw_rate: f64,
    /// `1 / m_w`, `2 / m_w`, `2 a / I_wz`, `1 / I_wz`.
    inv_mw: f64,
    creep_lat: f64,
    creep_yaw: f64,
    inv_iwz: f64,
    /// `1 / m_f`, `1 / I_fz`, `1 / I_fx`.
    inv_mf: f64,
    inv_ifz: f64,
    inv_ifx: f64,
    /// Geometry: `b`, `s1 h1`, `s2 h2`.
    b: f64,
    s1h1: f64,
    s2h2: f64,
    /// Per-bogie constants: `2 k_py`, `2 k_px d1^2`, `2 k_sy`, `2 D_sy`, `2 k_sx d2^2`,
    /// `2 k_sz d2^2`, `2 D_sz d2^2`.
    kpy2: f64,
    kpx2: f64,
    ksy2: f64,
    dsy2: f64,
    ksx2: f64,
    ksz2: f64,
    dsz2: f64,
    /// The suspension rows of the Jacobian, `[-M^{-1} K | -M^{-1} D]`, from the energy form.
    suspension: [[f64; 2 * DOF]; DOF],
}

impl Coefficients {
    fn new(p: &BogieParams) -> Self {
        let d1 = p.d1 * p.d1;
        let d2 = p.d2 * p.d2;
        let mut k = Self {
            p_v: 1.0 / (p.v * p.psi),
            p_yaw: 1.0 / p.psi,
            s_q: p.lambda / (p.r0 * p.phi),
            s_yaw_rate: p.a / (p.v * p.phi),
            inv_mw: 1.0 / p.m_w,
            creep_lat: 2.0 / p.m_w,
            creep_yaw: 2.0 * p.a / p.i_wz,
            inv_iwz: 1.0 / p.i_wz,
            inv_mf: 1.0 / p.m_f,
            inv_ifz: 1.0 / p.i_fz,
            inv_ifx: 1.0 / p.i_fx,
            b: p.b,
            s1h1: p.s1 * p.h1,
            s2h2: p.s2 * p.h2,
            kpy2: 2.0 * p.k_py,
            kpx2: 2.0 * p.k_px * d1,
            ksy2: 2.0 * p.k_sy,
            dsy2: 2.0 * p.d_sy,
            ksx2: 2.0 * p.k_sx * d2,
            ksz2: 2.0 * p.k_sz * d2,
            dsz2: 2.0 * p.d_sz * d2,
            suspension: [[0.0; 2 * DOF]; DOF],
        };
        k.suspension = k.suspension_rows(p);
        k
    }

    /// `[-M^{-1} K | -M^{-1} D]` with `K = sum_j c_j g_j g_j^T`, `D` likewise: the Hessians of
    /// the spring energy `U` and of the dissipation function `R` (module docs).
    fn suspension_rows(&self, p: &BogieParams) -> [[f64; 2 * DOF]; DOF] {
        let (b, h1, h2) = (self.b, self.s1h1, self.s2h2);
        let unit =
            |i: usize| -> [f64; DOF] { std::array::from_fn(|j| f64::from(u8::from(i == j))) };
        let springs: [(f64, [f64; DOF]); 7] = [
            (self.kpy2, [1.0, 0.0, 0.0, 0.0, -1.0, -b, -h1]),
            (self.kpy2, [0.0, 0.0, 1.0, 0.0, -1.0, b, -h1]),
            (self.kpx2, [0.0, 1.0, 0.0, 0.0, 0.0, -1.0, 0.0]),
            (self.kpx2, [0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0]),
            (self.ksy2, [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, h2]),
            (self.ksx2, unit(5)),
            (self.ksz2, unit(6)),
        ];
        let dampers: [(f64, [f64; DOF]); 2] = [
            (self.dsy2, [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, h2]),
            (self.dsz2, unit(6)),
        ];
        let mass = [p.m_w, p.i_wz, p.m_w, p.i_wz, p.m_f, p.i_fz, p.i_fx];
        let hessian = |terms: &[(f64, [f64; DOF])], i: usize, j: usize| -> f64 {
            terms.iter().map(|(c, g)| c * g[i] * g[j]).sum()
        };
        std::array::from_fn(|i| {
            std::array::from_fn(|j| {
                let h = if j < DOF {
                    hessian(&springs, i, j)
                } else {
                    hessian(&dampers, i, j - DOF)
                };
                -h / mass[i]
            })
        })
    }
}

/// The bogie model, generic over its creep and flange laws (the same laws, and code, as the
/// [`crate::Wheelset`]'s); a validated parameter set.
///
/// `Bogie::new(params)` builds it with [`VermeulenJohnson`] and [`DeadBandSpring`];
/// [`Bogie::with_laws`] any other combination.
#[derive(Debug, Clone)]
pub struct Bogie<C: CreepLaw = VermeulenJohnson, F: FlangeLaw = DeadBandSpring> {
    params: BogieParams,
    creep: C,
    flange: F,
    k: Coefficients,
}

impl Bogie {
    /// The bogie with the paper's laws (Vermeulen-Johnson creep, dead-band flange spring).
    ///
    /// # Errors
    /// [`ParamError::Invalid`] for the first parameter outside its range.
    pub fn new(params: BogieParams) -> Result<Self, ParamError> {
        Self::with_laws(params)
    }

    /// The bogie with the paper's laws and the built-in parameter set `set` (`V` = 70 mph).
    pub fn from_set(set: BogieSet) -> Self {
        Self::new(set.params()).expect("the built-in parameter sets are valid (tested)")
    }
}

impl<C: CreepLaw, F: FlangeLaw> Bogie<C, F> {
    /// The bogie with creep law `C` and flange law `F`, built from `params`' `GpiAeBe`, `muN`
    /// ([`BogieParams::creep_params`]) and `k0`, `delta` ([`BogieParams::flange_params`]).
    ///
    /// # Errors
    /// [`ParamError::Invalid`] for the first parameter outside its range.
    pub fn with_laws(params: BogieParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            creep: C::from_creep_params(&params.creep_params()),
            flange: F::from_flange_params(&params.flange_params()),
            k: Coefficients::new(&params),
            params,
        })
    }

    /// The (validated) parameters.
    pub fn params(&self) -> &BogieParams {
        &self.params
    }

    /// Replaces all parameters after validating them; on error nothing changes.
    ///
    /// # Errors
    /// [`ParamError::Invalid`] for the first parameter outside its range.
    pub fn set_params(&mut self, params: BogieParams) -> Result<(), ParamError> {
        *self = Self::with_laws(params)?;
        Ok(())
    }

    /// The creep force law in use (the same for both wheelsets).
    pub fn creep_law(&self) -> &C {
        &self.creep
    }

    /// The flange force law in use (the same for both wheelsets).
    pub fn flange_law(&self) -> &F {
        &self.flange
    }

    /// Which parameter set is in use, and that the model is a reconstruction: one line for
    /// outputs ([`BogieParams::provenance`]).
    pub fn provenance(&self) -> String {
        self.params.provenance()
    }

    /// The normalised creepages `(p, s) = (xi_lat / Psi, xi_long / Phi)` of the leading
    /// (`[0]`) and the trailing (`[1]`) wheelset at state `y`, eqs (1)-(3).
    #[inline]
    pub fn creepages(&self, y: &[f64; 14]) -> [(f64, f64); 2] {
        [self.creepage(y, 0, 1), self.creepage(y, 2, 3)]
    }

    /// The normalised creepages of the wheelset with lateral coordinate `l` and yaw `w`.
    #[inline]
    fn creepage(&self, y: &[f64; 14], l: usize, w: usize) -> (f64, f64) {
        let k = &self.k;
        let p = y[l + DOF] * k.p_v - y[w] * k.p_yaw;
        let s = y[w + DOF] * k.s_yaw_rate + y[l] * k.s_q;
        (p, s)
    }

    /// The vector field with the flange forces `ft1` on the leading and `ft3` on the trailing
    /// wheelset (eq (8), or its continued pieces).
    #[inline]
    fn field(&self, y: &[f64; 14], ft1: f64, ft3: f64, dy: &mut [f64; 14]) {
        let k = &self.k;
        let [q1, q2, q3, q4, q5, q6, q7] = [y[0], y[1], y[2], y[3], y[4], y[5], y[6]];
        let e1 = q1 - q5 - k.b * q6 - k.s1h1 * q7;
        let e3 = q3 - q5 + k.b * q6 - k.s1h1 * q7;
        let (fe1, fe3) = (k.kpy2 * e1, k.kpy2 * e3);
        let (mw2, mw4) = (k.kpx2 * (q2 - q6), k.kpx2 * (q4 - q6));
        let fs = k.ksy2 * (q5 + k.s2h2 * q7) + k.dsy2 * (y[11] + k.s2h2 * y[13]);
        let scale = [k.creep_lat, k.creep_yaw];
        let (p1, s1) = self.creepage(y, 0, 1);
        let [a1, a2] =
            self.creep
                .opposed(p1, s1, scale, [-(fe1 + ft1) * k.inv_mw, -mw2 * k.inv_iwz]);
        let (p3, s3) = self.creepage(y, 2, 3);
        let [a3, a4] =
            self.creep
                .opposed(p3, s3, scale, [-(fe3 + ft3) * k.inv_mw, -mw4 * k.inv_iwz]);
        dy[..DOF].copy_from_slice(&y[DOF..]);
        dy[7] = a1;
        dy[8] = a2;
        dy[9] = a3;
        dy[10] = a4;
        dy[11] = (fe1 + fe3 - fs) * k.inv_mf;
        dy[12] = (k.b * (fe1 - fe3) + mw2 + mw4 - k.ksx2 * q6) * k.inv_ifz;
        dy[13] = (k.s1h1 * (fe1 + fe3) - k.s2h2 * fs - k.ksz2 * q7 - k.dsz2 * y[13]) * k.inv_ifx;
    }

    /// Adds the creep terms of the wheelset `(l, w)` with forces `c` to the Jacobian.
    #[inline]
    fn add_creep_rows(&self, c: &CreepForce, l: usize, w: usize, jac: &mut [[f64; 14]; 14]) {
        let k = &self.k;
        let (rl, rw) = (l + DOF, w + DOF);
        for (row, scale, dfdp, dfds) in [
            (rl, k.creep_lat, c.dfx_dp, c.dfx_dq),
            (rw, k.creep_yaw, c.dfy_dp, c.dfy_dq),
        ] {
            jac[row][l] -= scale * dfds * k.s_q;
            jac[row][w] += scale * dfdp * k.p_yaw;
            jac[row][rl] -= scale * dfdp * k.p_v;
            jac[row][rw] -= scale * dfds * k.s_yaw_rate;
        }
    }

    /// The Jacobian with flange stiffnesses `dft1`, `dft3` (`dF_T/dq` of each wheelset).
    #[inline]
    fn jacobian_with(&self, y: &[f64; 14], dft1: f64, dft3: f64, jac: &mut [[f64; 14]; 14]) {
        *jac = [[0.0; 14]; 14];
        for i in 0..DOF {
            jac[i][i + DOF] = 1.0;
            jac[i + DOF] = self.k.suspension[i];
        }
        let [(p1, s1), (p3, s3)] = self.creepages(y);
        self.add_creep_rows(&self.creep.force_with_derivatives(p1, s1), 0, 1, jac);
        self.add_creep_rows(&self.creep.force_with_derivatives(p3, s3), 2, 3, jac);
        jac[7][0] -= self.k.inv_mw * dft1;
        jac[9][2] -= self.k.inv_mw * dft3;
    }

    /// The Jacobian at the trivial solution `y = 0`, whose eigenvalues decide the linear
    /// stability; equal to [`System::jacobian`] there.
    pub fn linearised_jacobian(&self) -> [[f64; 14]; 14] {
        let mut jac = [[0.0; 14]; 14];
        self.jacobian(0.0, &[0.0; 14], &mut jac);
        jac
    }

    /// The flange law's pieces of the two wheelsets in `mode` (bits `0..K`, `K..2K`).
    #[inline]
    fn pieces(&self, mode: u64) -> (u64, u64) {
        let kinks = self.flange.kink_count();
        let mask = (1u64 << kinks) - 1;
        (mode & mask, (mode >> kinks) & mask)
    }

    /// `(coordinate, kink)` of switching surface `i`: the leading wheelset's `q1` for `i < K`,
    /// the trailing one's `q3` after.
    #[inline]
    fn surface_level(&self, i: usize) -> (usize, f64) {
        let kinks = self.flange.kink_count();
        if i < kinks {
            (0, self.flange.kink(i))
        } else {
            (2, self.flange.kink(i - kinks))
        }
    }
}

impl<C: CreepLaw, F: FlangeLaw> System<14> for Bogie<C, F> {
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64; 14], dy: &mut [f64; 14]) {
        self.field(y, self.flange.force(y[0]), self.flange.force(y[2]), dy);
    }

    #[inline]
    fn jacobian(&self, _t: f64, y: &[f64; 14], jac: &mut [[f64; 14]; 14]) {
        let f = &self.flange;
        self.jacobian_with(y, f.derivative(y[0]), f.derivative(y[2]), jac);
    }

    /// The flange law's pieces continue ([`FlangeLaw::continues_pieces`]) and the two
    /// wheelsets' kinks fit the 64 bits of a mode; the creep law has no kinks.
    fn continues_pieces(&self) -> bool {
        self.flange.continues_pieces() && self.flange.kink_count() <= 32
    }

    /// The field with each wheelset's flange force on its piece of `mode` (bits `0..K`: `q1 >
    /// kink_i`; bits `K..2K`: `q3 > kink_i`), continued beyond its kinks.
    #[inline]
    fn rhs_in_mode(&self, _t: f64, y: &[f64; 14], mode: u64, dy: &mut [f64; 14]) {
        let (m1, m3) = self.pieces(mode);
        let f = &self.flange;
        self.field(
            y,
            f.force_in_piece(y[0], m1),
            f.force_in_piece(y[2], m3),
            dy,
        );
    }

    #[inline]
    fn jacobian_in_mode(&self, _t: f64, y: &[f64; 14], mode: u64, jac: &mut [[f64; 14]; 14]) {
        let (m1, m3) = self.pieces(mode);
        let f = &self.flange;
        let (d1, d3) = (
            f.derivative_in_piece(y[0], m1),
            f.derivative_in_piece(y[2], m3),
        );
        self.jacobian_with(y, d1, d3, jac);
    }

    /// The surfaces `q1 - kink_i`, `q3 - kink_i` are affine.
    fn surfaces_affine(&self) -> bool {
        true
    }

    /// Two surfaces per kink of the flange law (4 for [`DeadBandSpring`]).
    fn surface_count(&self) -> usize {
        2 * self.flange.kink_count()
    }

    /// For [`DeadBandSpring`]: surface 0 is `q1 - delta`, 1 `q1 + delta`, 2 `q3 - delta`, 3
    /// `q3 + delta`.
    ///
    /// # Panics
    /// If `i >= surface_count()` (a programmer error).
    fn surface(&self, i: usize, _t: f64, y: &[f64; 14]) -> f64 {
        let (k, level) = self.surface_level(i);
        y[k] - level
    }

    /// The equations do not contain `t`.
    fn autonomous(&self) -> bool {
        true
    }

    /// `jacobian` and `jacobian_in_mode` above are analytic.
    fn has_analytic_jacobian(&self) -> bool {
        true
    }

    /// Every surface is a level of `q1` (component 0) or `q3` (component 2).
    fn surface_axis(&self, i: usize) -> Option<(usize, f64)> {
        Some(self.surface_level(i))
    }
}

impl<C: CreepLaw, F: FlangeLaw> Symmetry<14> for Bogie<C, F> {
    /// `S y = -y`: the track is symmetric and the laws are odd.
    fn symmetry(&self, y: &[f64; 14]) -> [f64; 14] {
        y.map(|v| -v)
    }
}

impl<C: CreepLaw, F: FlangeLaw> Parametric for Bogie<C, F> {
    fn parameter_names(&self) -> &'static [&'static str] {
        &BOGIE_PARAMETER_NAMES
    }

    /// A stored parameter, or the derived shear modulus `G`.
    fn get(&self, name: &str) -> Result<f64, ParamError> {
        self.params.get(name)
    }

    /// Sets one parameter (validated; also `G`) and rebuilds the laws and coefficients; on
    /// error nothing changes.
    fn set(&mut self, name: &str, value: f64) -> Result<(), ParamError> {
        let mut params = self.params;
        params.set(name, value)?;
        self.creep = C::from_creep_params(&params.creep_params());
        self.flange = F::from_flange_params(&params.flange_params());
        self.k = Coefficients::new(&params);
        self.params = params;
        Ok(())
    }
}
