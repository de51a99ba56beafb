//! Steps taken on the smooth piece of their start ([`System::continues_pieces`]) against a
//! closed form: an oscillator hitting a stiff wall, `x'' = -x - K max(x - 1, 0)`.
//!
//! From `x = 0`, `x' = v0 > 1` the solution is `x = v0 sin t` up to the wall at
//! `t1 = asin(1 / v0)`, where `x' = u1 = sqrt(v0^2 - 1)`. On the wall `y = x - c`,
//! `c = K / (1 + K)`, oscillates with `w = sqrt(1 + K)`: `y = R cos(w s - phi)` with
//! `R cos phi = 1 - c`, `R sin phi = u1 / w`, so the solution leaves the wall at
//! `t2 = t1 + 2 phi / w` with `x' = -u1`, and then `x = cos(t - t2) - u1 sin(t - t2)`.

use hunting_ode::integrator::{EventKind, EventRecord};
use hunting_ode::method::{Dop853, Verner65};
use hunting_ode::{Integrator, Method, Mode, Options, Stats, System};

const K: f64 = 1e4;
const V0: f64 = 2.0;

/// The wall oscillator; `pieces` says whether it continues its two pieces (free: bit 0
/// clear, wall: bit 0 set) beyond the surface `x = 1`.
struct Wall {
    pieces: bool,
    /// Whether the surface declares itself affine (it is).
    affine: bool,
}

impl Wall {
    fn accel(x: f64, on_wall: bool) -> f64 {
        -x - if on_wall { K * (x - 1.0) } else { 0.0 }
    }
}

impl System<2> for Wall {
    fn rhs(&self, _t: f64, x: &[f64; 2], dx: &mut [f64; 2]) {
        dx[0] = x[1];
        dx[1] = Self::accel(x[0], x[0] > 1.0);
    }
    fn surface_count(&self) -> usize {
        1
    }
    fn surface(&self, _i: usize, _t: f64, x: &[f64; 2]) -> f64 {
        x[0] - 1.0
    }
    fn continues_pieces(&self) -> bool {
        self.pieces
    }
    fn surfaces_affine(&self) -> bool {
        self.affine
    }
    fn rhs_in_mode(&self, t: f64, x: &[f64; 2], mode: Mode, dx: &mut [f64; 2]) {
        if !self.pieces {
            return self.rhs(t, x, dx);
        }
        dx[0] = x[1];
        dx[1] = Self::accel(x[0], mode & 1 != 0);
    }
}

struct Exact {
    t1: f64,
    t2: f64,
    u1: f64,
}

fn exact() -> Exact {
    let t1 = (1.0 / V0).asin();
    let u1 = (V0 * V0 - 1.0).sqrt();
    let w = (1.0 + K).sqrt();
    let y0 = 1.0 - K / (1.0 + K);
    let phi = (u1 / w).atan2(y0);
    Exact {
        t1,
        t2: t1 + 2.0 * phi / w,
        u1,
    }
}

/// Crossing times (with direction), the state at `t2 + 1` and the counters.
fn run<M: Method<2>>(m: M, pieces: bool) -> (Vec<(f64, bool)>, [f64; 2], Stats) {
    run_with(
        m,
        Wall {
            pieces,
            affine: true,
        },
    )
}

fn run_with<M: Method<2>>(m: M, sys: Wall) -> (Vec<(f64, bool)>, [f64; 2], Stats) {
    let e = exact();
    let mut it = Integrator::new(&sys, m, 0.0, [0.0, V0], Options::with_tol(1e-12, 1e-14)).unwrap();
    let mut found = Vec::new();
    it.integrate_with_events(e.t2 + 1.0, &hunting_ode::NoEvents, &mut |ev| {
        if let EventKind::Surface(0) = ev.kind {
            found.push((ev.t, ev.rising));
        }
    })
    .unwrap();
    (found, *it.x(), it.stats())
}

#[test]
fn wall_crossings_and_state_agree_with_the_closed_form_on_continued_pieces() {
    let e = exact();
    let s = 1.0f64;
    let x_end = [s.cos() - e.u1 * s.sin(), -s.sin() - e.u1 * s.cos()];
    for (name, (found, x, stats)) in [
        ("dop853", run(Dop853::<2>::new(), true)),
        ("verner65", run(Verner65::<2>::new(), true)),
    ] {
        assert_eq!(found.len(), 2, "{name}: {found:?}");
        assert!(found[0].1 && !found[1].1, "{name}: directions {found:?}");
        for (t, exact) in [(found[0].0, e.t1), (found[1].0, e.t2)] {
            assert!(
                ((t - exact) / exact).abs() < 1e-12,
                "{name}: crossing at {t}, exact {exact}"
            );
        }
        for k in 0..2 {
            assert!(
                (x[k] - x_end[k]).abs() < 1e-9,
                "{name}: x({}) = {x:?}, exact {x_end:?}",
                e.t2 + 1.0
            );
        }
        // Each step that runs past the wall is redone once to end on it.
        assert_eq!(stats.surface_crossings, 2, "{name}: {stats:?}");
        assert!(stats.redone <= 2, "{name}: {stats:?}");
    }
}

/// Counts on the wheelset are in docs/benchmarks.md (dop853 at V = 12 m/s: 1381 rejected of
/// 45571 attempts with continued pieces, 8951 of 63462 when the steps were cut at the kinks).
#[test]
fn continued_pieces_reject_no_more_attempts() {
    let attempts = |s: &Stats| s.accepted + s.rejected + s.redone;
    let (with, without) = (
        run(Dop853::<2>::new(), true).2,
        run(Dop853::<2>::new(), false).2,
    );
    assert!(
        attempts(&with) < attempts(&without) && with.rejected <= without.rejected,
        "dop853: continued {with:?}, cut {without:?}"
    );
    let (with, without) = (
        run(Verner65::<2>::new(), true).2,
        run(Verner65::<2>::new(), false).2,
    );
    assert!(
        with.rejected <= without.rejected,
        "verner65: continued {with:?}, cut {without:?}"
    );
}

#[test]
fn mode_at_reads_the_surface_signs() {
    let sys = Wall {
        pieces: true,
        affine: true,
    };
    assert_eq!(hunting_ode::mode_at(&sys, 0.0, &[0.5, 0.0]), 0);
    assert_eq!(hunting_ode::mode_at(&sys, 0.0, &[1.5, 0.0]), 1);
    // On the surface itself: not positive.
    assert_eq!(hunting_ode::mode_at(&sys, 0.0, &[1.0, 0.0]), 0);
}

/// The screen on the exact cubic of an affine surface decides as the screen on the sampled
/// interpolant: the same steps, the same crossings.
#[test]
fn affine_screen_takes_the_same_steps() {
    for pieces in [true, false] {
        let a = run_with(
            Dop853::<2>::new(),
            Wall {
                pieces,
                affine: true,
            },
        );
        let b = run_with(
            Dop853::<2>::new(),
            Wall {
                pieces,
                affine: false,
            },
        );
        assert_eq!(a.2, b.2, "pieces {pieces}");
        for (x, y) in a.0.iter().zip(&b.0) {
            assert!(
                (x.0 - y.0).abs() < 1e-14 && x.1 == y.1,
                "{:?} vs {:?}",
                a.0,
                b.0
            );
        }
    }
}

/// At a moderate tolerance the redone steps end on the wall only to about 1e-7 of a step
/// (1e-9 s here), before or after it, and the solution then restarts just past the crossing on
/// the tangent at the step's end. Each crossing record must be that restart point, lie on the
/// wall to roundings, and lie on the solution: on the dense output of the step just taken,
/// carried over the last 1e-10 s to the record's time by the field there, for many hits of the
/// wall in both directions.
#[test]
fn crossings_recorded_near_the_end_of_a_step_lie_on_the_wall_and_the_solution() {
    for dop in [true, false] {
        let sys = Wall {
            pieces: true,
            affine: true,
        };
        let opts = Options::with_tol(1e-8, 1e-10);
        let mut hits = 0;
        let mut check = |dense: &mut dyn FnMut(f64) -> [f64; 2], rec: &EventRecord<2>, t: f64| {
            assert_eq!(t, rec.t, "dop853 {dop}: the record is not the restart");
            assert!(
                (rec.x[0] - 1.0).abs() < 1e-13,
                "dop853 {dop}: off the wall: {rec:?}"
            );
            let d = 1e-10;
            let before = dense(rec.t - d);
            let mut f = [0.0; 2];
            sys.rhs(rec.t, &rec.x, &mut f);
            for k in 0..2 {
                let on = before[k] + d * f[k];
                assert!(
                    (on - rec.x[k]).abs() < 1e-12 * (1.0 + on.abs()),
                    "dop853 {dop}: record {rec:?}, solution there {on}"
                );
            }
            hits += 1;
        };
        macro_rules! run {
            ($m:expr) => {{
                let mut it = Integrator::new(&sys, $m, 0.0, [0.0, V0], opts).unwrap();
                while it.t() < 40.0 {
                    let mut last = None;
                    it.step(40.0, &hunting_ode::NoEvents, &mut |e| {
                        if let EventKind::Surface(0) = e.kind {
                            last = Some(*e);
                        }
                    })
                    .unwrap();
                    if let Some(rec) = last {
                        let t = it.t();
                        check(&mut |tq| it.dense(tq).unwrap(), &rec, t);
                    }
                }
                it.stats()
            }};
        }
        let stats = if dop {
            run!(Dop853::<2>::new())
        } else {
            run!(Verner65::<2>::new())
        };
        assert!(hits >= 12, "dop853 {dop}: {hits} crossings, {stats:?}");
    }
}
