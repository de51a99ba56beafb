//! The bogie's variational equations (`D = 14 * 15 = 210` states) integrated by every method
//! (verner65, dop853, the stiff rodas4 and the automatic switch) on a thread with the default
//! stack (`std::thread::spawn`, 2 MiB), from a hunting-size disturbance in flange contact: no
//! method aborts, each refuses nothing (the bogie declares its analytic Jacobian), and all four
//! agree on the final state and fundamental matrix.

use hunting_models::{Bogie, BogieParams, BogieSet};
use hunting_ode::method::{Auto, Dop853, Family, Rodas4, Verner65};
use hunting_ode::{Integrator, Method, Options, Variational};

const N: usize = 14;
const D: usize = N * (N + 1);
/// Integration time [s]: two periods of the bogie's hunting (about 0.5 s at set S).
const T_END: f64 = 1.0;

/// Set S at 35 m/s (above its Hopf speed, 30.8 m/s), leading wheelset displaced 12 mm: the
/// flange (delta = 9.1 mm) is hit from the first half period.
fn start() -> (Bogie, [f64; D]) {
    let bogie = Bogie::new(BogieParams {
        v: 35.0,
        ..BogieSet::S.params()
    })
    .unwrap();
    let mut x = [0.0; N];
    x[0] = 0.012;
    (bogie, Variational::<Bogie, N, D>::initial(&x))
}

fn on_a_thread<M: Method<D> + Send + 'static>(method: M, opts: Options) -> ([f64; D], u64) {
    std::thread::spawn(move || {
        let (bogie, y0) = start();
        let var = Variational::<Bogie, N, D>::new(bogie);
        let mut it = Integrator::new(&var, method, 0.0, y0, opts).unwrap();
        it.integrate_to(T_END).unwrap();
        (*it.x(), it.stats().accepted)
    })
    .join()
    .expect("the integration thread ended normally")
}

#[test]
fn every_method_integrates_the_bogie_variational_equations_on_a_worker_thread() {
    let opts = Options::with_tol(1e-9, 1e-12);
    let (reference, _) = on_a_thread(Dop853::<D>::new(), Options::with_tol(1e-12, 1e-15));
    let runs = [
        ("verner65", on_a_thread(Verner65::<D>::new(), opts)),
        ("dop853", on_a_thread(Dop853::<D>::new(), opts)),
        ("rodas4", on_a_thread(Rodas4::<D>::new(), opts)),
        (
            "auto",
            on_a_thread(Auto::<D>::new().with_mode(Family::Stiff), opts),
        ),
    ];
    // The orbit reached the flange and Phi left the identity: the comparison means something.
    let (_, y0) = start();
    let moved = reference
        .iter()
        .zip(&y0)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(moved > 0.1, "max |y(T) - y(0)| = {moved}");
    for (name, (y, steps)) in &runs {
        // Relative to each component's own size in the reference (the state in m and rad,
        // Phi's entries of order 1 to 1e3): the methods must agree to 1e-5 (observed 3e-9 to 1.3e-7).
        let worst = y
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs() / b.abs().max(1e-3))
            .fold(0.0f64, f64::max);
        eprintln!("{name}: {steps} steps, worst scaled difference {worst:.2e}");
        assert!(*steps > 10, "{name}: {steps} steps");
        assert!(worst < 1e-5, "{name}: worst scaled difference {worst:e}");
    }
}
