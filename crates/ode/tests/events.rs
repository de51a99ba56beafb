//! Event location against closed forms, and grazing passes inside one step.

use hunting_ode::integrator::EventKind;
use hunting_ode::method::{Dop853, Verner65};
use hunting_ode::{
    Direction, EventSet, FnEvent, Integrator, IntegratorError, Method, Options, Section, System,
};

/// The harmonic oscillator x'' = -x, x(0) = 1, x'(0) = 0: x = cos t. Optionally declares a
/// switching surface `x - level` (which does not change the field: only its detection is
/// tested), affine or not as `affine` says (the integrator screens the two kinds differently).
struct Oscillator {
    level: Option<f64>,
    affine: bool,
}

impl System<2> for Oscillator {
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        dx[0] = x[1];
        dx[1] = -x[0];
    }
    fn surface_count(&self) -> usize {
        usize::from(self.level.is_some())
    }
    fn surface(&self, _i: usize, _t: f64, x: &[f64; 2]) -> f64 {
        x[0] - self.level.unwrap_or(0.0)
    }
    fn surfaces_affine(&self) -> bool {
        self.affine
    }
}

fn zero_crossings<M: Method<2>>(m: M) -> Vec<(f64, bool)> {
    let sys = Oscillator {
        level: None,
        affine: false,
    };
    let mut it =
        Integrator::new(&sys, m, 0.0, [1.0, 0.0], Options::with_tol(1e-13, 1e-15)).unwrap();
    let sec = Section {
        index: 0,
        value: 0.0,
        direction: Direction::Both,
        terminal: false,
    };
    let mut found = Vec::new();
    it.integrate_with_events(50.0, &sec, &mut |e| {
        if let EventKind::User(()) = e.kind {
            found.push((e.t, e.rising));
        }
    })
    .unwrap();
    found
}

#[test]
fn zero_crossings_of_the_oscillator_agree_with_closed_form_to_1e_12() {
    for (name, found) in [
        ("verner65", zero_crossings(Verner65::<2>::new())),
        ("dop853", zero_crossings(Dop853::<2>::new())),
    ] {
        // cos t = 0 at t = pi/2 + k pi; falling for even k, rising for odd k.
        assert_eq!(found.len(), 16, "{name}: {found:?}");
        for (k, &(t, rising)) in found.iter().enumerate() {
            let exact = std::f64::consts::FRAC_PI_2 + k as f64 * std::f64::consts::PI;
            assert!(
                ((t - exact) / exact).abs() < 1e-12,
                "{name}: crossing {k} at {t}, exact {exact}, rel err {:e}",
                ((t - exact) / exact).abs()
            );
            assert_eq!(rising, k % 2 == 1, "{name}: direction of crossing {k}");
        }
    }
}

/// What an event function of [`Turns`] measures.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Turn {
    /// `x` crosses zero.
    Position,
    /// `x'` crosses zero (`x` at an extremum).
    Velocity,
}

/// The zeros of `x` and of `x'`: a set of two events named by their roles.
struct Turns;

impl EventSet<2> for Turns {
    type Event = Turn;
    fn count(&self) -> usize {
        2
    }
    fn event(&self, i: usize) -> Turn {
        [Turn::Position, Turn::Velocity][i]
    }
    fn value(&self, i: usize, _t: f64, x: &[f64; 2]) -> f64 {
        x[i]
    }
    fn direction(&self, _i: usize) -> Direction {
        Direction::Both
    }
    fn terminal(&self, _i: usize) -> bool {
        false
    }
}

/// Along `x = cos t` the events of a set come back under their names, in time order: `x = 0`
/// at `pi/2 + k pi`, `x' = 0` at `k pi`, alternating.
#[test]
fn events_are_reported_under_the_names_of_their_set() {
    let sys = Oscillator {
        level: None,
        affine: false,
    };
    let opts = Options::with_tol(1e-12, 1e-14);
    let mut it = Integrator::new(&sys, Verner65::<2>::new(), 0.0, [1.0, 0.0], opts).unwrap();
    let mut found = Vec::new();
    it.integrate_with_events(10.0, &Turns, &mut |e| found.push((e.kind, e.t)))
        .unwrap();
    assert_eq!(found.len(), 6, "{found:?}");
    for (k, &(kind, t)) in found.iter().enumerate() {
        let name = if k % 2 == 0 {
            Turn::Position
        } else {
            Turn::Velocity
        };
        let exact = std::f64::consts::FRAC_PI_2 * (k + 1) as f64;
        assert_eq!(kind, EventKind::User(name), "event {k} at {t}");
        assert!((t - exact).abs() < 1e-10, "event {k}: {t} vs {exact}");
    }
}

#[test]
fn terminal_event_stops_on_the_section() {
    let sys = Oscillator {
        level: None,
        affine: false,
    };
    let mut it = Integrator::new(
        &sys,
        Verner65::<2>::new(),
        0.0,
        [1.0, 0.0],
        Options::with_tol(1e-12, 1e-14),
    )
    .unwrap();
    // x2 = -sin t crosses zero upwards at t = pi (x1 at a minimum).
    let sec = Section {
        index: 1,
        value: 0.0,
        direction: Direction::Rising,
        terminal: true,
    };
    let e = it
        .integrate_with_events(10.0, &sec, &mut |_| {})
        .unwrap()
        .unwrap();
    assert!((e.t - std::f64::consts::PI).abs() < 1e-11, "{}", e.t);
    assert!((it.t() - std::f64::consts::PI).abs() < 1e-11);
    assert!((e.x[0] + 1.0).abs() < 1e-11);
    // Continuing finds the next one, one period later.
    let e2 = it
        .integrate_with_events(10.0, &sec, &mut |_| {})
        .unwrap()
        .unwrap();
    assert!(
        (e2.t - 3.0 * std::f64::consts::PI).abs() < 1e-10,
        "{}",
        e2.t
    );
}

/// A surface just below the maximum of x = cos t is entered and left within a small
/// fraction of one step: g has the same sign at both ends of the step, and both crossings must
/// be found (from the extremum of g on the dense output).
#[test]
fn grazing_double_crossings_inside_one_step_are_found() {
    for (eps, affine) in [(1e-6, false), (1e-9, false), (1e-6, true), (1e-9, true)] {
        let level = 1.0 - eps;
        let sys = Oscillator {
            level: Some(level),
            affine,
        };
        let (records, accepted) = grazing_run(&sys, &hunting_ode::NoEvents);
        let crossings: Vec<(f64, bool)> = records
            .iter()
            .filter(|&&(kind, _, _)| kind == EventKind::Surface(0))
            .map(|&(_, t, rising)| (t, rising))
            .collect();
        // The exact solution through (0, -1): x = A cos(t + phi), A = 1, phi = pi / 2.
        let (x0, v0) = (0.0_f64, -1.0_f64);
        let amp = (x0 * x0 + v0 * v0).sqrt();
        let phi = (-v0).atan2(x0);
        assert!(amp > level, "the test trajectory must reach the surface");
        let half = (level / amp).acos();
        // Crossings at t = 2 pi k - phi -+ half, k = 1..6 (t < 40).
        let mut expected = Vec::new();
        for k in 0..8 {
            let centre = 2.0 * std::f64::consts::PI * k as f64 - phi;
            for (t, rising) in [(centre - half, true), (centre + half, false)] {
                if t > 0.0 && t < 40.0 {
                    expected.push((t, rising));
                }
            }
        }
        assert_eq!(
            crossings.len(),
            expected.len(),
            "eps {eps}, affine {affine}: found {crossings:?}, expected {expected:?}"
        );
        for (&(t, r), &(te, re)) in crossings.iter().zip(&expected) {
            assert_eq!(r, re);
            // The root of a grazing contact is ill-conditioned: dt ~ dx / |x'| with
            // |x'| ~ sqrt(2 eps): allow the integration tolerance divided by that speed.
            let allowed = 1e-9 / (2.0 * eps).sqrt();
            assert!(
                (t - te).abs() < allowed,
                "eps {eps}: crossing at {t}, exact {te}"
            );
        }
        // The contact is much shorter than a step: the double crossings really were inside
        // single steps of the controller.
        let mean_step = 40.0 / accepted as f64;
        assert!(
            2.0 * half < 0.1 * mean_step,
            "contact {} vs mean step {mean_step}",
            2.0 * half
        );
    }
}

/// Every crossing recorded along x = sin(-t) (from x = 0, x' = -1; Verner65, rtol 1e-10) up
/// to t = 40, as `(kind, t, rising)`, and the number of accepted steps.
#[allow(clippy::type_complexity)]
fn grazing_run<E: EventSet<2>>(
    sys: &Oscillator,
    events: &E,
) -> (Vec<(EventKind<E::Event>, f64, bool)>, u64) {
    let mut it = Integrator::new(
        sys,
        Verner65::<2>::new(),
        0.0,
        [0.0, -1.0],
        Options::with_tol(1e-10, 1e-12),
    )
    .unwrap();
    let mut found = Vec::new();
    it.integrate_with_events(40.0, events, &mut |e| found.push((e.kind, e.t, e.rising)))
        .unwrap();
    (found, it.stats().accepted)
}

/// The crossings of user events `events` along the trajectory of [`grazing_run`].
fn event_crossings<E: EventSet<2>>(events: &E) -> Vec<(f64, bool)> {
    let sys = Oscillator {
        level: None,
        affine: false,
    };
    grazing_run(&sys, events)
        .0
        .into_iter()
        .map(|(_, t, rising)| (t, rising))
        .collect()
}

/// A user event that grazes like the surface above is found the same way whether it is
/// screened as an affine function (a [`Section`]) or sampled along the interpolant (the same
/// function as an [`FnEvent`]): the same crossings, both of each grazing pass.
#[test]
fn grazing_events_are_found_alike_by_the_affine_and_the_sampled_screen() {
    for eps in [1e-6, 1e-9] {
        let level = 1.0 - eps;
        let section = Section {
            index: 0,
            value: level,
            direction: Direction::Both,
            terminal: false,
        };
        let sampled = FnEvent {
            g: move |_t: f64, x: &[f64; 2]| x[0] - level,
            direction: Direction::Both,
            terminal: false,
        };
        let a = event_crossings(&section);
        // Six grazing passes before t = 40 (maxima of x at t = 2 pi k + 3 pi / 2), two
        // crossings each.
        assert_eq!(a.len(), 12, "eps {eps}, affine screen: {a:?}");
        assert_eq!(
            a,
            event_crossings(&sampled),
            "eps {eps}: the screens disagree"
        );
    }
}

/// The oscillator's surface declared as the coordinate level it is
/// ([`System::surface_axis`]), so that the integrator reads one component of the dense output.
struct OnAxis(Oscillator);

impl System<2> for OnAxis {
    fn rhs(&self, t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        self.0.rhs(t, x, dx);
    }
    fn surface_count(&self) -> usize {
        self.0.surface_count()
    }
    fn surface(&self, i: usize, t: f64, x: &[f64; 2]) -> f64 {
        self.0.surface(i, t, x)
    }
    fn surfaces_affine(&self) -> bool {
        self.0.surfaces_affine()
    }
    fn surface_axis(&self, _i: usize) -> Option<(usize, f64)> {
        self.0.level.map(|level| (0, level))
    }
}

/// Every crossing, time and restart state of a run, for DOP853 and Verner65.
fn crossing_records<S: System<2>>(sys: &S) -> Vec<(EventKind, u64, [u64; 2])> {
    let mut all = Vec::new();
    for dop in [false, true] {
        let opts = Options::with_tol(1e-10, 1e-12);
        let mut record = |e: &hunting_ode::integrator::EventRecord<2>| {
            all.push((e.kind, e.t.to_bits(), e.x.map(f64::to_bits)));
        };
        let end = if dop {
            let mut it = Integrator::new(sys, Dop853::<2>::new(), 0.0, [0.0, -1.0], opts).unwrap();
            it.integrate_with_events(40.0, &hunting_ode::NoEvents, &mut record)
                .unwrap();
            *it.x()
        } else {
            let mut it =
                Integrator::new(sys, Verner65::<2>::new(), 0.0, [0.0, -1.0], opts).unwrap();
            it.integrate_with_events(40.0, &hunting_ode::NoEvents, &mut record)
                .unwrap();
            *it.x()
        };
        all.push((EventKind::Surface(99), 0, end.map(f64::to_bits)));
    }
    all
}

/// A surface located on one component of the dense output (declared by its axis) is crossed
/// at the same times, bit for bit, as when it is evaluated on the whole interpolated state,
/// including both crossings of each grazing pass, and the runs end in the same state.
#[test]
fn surfaces_on_an_axis_are_located_bit_for_bit_as_on_the_whole_state() {
    for eps in [1e-6, 1e-9, 0.3] {
        let oscillator = || Oscillator {
            level: Some(1.0 - eps),
            affine: true,
        };
        let whole = crossing_records(&oscillator());
        let on_axis = crossing_records(&OnAxis(oscillator()));
        assert!(whole.len() >= 2 * 12 + 2, "eps {eps}: {whole:?}");
        assert_eq!(whole, on_axis, "eps {eps}");
    }
}

/// A NaN end time is an error at once, for the plain and the event-driven integration alike
/// (a NaN compares false with every time, so no step reaches it: without the check the
/// integration ran on to the step limit, `Options::max_steps`: 10 million attempts by default).
#[test]
fn a_nan_end_time_is_an_error_at_once() {
    let sys = Oscillator {
        level: Some(0.5),
        affine: true,
    };
    let mut it = Integrator::new(
        &sys,
        Dop853::<2>::new(),
        0.0,
        [1.0, 0.0],
        Options::default(),
    )
    .unwrap();
    assert_eq!(
        it.integrate_to(f64::NAN),
        Err(IntegratorError::NanEnd { t: 0.0 })
    );
    let sec = Section {
        index: 0,
        value: 0.0,
        direction: Direction::Both,
        terminal: false,
    };
    let r = it.integrate_with_events(f64::NAN, &sec, &mut |_| {});
    assert_eq!(r, Err(IntegratorError::NanEnd { t: 0.0 }));
    assert_eq!(it.stats().accepted + it.stats().rejected, 0);
    // Backwards stays backwards.
    assert_eq!(
        it.integrate_to(-1.0),
        Err(IntegratorError::Backwards {
            t_end: -1.0,
            t: 0.0
        })
    );
}
