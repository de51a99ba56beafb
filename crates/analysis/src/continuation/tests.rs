use super::*;

/// A scalar problem `F(u, p) = 0` (`n = 1`) given by `F`, its partial derivatives and its
/// test functions; it fails (an error) for `p` above `wall`.
struct Scalar {
    f: fn(f64, f64) -> f64,
    fu: fn(f64, f64) -> f64,
    fp: fn(f64, f64) -> f64,
    tests: fn(f64, f64) -> Vec<f64>,
    wall: f64,
}

/// The test functions of [`circle`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum CircleTest {
    /// u - 1/2.
    UHalf,
    /// p - 1/4.
    PQuarter,
}

impl ContinuationProblem for Scalar {
    type Info = ();
    type Test = CircleTest;
    fn test(&self, index: usize) -> CircleTest {
        [CircleTest::UHalf, CircleTest::PQuarter][index]
    }
    fn dim(&self) -> usize {
        1
    }
    fn residual(&mut self, u: &[f64], p: f64, r: &mut [f64]) -> Result<(), AnalysisError> {
        if p > self.wall {
            return Err(AnalysisError::Internal { what: "wall" });
        }
        r[0] = (self.f)(u[0], p);
        Ok(())
    }
    fn jacobian(&mut self, u: &[f64], p: f64, out: Linearisation<'_>) -> Result<(), AnalysisError> {
        self.residual(u, p, out.r)?;
        out.fu[(0, 0)] = (self.fu)(u[0], p);
        out.fp[0] = (self.fp)(u[0], p);
        Ok(())
    }
    fn analyse(&mut self, u: &[f64], p: f64) -> Result<Analysed<()>, AnalysisError> {
        Ok(Analysed {
            info: (),
            tests: (self.tests)(u[0], p),
            residual: (self.f)(u[0], p).abs(),
        })
    }
}

/// The circle u^2 + p^2 = 1 with the test functions u - 1/2 and p - 1/4.
fn circle() -> Scalar {
    Scalar {
        f: |u, p| u * u + p * p - 1.0,
        fu: |u, _| 2.0 * u,
        fp: |_, p| 2.0 * p,
        tests: |u, p| vec![u - 0.5, p - 0.25],
        wall: f64::INFINITY,
    }
}

/// F = u - p, which fails for p > 0.3, so that the step floor is reached.
fn wall() -> Scalar {
    Scalar {
        f: |u, p| u - p,
        fu: |_, _| 1.0,
        fp: |_, _| -1.0,
        tests: |_, _| vec![],
        wall: 0.3,
    }
}

/// The continuation of [`circle`] with `settings` and its first point `(u, p) = (1, 0)`,
/// oriented towards increasing `p`.
fn on_circle(settings: Settings) -> (Continuation<Scalar>, Point<()>) {
    let mut c = Continuation::new(circle(), settings);
    let start = c
        .first_point(&[1.0], 0.0, &[0.0, 1.0], &[0.0, 1.0])
        .unwrap();
    (c, start)
}

/// The default settings with the parameter range `[-1/2, 1/2]`.
fn within_half() -> Settings {
    Settings {
        p_min: -0.5,
        p_max: 0.5,
        ..Settings::default()
    }
}

#[test]
fn circle_turning_points_and_closed_loop() {
    let settings = Settings {
        ds: 0.05,
        ds_max: 0.1,
        max_points: 1000,
        locate_tol: 1e-10,
        ..Settings::default()
    };
    let (mut c, start) = on_circle(settings);
    let br = c.follow(start);
    assert!(matches!(br.stop, Stop::Closed), "{:?}", br.stop);
    let turning: Vec<f64> = br
        .special
        .iter()
        .filter(|s| s.test == TestKind::Turning)
        .map(|s| s.point.p)
        .collect();
    assert_eq!(turning.len(), 2, "{turning:?}");
    assert!(turning.iter().any(|p| (p - 1.0).abs() < 1e-9));
    assert!(turning.iter().any(|p| (p + 1.0).abs() < 1e-9));
    // u = 0.5 at p = +-sqrt(3)/2, p = 0.25 twice.
    let zeros_of = |t: CircleTest| -> Vec<&Special<(), CircleTest>> {
        br.special
            .iter()
            .filter(|s| s.test == TestKind::Problem(t))
            .collect()
    };
    let zeros = zeros_of(CircleTest::UHalf);
    assert_eq!(zeros.len(), 2);
    for z in zeros {
        assert!((z.point.p.abs() - 0.75f64.sqrt()).abs() < 1e-9);
        assert!(z.converged);
    }
    let q = zeros_of(CircleTest::PQuarter);
    assert_eq!(q.len(), 2);
    for z in q {
        assert!((z.point.p - 0.25).abs() < 1e-10);
    }
}

#[test]
fn parameter_bound_and_step_floor() {
    let settings = within_half();
    let (mut c, start) = on_circle(settings);
    let br = c.follow(start);
    assert!(matches!(br.stop, Stop::ParameterBound), "{:?}", br.stop);
    assert!(br.points.last().unwrap().p > 0.5);
    // No solution near u = 3, p = 3: the first correction fails with a clear error.
    let mut c = Continuation::new(
        circle(),
        Settings {
            newton_max_iter: 3,
            ..settings
        },
    );
    let e = c
        .first_point(&[0.0], 3.0, &[0.0, 1.0], &[0.0, 1.0])
        .unwrap_err();
    assert!(matches!(e, AnalysisError::Newton(_)), "{e}");
}

#[test]
fn step_floor_keeps_the_partial_branch() {
    let mut c = Continuation::new(
        wall(),
        Settings {
            ds_min: 1e-6,
            ..Settings::default()
        },
    );
    let start = c
        .first_point(&[0.0], 0.0, &[0.0, 1.0], &[0.0, 1.0])
        .unwrap();
    let br = c.follow(start);
    match &br.stop {
        Stop::StepFloor { p, reason, .. } => {
            assert!(*p <= 0.3 && *p > 0.29, "{p}");
            assert!(reason.to_string().contains("wall"), "{reason}");
        }
        s => panic!("unexpected stop {s:?}"),
    }
    assert!(br.points.len() > 5);
}

/// The stepper gives the same branch as `follow`, one step per call, and a stopped branch
/// resumed with a wider parameter range goes on from its last point.
#[test]
fn stepping_matches_follow_and_resumes() {
    let settings = within_half();
    let (mut c, start) = on_circle(settings);
    let whole = c.follow(start.clone());
    let mut tracer = c.begin(start);
    let mut accepted = 0;
    let mut accept = |_: &Point<()>, _: &[Special<(), CircleTest>]| Verdict::Accept;
    loop {
        match c.step(&mut tracer, &mut accept) {
            Step::Accepted { index, .. } => {
                accepted += 1;
                assert_eq!(index, accepted);
            }
            Step::Retry { .. } => {}
            Step::Stopped(stop) => {
                assert!(matches!(stop, Stop::ParameterBound), "{stop:?}");
                break;
            }
        }
    }
    assert_eq!(tracer.branch.points.len(), whole.points.len());
    for (a, b) in tracer.branch.points.iter().zip(&whole.points) {
        assert_eq!(a.p, b.p);
    }
    let n = tracer.branch.points.len();
    c.settings.p_max = 0.9;
    tracer.resume(c.settings.ds);
    while !tracer.stopped() {
        c.step(&mut tracer, &mut accept);
    }
    assert!(matches!(tracer.branch.stop, Stop::ParameterBound));
    assert!(tracer.branch.points.len() > n);
    assert!(tracer.branch.points.last().unwrap().p > 0.9);
}
