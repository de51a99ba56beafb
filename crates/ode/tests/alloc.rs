//! The step loop allocates nothing: a counting global allocator around whole integrations with
//! switching surfaces, events and dense output, for every method. The count is per thread: the
//! test harness's own thread allocates while the test runs (it starts the test, then waits for
//! it), and a process-wide count once caught 4 of its allocations in the first window.
#![allow(unsafe_code)]

#[path = "common/chain.rs"]
mod chain;

use std::alloc::{GlobalAlloc, Layout, System as SysAlloc};
use std::cell::Cell;

use hunting_ode::method::{Auto, Dop853, Family, Rodas4, Verner65};
use hunting_ode::{Direction, Integrator, Method, Options, Section, System, Variational};

struct Counting;

thread_local! {
    /// Allocations made by this thread (a `const` thread local: reading it never allocates).
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// Counts one allocation of the calling thread (none while its thread locals are torn down).
fn note_allocation() {
    let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
}

/// The calling thread's allocations so far.
fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

// SAFETY: forwards to the system allocator unchanged, only counting calls.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { SysAlloc.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { SysAlloc.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note_allocation();
        // SAFETY: same contract as the caller's.
        unsafe { SysAlloc.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// A piecewise-linear oscillator with a stiff spring beyond |x| = 1 (a flange-like kink).
struct Kinked;

impl System<2> for Kinked {
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        let over = if x[0] > 1.0 {
            x[0] - 1.0
        } else if x[0] < -1.0 {
            x[0] + 1.0
        } else {
            0.0
        };
        dx[0] = x[1];
        dx[1] = -x[0] - 400.0 * over;
    }
    fn jacobian(&self, _t: f64, x: &[f64; 2], jac: &mut [[f64; 2]; 2]) {
        let k = if x[0].abs() > 1.0 { 401.0 } else { 1.0 };
        *jac = [[0.0, 1.0], [-k, 0.0]];
    }
    fn has_analytic_jacobian(&self) -> bool {
        true
    }
    fn surface_count(&self) -> usize {
        2
    }
    fn surface(&self, i: usize, _t: f64, x: &[f64; 2]) -> f64 {
        if i == 0 { x[0] - 1.0 } else { x[0] + 1.0 }
    }
}

fn count<M: Method<2>>(m: M) -> (u64, u64) {
    let sec = Section {
        index: 1,
        value: 0.0,
        direction: Direction::Falling,
        terminal: false,
    };
    let mut it =
        Integrator::new(Kinked, m, 0.0, [1.2, 0.0], Options::with_tol(1e-9, 1e-12)).unwrap();
    let mut events = 0u64;
    let before = allocations();
    it.integrate_with_events(200.0, &sec, &mut |_| events += 1)
        .unwrap();
    let mid = 0.5 * (it.last_step_start() + it.t());
    let _ = it.dense(mid).unwrap();
    let after = allocations();
    assert!(events > 20 && it.stats().surface_crossings > 40);
    (after - before, it.stats().accepted)
}

#[test]
fn integration_with_kinks_and_events_does_not_allocate() {
    for (name, (allocs, steps)) in [
        ("verner65", count(Verner65::<2>::new())),
        ("dop853", count(Dop853::<2>::new())),
        ("rodas4", count(Rodas4::<2>::new())),
        ("auto", count(Auto::<2>::new())),
    ] {
        assert_eq!(allocs, 0, "{name}: {allocs} allocations in {steps} steps");
    }
    // Variational equations too, by every method.
    let var = Variational::<Kinked, 2, 6>::new(Kinked);
    let y0 = Variational::<Kinked, 2, 6>::initial(&[1.2, 0.0]);
    assert!(run(&var, Verner65::<6>::new(), y0, 50.0) > 100);
    assert!(run(&var, Dop853::<6>::new(), y0, 50.0) > 100);
    assert!(run(&var, Rodas4::<6>::new(), y0, 50.0) > 100);
    assert!(run(&var, Auto::<6>::new(), y0, 50.0) > 100);
}

/// Integrates `sys` from `y0` to `t` with `m` and checks that the step loop allocated nothing:
/// the accepted steps.
fn run<S: System<D>, M: Method<D>, const D: usize>(sys: S, m: M, y0: [f64; D], t: f64) -> u64 {
    let mut it = Integrator::new(sys, m, 0.0, y0, Options::with_tol(1e-9, 1e-12)).unwrap();
    let before = allocations();
    it.integrate_to(t).unwrap();
    assert_eq!(allocations(), before, "allocations in the step loop");
    it.stats().accepted
}

/// The stiff methods keep their `D x D` matrices on the heap: allocated when the method is
/// built, never in the step loop, also with the 210 states of the variational equations of a
/// 14-state system.
#[test]
fn large_states_allocate_only_when_the_method_is_built() {
    let var = Variational::<chain::Chain, { chain::N }, { chain::D }>::new(chain::Chain {
        analytic: true,
    });
    let y0 = Variational::<chain::Chain, { chain::N }, { chain::D }>::initial(&chain::x0());
    let before = allocations();
    let rodas = Rodas4::<{ chain::D }>::new();
    let auto = Auto::<{ chain::D }>::new().with_mode(Family::Stiff);
    // Rodas4: the Jacobian, the LU factors and two workspaces; Auto holds one Rodas4.
    assert_eq!(allocations() - before, 8);
    assert!(run(&var, rodas, y0, 0.5) > 10);
    assert!(run(&var, auto, y0, 0.5) > 10);
    assert!(run(&var, Verner65::<{ chain::D }>::new(), y0, 0.5) > 10);
}
