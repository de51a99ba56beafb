//! Large states: the variational equations of a 14-state system (`D = 14 * 15 = 210`) by every
//! method on a thread with the default stack, and the refusal of the stiff methods for a
//! system without an analytic Jacobian.
//!
//! The system is a chain of 7 unit masses between fixed walls, linear springs `k` between
//! neighbours, a cubic spring `beta q_i^3` at each mass and linear damping `c`:
//! `q_i'' = k (q_(i-1) - 2 q_i + q_(i+1)) - beta q_i^3 - c q_i'` (`q_0 = q_8 = 0`), state
//! `x = (q_1..q_7, q_1'..q_7')`. The trace of its Jacobian is `-7 c` everywhere, so by
//! Liouville's formula the fundamental matrix has `det Phi(t) = exp(-7 c t)` exactly: a
//! property of the whole `Phi` that each integration must reproduce, besides agreeing with
//! the others on every component of `(x, Phi)`. Rodas4's stiffness bound on these 210 states
//! is computed on the chain's own 14 x 14 Jacobian (the leading block).

#[path = "common/chain.rs"]
mod chain;

use chain::{C, Chain, D, M, N, Plain, x0};
use hunting_ode::linalg::{
    lu_in_place, spectral_radius_bound, spectral_radius_bound_in, zero_matrix,
};
use hunting_ode::method::StepRequest;
use hunting_ode::method::{Auto, Dop853, Family, Rodas4, Verner65};
use hunting_ode::{Integrator, IntegratorError, Method, Options, System, Tolerances, Variational};

/// Integration time.
const T_END: f64 = 4.0;

fn options() -> Options {
    Options::with_tol(1e-9, 1e-12)
}

/// Integrates `(x, Phi)` to [`T_END`] with `method` on a thread of its own with the default
/// stack (`std::thread::spawn`): the final augmented state and the accepted steps.
fn on_a_thread<M: Method<D> + Send + 'static>(method: M, opts: Options) -> (Vec<f64>, u64) {
    std::thread::spawn(move || {
        let var = Variational::<Chain, N, D>::new(Chain { analytic: true });
        let y0 = Variational::<Chain, N, D>::initial(&x0());
        let mut it = Integrator::new(&var, method, 0.0, y0, opts).unwrap();
        it.integrate_to(T_END).unwrap();
        (it.x().to_vec(), it.stats().accepted)
    })
    .join()
    .expect("the integration thread ended normally")
}

/// The determinant of `Phi` from the augmented state `y` (column-major after `x`).
fn det_phi(y: &[f64]) -> f64 {
    let mut a = [[0.0; N]; N];
    for j in 0..N {
        for i in 0..N {
            a[i][j] = y[N + j * N + i];
        }
    }
    let mut perm = [0usize; N];
    assert!(lu_in_place(&mut a, &mut perm), "Phi is singular");
    // The sign of the permutation from its cycles.
    let mut sign = 1.0;
    let mut seen = [false; N];
    for s in 0..N {
        let mut len = 0;
        let mut k = s;
        while !seen[k] {
            seen[k] = true;
            k = perm[k];
            len += 1;
        }
        if len > 0 && len % 2 == 0 {
            sign = -sign;
        }
    }
    (0..N).fold(sign, |d, i| d * a[i][i])
}

#[test]
fn every_method_integrates_210_variational_states_on_a_default_stack_thread() {
    let (reference, _) = on_a_thread(Dop853::<D>::new(), Options::with_tol(1e-12, 1e-14));
    let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let y0 = Variational::<Chain, N, D>::initial(&x0());
    let moved = reference
        .iter()
        .zip(&y0)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let liouville = (-(M as f64) * C * T_END).exp();
    let runs = [
        ("verner65", on_a_thread(Verner65::<D>::new(), options())),
        ("dop853", on_a_thread(Dop853::<D>::new(), options())),
        ("rodas4", on_a_thread(Rodas4::<D>::new(), options())),
        // Starting stiff, so that both of its methods take steps (it switches to the explicit
        // one on this non-stiff problem).
        (
            "auto",
            on_a_thread(Auto::<D>::new().with_mode(Family::Stiff), options()),
        ),
    ];
    // Phi is far from the identity: the test compares something.
    assert!(moved > 0.5, "max |y(T) - y(0)| = {moved}");
    for (name, (y, steps)) in &runs {
        let diff = y
            .iter()
            .zip(&reference)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        let det = det_phi(y);
        eprintln!(
            "{name}: {steps} steps, max |y - y_ref| = {diff:.2e} (scale {scale:.2}), \
             det Phi = {det:.12} against exp(-7 c t) = {liouville:.12}"
        );
        // Global errors of up to a hundred times rtol over this time.
        assert!(diff < 1e-7 * scale, "{name}: {diff:e}");
        assert!(
            (det / liouville - 1.0).abs() < 1e-7,
            "{name}: det Phi = {det}"
        );
    }
    let det_ref = det_phi(&reference);
    assert!((det_ref / liouville - 1.0).abs() < 1e-9, "{det_ref}");
}

#[test]
fn the_stiff_methods_refuse_a_system_without_an_analytic_jacobian() {
    let refused = |r: Result<(), IntegratorError>, method: &str| match r {
        Err(IntegratorError::AnalyticJacobianRequired { method: m }) => assert_eq!(m, method),
        other => panic!("{method}: {other:?}"),
    };
    let plain = |method: &'static str| -> Result<(), IntegratorError> {
        let x = x0();
        match method {
            "rodas4" => Integrator::new(Plain, Rodas4::<N>::new(), 0.0, x, options()).map(|_| ()),
            "auto" => Integrator::new(Plain, Auto::<N>::new(), 0.0, x, options()).map(|_| ()),
            _ => Integrator::new(Plain, Verner65::<N>::new(), 0.0, x, options()).map(|_| ()),
        }
    };
    refused(plain("rodas4"), "rodas4");
    refused(plain("auto"), "auto");
    assert!(plain("verner65").is_ok());
    // The variational equations inherit the capability of the system.
    let var = Variational::<Chain, N, D>::new(Chain { analytic: false });
    let y0 = Variational::<Chain, N, D>::initial(&x0());
    let r = Integrator::new(&var, Rodas4::<D>::new(), 0.0, y0, options()).map(|_| ());
    refused(r, "rodas4");
    let var = Variational::<Chain, N, D>::new(Chain { analytic: true });
    assert!(Integrator::new(&var, Rodas4::<D>::new(), 0.0, y0, options()).is_ok());
    // With the analytic Jacobian declared, the same system integrates with the stiff method
    // and agrees with the explicit one.
    let mut stiff = Integrator::new(
        Chain { analytic: true },
        Rodas4::<N>::new(),
        0.0,
        x0(),
        options(),
    )
    .unwrap();
    let mut explicit = Integrator::new(Plain, Dop853::<N>::new(), 0.0, x0(), options()).unwrap();
    stiff.integrate_to(T_END).unwrap();
    explicit.integrate_to(T_END).unwrap();
    for (a, b) in stiff.x().iter().zip(explicit.x()) {
        assert!((a - b).abs() < 1e-6, "{a} against {b}");
    }
}

/// Stack probe for the measurement of the methods' stack use: integrates the 210 states of
/// the variational equations with `METHOD` (verner65, dop853, rodas4 or auto) on a thread
/// with a stack of `STACK_KIB` KiB; the process aborts ("has overflowed its stack") when
/// that is too small. Bisect the size with, e.g.,
/// `METHOD=rodas4 STACK_KIB=256 cargo test -p hunting-ode --test large_n -- --ignored stack_probe`.
#[test]
#[ignore = "a measurement: run with METHOD and STACK_KIB as above"]
fn stack_probe() {
    let method = std::env::var("METHOD").unwrap_or_else(|_| "rodas4".into());
    let kib: usize = std::env::var("STACK_KIB")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2048);
    let run = move || {
        let steps = match method.as_str() {
            "verner65" => probe(Verner65::<D>::new),
            "dop853" => probe(Dop853::<D>::new),
            "auto" => probe(|| Auto::<D>::new().with_mode(Family::Stiff)),
            _ => probe(Rodas4::<D>::new),
        };
        eprintln!("{method} with a {kib} KiB stack: {steps} steps");
    };
    std::thread::Builder::new()
        .stack_size(kib * 1024)
        .spawn(run)
        .unwrap()
        .join()
        .unwrap();
}

/// One second of the variational equations with the method `make` builds (also cloning the
/// method, as a caller that keeps a template does): the accepted steps. Not inlined, so that
/// each method's frames are its own (the probe's frame holds no method).
#[inline(never)]
fn probe<M: Method<D> + Clone>(make: impl FnOnce() -> M) -> u64 {
    let var = Variational::<Chain, N, D>::new(Chain { analytic: true });
    let y0 = Variational::<Chain, N, D>::initial(&x0());
    let method = make();
    let mut it = Integrator::new(&var, method.clone(), 0.0, y0, options()).unwrap();
    it.integrate_to(1.0).unwrap();
    it.stats().accepted
}

/// The chain counting its Jacobian evaluations.
struct Counting {
    calls: std::cell::Cell<u64>,
}

impl hunting_ode::System<N> for Counting {
    fn rhs(&self, t: f64, x: &[f64; N], dx: &mut [f64; N]) {
        Chain { analytic: true }.rhs(t, x, dx)
    }
    fn jacobian(&self, t: f64, x: &[f64; N], jac: &mut [[f64; N]; N]) {
        self.calls.set(self.calls.get() + 1);
        Chain { analytic: true }.jacobian(t, x, jac)
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
}

/// Regression (`hunting lyapunov --method stiff --model bogie` took minutes for seconds of
/// motion): the Jacobian of the variational equations was the difference default, `D = 210`
/// augmented right-hand sides (each a Jacobian of the system and a 14 x 14 x 14 product), and
/// RODAS factorised the whole `210 x 210` matrix at every step. Now it is built from `N + 1`
/// Jacobians of the system, announces its block-triangular structure, and agrees with the
/// differences of the augmented field.
#[test]
fn the_variational_jacobian_is_structured_and_matches_differences() {
    use hunting_ode::System;
    let sys = Counting {
        calls: std::cell::Cell::new(0),
    };
    let var = Variational::<&Counting, N, D>::new(&sys);
    assert_eq!(var.block_triangular(), Some(N));
    // A state with a Phi that is not the identity.
    let mut y = Variational::<&Counting, N, D>::initial(&x0());
    for (k, v) in y.iter_mut().enumerate().skip(N) {
        *v += 0.1 * ((k as f64) * 0.37).sin();
    }
    let mut jac = vec![[0.0; D]; D].into_boxed_slice();
    let jac: &mut [[f64; D]; D] = (&mut jac[..]).try_into().unwrap();
    sys.calls.set(0);
    var.jacobian(0.0, &y, jac);
    assert!(
        sys.calls.get() <= (N + 1) as u64,
        "{} calls",
        sys.calls.get()
    );
    // Central differences of the augmented field, column by column.
    let (mut fp, mut fm) = ([0.0; D], [0.0; D]);
    let mut worst = 0.0f64;
    for m in 0..D {
        let h = 1e-6 * y[m].abs().max(1.0);
        let (mut yp, mut ym) = (y, y);
        yp[m] += h;
        ym[m] -= h;
        var.rhs(0.0, &yp, &mut fp);
        var.rhs(0.0, &ym, &mut fm);
        for i in 0..D {
            let fd = (fp[i] - fm[i]) / (yp[m] - ym[m]);
            worst = worst.max((jac[i][m] - fd).abs() / fd.abs().max(1.0));
        }
    }
    assert!(worst < 1e-6, "max relative difference {worst:e}");
}

/// On the variational equations (a block-triangular Jacobian, `System::block_triangular`) the
/// spectral-radius bound behind Rodas4's stiffness estimate is that of the base system's
/// `14 x 14` Jacobian (four squarings, `RHO_SQUARINGS`), bit for bit, and lies below the bound
/// of the full `210 x 210` Jacobian, whose off-diagonal blocks enlarge its norms but not its
/// spectrum.
#[test]
fn rodas4_bounds_rho_on_the_base_block_of_the_variational_equations() {
    let sys = Variational::<Chain, N, D>::new(Chain { analytic: true });
    let y0 = Variational::<Chain, N, D>::initial(&x0());
    let mut f0 = [0.0; D];
    sys.rhs(0.0, &y0, &mut f0);
    let mut m = Rodas4::<D>::new();
    let tol = Tolerances::new(1e-9, 1e-12);
    m.attempt(&sys, &StepRequest::new(0.0, &y0, &f0, 0.01, &tol))
        .expect("a step");
    let mut jb = [[0.0; N]; N];
    Chain { analytic: true }.jacobian(0.0, &x0(), &mut jb);
    let base = spectral_radius_bound(&jb, 4);
    assert_eq!(m.spectral_radius_estimate(), Some(base));
    let mut full = zero_matrix::<D>();
    sys.jacobian(0.0, &y0, &mut full);
    let (mut b, mut sq) = (zero_matrix::<D>(), zero_matrix::<D>());
    let full_bound = spectral_radius_bound_in(&full, 4, &mut b, &mut sq);
    assert!(full_bound > base, "full {full_bound}, base {base}");
}
