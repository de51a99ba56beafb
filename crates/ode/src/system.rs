//! Vector fields over fixed-size states.
//!
//! A [`System`] provides `f(t, x)`, its Jacobian `J = df/dx` (forward differences by default,
//! an analytic one where the model supplies it and says so with
//! [`System::has_analytic_jacobian`], which the stiff methods require) and its switching
//! surfaces `s_i(t, x) = 0`, the
//! places where the vector field is continuous but not differentiable. The integrator locates
//! every zero of every `s_i` along the solution and restarts the step there, so that no step
//! straddles a kink.
//!
//! ## Smooth pieces (modes)
//! Between its switching surfaces the vector field is smooth; a system may also say how each
//! smooth piece continues beyond its surfaces ([`System::continues_pieces`],
//! [`System::rhs_in_mode`]). A [`Mode`] names a piece by the signs of the surfaces (bit `i`
//! set when `s_i > 0`). The integrator then evaluates every stage of a step on the piece its
//! start lies in, so the step integrates a smooth field even where it runs past a surface; the
//! solution of that field agrees with the true one up to the first crossing, which is located
//! on the step's dense output; the step is redone to end there and the solution restarts on
//! the next piece. This is the classical treatment of discontinuous right-hand sides by
//! switching functions (Hairer, Norsett & Wanner, *Solving ODEs I*, II.6, "Discontinuous
//! equations"): no step is rejected because it runs past a kink.
//!
//! [`Variational`] augments a system with its variational equations
//! `Phi' = J(t, x) Phi, Phi(t0) = I`, stored column-major after `x` in a state of dimension
//! `D = N (N + 1)`. Because the vector field is continuous across the switching surfaces, the
//! fundamental matrix needs no saltation correction there, only the Jacobian of the side the
//! solution is on; the integrator restarts on the far side of each surface so that this holds.

/// A smooth piece of a vector field: bit `i` is set when switching surface `i` is positive
/// (`s_i(t, x) > 0`). Only the first 64 surfaces are represented.
pub type Mode = u64;

/// The [`Mode`] of `(t, x)`: the signs of the first 64 switching surfaces of `sys`.
#[inline]
pub fn mode_at<const N: usize, S: System<N> + ?Sized>(sys: &S, t: f64, x: &[f64; N]) -> Mode {
    let mut m: Mode = 0;
    for i in 0..sys.surface_count().min(64) {
        if sys.surface(i, t, x) > 0.0 {
            m |= 1 << i;
        }
    }
    m
}

/// A vector field `x' = f(t, x)` on `R^N`.
pub trait System<const N: usize> {
    /// Writes `f(t, x)` into `dx`.
    fn rhs(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]);

    /// Writes the Jacobian `J[i][j] = d f_i / d x_j` at `(t, x)`.
    ///
    /// The default uses forward differences with step `sqrt(eps) * max(|x_j|, 1e-5)`; models
    /// override it with the analytic Jacobian.
    fn jacobian(&self, t: f64, x: &[f64; N], jac: &mut [[f64; N]; N]) {
        let mut f0 = [0.0; N];
        self.rhs(t, x, &mut f0);
        let mut xp = *x;
        let mut f1 = [0.0; N];
        for j in 0..N {
            let h = f64::EPSILON.sqrt() * x[j].abs().max(1e-5);
            xp[j] = x[j] + h;
            self.rhs(t, &xp, &mut f1);
            for i in 0..N {
                jac[i][j] = (f1[i] - f0[i]) / h;
            }
            xp[j] = x[j];
        }
    }

    /// Whether [`System::jacobian`] and [`System::jacobian_in_mode`] are the model's own
    /// (analytic) Jacobian rather than the finite-difference defaults (default `false`).
    ///
    /// The linearly implicit methods ([`crate::method::Rodas4`], [`crate::method::Auto`]) are
    /// exact only with the exact Jacobian; [`crate::Integrator::new`] refuses them for a system
    /// that returns `false` ([`crate::IntegratorError::AnalyticJacobianRequired`]) instead of
    /// silently differencing the vector field. A system that overrides the Jacobian returns
    /// `true`.
    fn has_analytic_jacobian(&self) -> bool {
        false
    }

    /// `Some(n)` when the Jacobian has the structure of the variational equations of an
    /// `n`-dimensional system (default `None`): `N = n (n + 1)`, block lower triangular in
    /// `n x n` blocks, every diagonal block equal to the leading one and every off-diagonal
    /// block in the first block column (as [`Variational`]'s). A linearly implicit method then
    /// factorises only the leading block of `I/(h gamma) - J` and solves by block forward
    /// substitution: `O(n^3)` per factorisation instead of `O(n^6)`.
    fn block_triangular(&self) -> Option<usize> {
        None
    }

    /// Number of switching surfaces.
    fn surface_count(&self) -> usize {
        0
    }

    /// Value of switching surface `i` at `(t, x)`; its zeros are the kinks of the vector field.
    fn surface(&self, _i: usize, _t: f64, _x: &[f64; N]) -> f64 {
        0.0
    }

    /// Whether every switching surface `s_i(t, x)` is affine in `(t, x)` (as `x1 - delta` is;
    /// default `false`). The integrator then screens each step for crossings on the exact
    /// cubic that `s_i` makes along the step's Hermite interpolant, from four values of `s_i`,
    /// instead of evaluating the interpolant at every screening node.
    fn surfaces_affine(&self) -> bool {
        false
    }

    /// `Some((k, level))` when switching surface `i` is the coordinate hyperplane
    /// `s_i(t, x) = x[k] - level`, computed as exactly that difference (default `None`). The
    /// integrator then locates its crossings on component `k` of the dense output alone,
    /// with the same values, bit for bit, as [`System::surface`] on the whole state.
    fn surface_axis(&self, _i: usize) -> Option<(usize, f64)> {
        None
    }

    /// Whether `f` does not depend on `t` (`df/dt = 0`), so that methods which difference `f`
    /// in time (the `df/dt` of [`crate::method::Rodas4`]) can skip that work. `false` by
    /// default, which is always correct; a system that returns `true` must ignore `t` in
    /// [`System::rhs`] and [`System::rhs_in_mode`].
    fn autonomous(&self) -> bool {
        false
    }

    /// Whether [`System::rhs_in_mode`] continues every smooth piece beyond its switching
    /// surfaces (`false` by default: then it is [`System::rhs`], and the integrator instead
    /// redoes a step that runs past a surface so that it ends there). At most 64 surfaces.
    fn continues_pieces(&self) -> bool {
        false
    }

    /// `f(t, x)` of the smooth piece `mode`, continued smoothly beyond its surfaces: equal to
    /// [`System::rhs`] wherever the signs of the surfaces at `x` are those of `mode`.
    fn rhs_in_mode(&self, t: f64, x: &[f64; N], _mode: Mode, dx: &mut [f64; N]) {
        self.rhs(t, x, dx)
    }

    /// The Jacobian of [`System::rhs_in_mode`]: [`System::jacobian`] unless the system
    /// continues its pieces, then forward differences of [`System::rhs_in_mode`] as in
    /// [`System::jacobian`]'s default; models override it with the analytic one.
    fn jacobian_in_mode(&self, t: f64, x: &[f64; N], mode: Mode, jac: &mut [[f64; N]; N]) {
        if !self.continues_pieces() {
            return self.jacobian(t, x, jac);
        }
        let mut f0 = [0.0; N];
        self.rhs_in_mode(t, x, mode, &mut f0);
        let mut xp = *x;
        let mut f1 = [0.0; N];
        for j in 0..N {
            let h = f64::EPSILON.sqrt() * x[j].abs().max(1e-5);
            xp[j] = x[j] + h;
            self.rhs_in_mode(t, &xp, mode, &mut f1);
            for i in 0..N {
                jac[i][j] = (f1[i] - f0[i]) / h;
            }
            xp[j] = x[j];
        }
    }
}

impl<const N: usize, S: System<N> + ?Sized> System<N> for &S {
    #[inline]
    fn rhs(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]) {
        (**self).rhs(t, x, dx)
    }
    #[inline]
    fn jacobian(&self, t: f64, x: &[f64; N], jac: &mut [[f64; N]; N]) {
        (**self).jacobian(t, x, jac)
    }
    fn has_analytic_jacobian(&self) -> bool {
        (**self).has_analytic_jacobian()
    }
    fn block_triangular(&self) -> Option<usize> {
        (**self).block_triangular()
    }
    fn surface_count(&self) -> usize {
        (**self).surface_count()
    }
    #[inline]
    fn surface(&self, i: usize, t: f64, x: &[f64; N]) -> f64 {
        (**self).surface(i, t, x)
    }
    fn surfaces_affine(&self) -> bool {
        (**self).surfaces_affine()
    }
    fn surface_axis(&self, i: usize) -> Option<(usize, f64)> {
        (**self).surface_axis(i)
    }
    fn autonomous(&self) -> bool {
        (**self).autonomous()
    }
    fn continues_pieces(&self) -> bool {
        (**self).continues_pieces()
    }
    #[inline]
    fn rhs_in_mode(&self, t: f64, x: &[f64; N], mode: Mode, dx: &mut [f64; N]) {
        (**self).rhs_in_mode(t, x, mode, dx)
    }
    #[inline]
    fn jacobian_in_mode(&self, t: f64, x: &[f64; N], mode: Mode, jac: &mut [[f64; N]; N]) {
        (**self).jacobian_in_mode(t, x, mode, jac)
    }
}

/// `sys` evaluated on the smooth piece `mode` ([`System::rhs_in_mode`]): what the methods see
/// during one step.
#[derive(Debug, Clone, Copy)]
pub(crate) struct InMode<'a, S: ?Sized> {
    pub(crate) sys: &'a S,
    pub(crate) mode: Mode,
}

impl<const N: usize, S: System<N> + ?Sized> System<N> for InMode<'_, S> {
    #[inline]
    fn rhs(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]) {
        self.sys.rhs_in_mode(t, x, self.mode, dx)
    }
    #[inline]
    fn jacobian(&self, t: f64, x: &[f64; N], jac: &mut [[f64; N]; N]) {
        self.sys.jacobian_in_mode(t, x, self.mode, jac)
    }
    fn has_analytic_jacobian(&self) -> bool {
        self.sys.has_analytic_jacobian()
    }
    fn block_triangular(&self) -> Option<usize> {
        self.sys.block_triangular()
    }
    fn surface_count(&self) -> usize {
        self.sys.surface_count()
    }
    fn surface(&self, i: usize, t: f64, x: &[f64; N]) -> f64 {
        self.sys.surface(i, t, x)
    }
    fn surfaces_affine(&self) -> bool {
        self.sys.surfaces_affine()
    }
    fn surface_axis(&self, i: usize) -> Option<(usize, f64)> {
        self.sys.surface_axis(i)
    }
    fn autonomous(&self) -> bool {
        self.sys.autonomous()
    }
}

/// A system augmented with its variational equations: state `(x, Phi)` of dimension
/// `D = N (N + 1)`, `Phi` stored column-major after `x`.
#[derive(Debug, Clone, Copy)]
pub struct Variational<S, const N: usize, const D: usize> {
    /// The underlying system.
    pub system: S,
}

impl<S: System<N>, const N: usize, const D: usize> Variational<S, N, D> {
    const DIM_OK: () = assert!(D == N * (N + 1), "Variational: D must equal N*(N+1)");

    /// Wraps `system`. Fails to compile unless `D == N * (N + 1)`.
    pub fn new(system: S) -> Self {
        #[allow(clippy::let_unit_value)]
        let () = Self::DIM_OK;
        Self { system }
    }

    /// The augmented initial state `(x0, I)`.
    pub fn initial(x0: &[f64; N]) -> [f64; D] {
        let mut y = [0.0; D];
        y[..N].copy_from_slice(x0);
        for j in 0..N {
            y[N + j * N + j] = 1.0;
        }
        y
    }

    /// Splits an augmented state into `x` and the fundamental matrix `Phi[i][j]`.
    pub fn split(y: &[f64; D]) -> ([f64; N], [[f64; N]; N]) {
        let mut x = [0.0; N];
        x.copy_from_slice(&y[..N]);
        let mut phi = [[0.0; N]; N];
        for j in 0..N {
            for i in 0..N {
                phi[i][j] = y[N + j * N + i];
            }
        }
        (x, phi)
    }
}

impl<S: System<N>, const N: usize, const D: usize> Variational<S, N, D> {
    /// `(f, J Phi)` with `f` and `J` of the piece `mode` (or of the field itself: `None`).
    fn augmented(&self, t: f64, y: &[f64; D], mode: Option<Mode>, dy: &mut [f64; D]) {
        let mut x = [0.0; N];
        x.copy_from_slice(&y[..N]);
        let mut fx = [0.0; N];
        let mut jac = [[0.0; N]; N];
        match mode {
            Some(m) => {
                self.system.rhs_in_mode(t, &x, m, &mut fx);
                self.system.jacobian_in_mode(t, &x, m, &mut jac);
            }
            None => {
                self.system.rhs(t, &x, &mut fx);
                self.system.jacobian(t, &x, &mut jac);
            }
        }
        dy[..N].copy_from_slice(&fx);
        for j in 0..N {
            let col = &y[N + j * N..N + (j + 1) * N];
            for i in 0..N {
                let mut s = 0.0;
                for k in 0..N {
                    s += jac[i][k] * col[k];
                }
                dy[N + j * N + i] = s;
            }
        }
    }
}

impl<S: System<N>, const N: usize, const D: usize> Variational<S, N, D> {
    /// The Jacobian of the augmented field `(f, J Phi)` on the piece `mode`: `J` in the
    /// leading `N x N` block and in every diagonal block (`d(J Phi)/dPhi = I (x) J`), and in
    /// block `j` of the first block column `d(J phi_j)/dx`, `sum_k (dJ_ik/dx_m) Phi_kj`, from
    /// forward differences of the system's Jacobian on the same piece (step
    /// `sqrt(eps) max(|x_m|, 1e-5)`, as the default Jacobian): exact where `J` is, accurate to
    /// about `sqrt(eps)` in the coupling. Every other entry is zero: the structure that
    /// [`System::block_triangular`] announces. Costs `N + 1` Jacobians of the system instead
    /// of the `N (N + 1)` augmented right-hand sides of a difference Jacobian.
    pub fn structured_jacobian(&self, t: f64, y: &[f64; D], mode: Mode, jac: &mut [[f64; D]; D]) {
        let mut x = [0.0; N];
        x.copy_from_slice(&y[..N]);
        let mut j0 = [[0.0; N]; N];
        self.system.jacobian_in_mode(t, &x, mode, &mut j0);
        for row in jac.iter_mut() {
            row.fill(0.0);
        }
        for b in 0..=N {
            for i in 0..N {
                jac[b * N + i][b * N..(b + 1) * N].copy_from_slice(&j0[i]);
            }
        }
        let mut jp = [[0.0; N]; N];
        let mut xp = x;
        for m in 0..N {
            let h = f64::EPSILON.sqrt() * x[m].abs().max(1e-5);
            xp[m] = x[m] + h;
            let h = xp[m] - x[m];
            self.system.jacobian_in_mode(t, &xp, mode, &mut jp);
            xp[m] = x[m];
            for j in 0..N {
                let col = &y[N + j * N..N + (j + 1) * N];
                for i in 0..N {
                    let mut s = 0.0;
                    for k in 0..N {
                        s += (jp[i][k] - j0[i][k]) * col[k];
                    }
                    jac[N + j * N + i][m] = s / h;
                }
            }
        }
    }
}

impl<S: System<N>, const N: usize, const D: usize> System<D> for Variational<S, N, D> {
    fn rhs(&self, t: f64, y: &[f64; D], dy: &mut [f64; D]) {
        self.augmented(t, y, None, dy)
    }

    fn continues_pieces(&self) -> bool {
        self.system.continues_pieces()
    }

    /// The system's: the augmented Jacobian is built from the system's Jacobian
    /// ([`Variational::structured_jacobian`]), exact in its diagonal blocks when `J` is and
    /// accurate to about `sqrt(eps)` in the coupling `d(J Phi)/dx` (a difference of `J`).
    fn has_analytic_jacobian(&self) -> bool {
        self.system.has_analytic_jacobian()
    }

    /// `(J, I (x) J)` on the diagonal and `d(J Phi)/dx` in the first block column.
    fn block_triangular(&self) -> Option<usize> {
        Some(N)
    }

    /// The structured Jacobian of `(f, J Phi)` (see [`Variational::structured_jacobian`]).
    fn jacobian(&self, t: f64, y: &[f64; D], jac: &mut [[f64; D]; D]) {
        let mut x = [0.0; N];
        x.copy_from_slice(&y[..N]);
        let mode = mode_at(&self.system, t, &x);
        self.structured_jacobian(t, y, mode, jac)
    }

    /// The structured Jacobian of the piece `mode`.
    fn jacobian_in_mode(&self, t: f64, y: &[f64; D], mode: Mode, jac: &mut [[f64; D]; D]) {
        self.structured_jacobian(t, y, mode, jac)
    }

    /// The surfaces read `x` only, so they are affine in `(x, Phi)` when they are in `x`.
    fn surfaces_affine(&self) -> bool {
        self.system.surfaces_affine()
    }

    /// The variational equations of the piece `mode`: its Jacobian multiplies `Phi`.
    fn rhs_in_mode(&self, t: f64, y: &[f64; D], mode: Mode, dy: &mut [f64; D]) {
        self.augmented(t, y, Some(mode), dy)
    }

    fn surface_count(&self) -> usize {
        self.system.surface_count()
    }

    fn surface(&self, i: usize, t: f64, y: &[f64; D]) -> f64 {
        let mut x = [0.0; N];
        x.copy_from_slice(&y[..N]);
        self.system.surface(i, t, &x)
    }

    /// The state occupies the first `N` components of `y`, so a coordinate surface of the
    /// system is one of the augmented system on the same component.
    fn surface_axis(&self, i: usize) -> Option<(usize, f64)> {
        self.system.surface_axis(i)
    }

    /// The variational equations of an autonomous system are autonomous.
    fn autonomous(&self) -> bool {
        self.system.autonomous()
    }
}
