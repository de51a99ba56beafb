//! Location of the zeros of the test functions between two branch points (module docs of
//! [`crate::continuation`]): the Illinois variant of regula falsi in the secant coordinate
//! `theta`, `z = z_a + theta (z_b - z_a)` corrected on the hyperplane normal to `z_b - z_a`,
//! then bisection after eight steps.

use nalgebra::DVector;

use super::{Continuation, ContinuationProblem, Point, Special, TestKind};

impl<P: ContinuationProblem> Continuation<P> {
    pub(super) fn locate_all(
        &mut self,
        a: &Point<P::Info>,
        b: &Point<P::Info>,
        w: &DVector<f64>,
        after: usize,
    ) -> Vec<Special<P::Info, P::Test>> {
        let n = a.u.len();
        let mut out = Vec::new();
        let k = a.tests.len().min(b.tests.len());
        for i in 0..k {
            let (ga, gb) = (a.tests[i], b.tests[i]);
            if ga.is_finite()
                && gb.is_finite()
                && ga * gb < 0.0
                && let Some(sp) = self.locate(a, b, w, Some(i), after)
            {
                out.push(sp);
            }
        }
        if a.tangent[n] * b.tangent[n] < 0.0
            && let Some(sp) = self.locate(a, b, w, None, after)
        {
            out.push(sp);
        }
        out
    }

    /// The value at `p` of the problem's test function `watched`, or (`None`) of the
    /// tangent's `p` component.
    fn test_value(p: &Point<P::Info>, watched: Option<usize>) -> f64 {
        match watched {
            Some(i) => p.tests[i],
            None => p.tangent[p.tangent.len() - 1],
        }
    }

    /// Locates the zero of the test function `watched` (the problem's by index, or `None`
    /// for the turning-point test) between `a` and `b` (Illinois on the secant).
    fn locate(
        &mut self,
        a: &Point<P::Info>,
        b: &Point<P::Info>,
        w: &DVector<f64>,
        watched: Option<usize>,
        after: usize,
    ) -> Option<Special<P::Info, P::Test>> {
        let kind = watched.map_or(TestKind::Turning, |i| {
            TestKind::Problem(self.problem.test(i))
        });
        let s = self.settings;
        let n = a.u.len();
        let za = DVector::from_column_slice(&a.u).push(a.p);
        let zb = DVector::from_column_slice(&b.u).push(b.p);
        let d = &zb - &za;
        // Constraint normal (unscaled) such that the scaled normal is the scaled secant.
        let ds_sec = d.component_div(w);
        let seclen = ds_sec.norm();
        let normal = ds_sec.component_div(w);
        let orient = DVector::from_column_slice(&b.tangent);
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let (mut glo, mut ghi) = (Self::test_value(a, watched), Self::test_value(b, watched));
        let (mut plo, mut phi) = (a.p, b.p);
        let mut best: Option<Point<P::Info>> = None;
        let mut side = 0i32;
        let mut bisect = false;
        for it in 1..=s.locate_max_iter {
            // Converged when the bracket is narrow in the parameter or, near a turning point
            // where the parameter hardly moves, along the branch (scaled arclength).
            if (phi - plo).abs() <= s.locate_tol
                || (hi - lo) * seclen * s.p_weight <= s.locate_tol
                || hi - lo < 1e-14
            {
                return Some(Special {
                    test: kind,
                    point: best.unwrap_or_else(|| nearer_end(a, b, glo, ghi)),
                    after,
                    p_bracket: (phi - plo).abs(),
                    converged: true,
                    iterations: it - 1,
                });
            }
            // Illinois steps first; bisection after 8 of them (a test function with a kink at
            // its zero, as the grazing measure, defeats the secant).
            let mut th = hi - ghi * (hi - lo) / (ghi - glo);
            if !(th > lo && th < hi) || it > 8 || bisect {
                th = 0.5 * (lo + hi);
            }
            let z0 = &za + &d * th;
            let u0 = z0.rows(0, n).into_owned();
            let c = match self.correct_scaled(&u0, z0[n], &normal, &orient, w) {
                Ok(c) => c,
                Err(_) if !bisect => {
                    // Retry from the middle of the bracket.
                    bisect = true;
                    continue;
                }
                Err(_) => break,
            };
            bisect = false;
            let pt = match self.make_point(c, 0.0) {
                Ok(p) => p,
                Err(_) => break,
            };
            let g = Self::test_value(&pt, watched);
            if !g.is_finite() {
                break;
            }
            let pp = pt.p;
            best = Some(pt);
            if g == 0.0 {
                return Some(Special {
                    test: kind,
                    point: best.expect("set"),
                    after,
                    p_bracket: 0.0,
                    converged: true,
                    iterations: it,
                });
            }
            if (g < 0.0) == (glo < 0.0) {
                lo = th;
                glo = g;
                plo = pp;
                if side == -1 {
                    ghi *= 0.5;
                }
                side = -1;
            } else {
                hi = th;
                ghi = g;
                phi = pp;
                if side == 1 {
                    glo *= 0.5;
                }
                side = 1;
            }
        }
        Some(Special {
            test: kind,
            point: best.unwrap_or_else(|| nearer_end(a, b, glo, ghi)),
            after,
            p_bracket: (phi - plo).abs(),
            converged: false,
            iterations: s.locate_max_iter,
        })
    }
}

/// The end of the bracket `[a, b]` whose test-function value is smaller in magnitude.
fn nearer_end<I: Clone>(a: &Point<I>, b: &Point<I>, glo: f64, ghi: f64) -> Point<I> {
    if glo.abs() < ghi.abs() {
        a.clone()
    } else {
        b.clone()
    }
}
