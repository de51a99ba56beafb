//! Timings of the bogie (`reference/bogie-model.md`, a reconstruction) for `docs/benchmarks.md`,
//! section "Bogie", against the peer `bench/peers/rust/src/bin/bogie.rs`
//! (differential-equations 0.7 DOP853 on the same equations):
//!
//! 1. **One simulation**: set S at 70 mph (31.2928 m/s) from `q1(0) = 0.005` m (the rest 0) over
//!    100 s, DOP853 at `rtol = 1e-10`, `atol = 1e-13`: x(100 s), the steps, the minimum and
//!    median CPU time of `REPEATS` runs, and the max-norm error against a reference (DOP853 at
//!    `rtol = 1e-14`, cross-checked by Verner 6(5) at `1e-14`: the difference is printed as the
//!    reference's error bound). The reference state is printed for the peer's `--ref`.
//! 2. **A sweep**: the same set, 50 speeds from 25 to 35 m/s, each 20 s from the state the
//!    previous speed ended on (follow mode), DOP853 at `rtol = 1e-8`: CPU time of the sweep.
//! 3. **Cost per right-hand side**: `2e7` evaluations of the bogie's and the wheelset's field at
//!    a state inside the creep law's unsaturated region, CPU ns per call (the minimum of
//!    `REPEATS` loops), and their ratio; and the same with the creep law chosen at run time
//!    (`RuntimeCreep`, a `match` over the two laws in every call) instead of the compile-time
//!    generic law: the measurement behind the choice recorded in `docs/architecture.md`.
//!
//! 4. **The sweep's segments at equal accuracy, a work-precision table** (`-- REPEATS segments
//!    FILE [STATES]`): the sweep of 2. in follow mode at `rtol = 1e-14` gives each speed's start
//!    and end state (written to `FILE` for the peer's `--segments`, one line
//!    `V, start (14), end (14)` per speed); each of the 50 segments is then integrated from its
//!    reference start state, and the sweep's cost is the sum, its error the largest max-norm
//!    error of a segment's end state. (The end state of the follow-mode sweep itself is not
//!    reproducible between tolerances: the sweep crosses a bistable window,
//!    `docs/benchmarks.md`.) The reference's error bound: Verner 6(5) at `rtol = 1e-14` on the
//!    same segments. Every method (DOP853, Verner 6(5), Rodas4, Auto) runs over a range of
//!    tolerances (`atol = 1e-3 rtol`); stdout is CSV `method,rtol,cpu_ms,error,rhs,attempts,
//!    cpu_median_ms` with `#` comments (the input of `hunting-report`'s `wp_plot`), and
//!    `STATES`, if given, receives every run's 50 end states (`method,rtol,segment,x`, 17
//!    digits: a bit-identity check of the integrators; `-` for none). `PART` (after `STATES`)
//!    takes `all` the segments (the default), those that start at `rest` (every component
//!    below 1e-6) or the `moving` ones (hunting, or decaying from 5 mm): the two regimes whose
//!    steps are held by stability and by accuracy; `FILE` then holds that part only.
//!
//! Usage: `nice cargo run --release -p hunting-analysis --example bogie_bench [-- REPEATS]`;
//! `-- REPEATS sweep RTOL [METHOD]` runs only the sweep at `RTOL` with `METHOD` (`dop853`,
//! the default, `verner65`, `stiff` or `auto`), without its reference (for
//! `valgrind --tool=callgrind`, whose instruction counts are repeatable on a loaded machine).

use std::hint::black_box;

use hunting_models::{
    Bogie, BogieSet, CreepForce, CreepLaw, CreepParams, DeadBandSpring, LinearKalker, MPH,
    Parametric, Params, VermeulenJohnson, Wheelset,
};
use hunting_ode::method::{Auto, Dop853, Rodas4, Verner65};
use hunting_ode::{Integrator, Method, MethodKind, Options, Stats, System};

mod cpu_time;
use cpu_time::timed;

/// `x(t_end)` of `method` from `x0` and the integrator's counters, `atol = 1e-3 rtol`.
fn integrate<M: Method<14>>(
    sys: &Bogie,
    method: M,
    x0: [f64; 14],
    t_end: f64,
    rtol: f64,
) -> ([f64; 14], Stats) {
    let opts = Options::with_tol(rtol, 1e-3 * rtol);
    let mut it = Integrator::new(sys, method, 0.0, x0, opts).expect("valid options");
    it.integrate_to(t_end).expect("integration");
    (*it.x(), it.stats())
}

fn max_diff(a: &[f64; 14], b: &[f64; 14]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn simulation(repeats: usize) {
    let mut bogie = Bogie::from_set(BogieSet::S);
    bogie.set("V", 70.0 * MPH).expect("a valid speed");
    let mut x0 = [0.0; 14];
    x0[0] = 0.005;
    let (reference, ..) = integrate(&bogie, Dop853::new(), x0, 100.0, 1e-14);
    let (check, ..) = integrate(&bogie, Verner65::new(), x0, 100.0, 1e-14);
    let list: Vec<String> = reference.iter().map(|v| format!("{v:.17e}")).collect();
    println!("reference x(100 s) = {}", list.join(","));
    println!(
        "reference bound (DOP853 against Verner65 at rtol 1e-14): {:.2e}",
        max_diff(&reference, &check)
    );
    let (min, med, (x, stats)) = timed(repeats, || {
        integrate(&bogie, Dop853::new(), x0, 100.0, 1e-10)
    });
    let (acc, rej) = (stats.accepted, stats.rejected);
    println!(
        "hunting dop853, set S, 70 mph, 100 s, rtol 1e-10: cpu min {min:.2} ms, median {med:.2} ms, {acc} accepted, {rej} rejected, error {:.3e}",
        max_diff(&x, &reference)
    );
}

/// The sweep's final state: 50 speeds from 25 to 35 m/s, 20 s each, in follow mode, DOP853.
fn sweep_run(bogie: &Bogie, rtol: f64) -> [f64; 14] {
    sweep_run_with(bogie, rtol, Dop853::new)
}

/// [`sweep_run`] with the methods `method()`.
fn sweep_run_with<M: Method<14>>(bogie: &Bogie, rtol: f64, method: impl Fn() -> M) -> [f64; 14] {
    let (n, a, b) = (50usize, 25.0, 35.0);
    let mut sys = bogie.clone();
    let mut x = [0.0; 14];
    x[0] = 0.005;
    for k in 0..n {
        sys.set("V", a + (b - a) * k as f64 / (n - 1) as f64)
            .expect("a valid speed");
        x = integrate(&sys, method(), x, 20.0, rtol).0;
    }
    x
}

/// One segment of the sweep: the speed, the start and the end state of the reference.
type Segment = (f64, [f64; 14], [f64; 14]);

/// The reference segments: the sweep of [`sweep_run`] at `rtol = 1e-14`.
fn reference_segments(bogie: &Bogie) -> Vec<Segment> {
    let (n, a, b) = (50usize, 25.0, 35.0);
    let mut sys = bogie.clone();
    let mut x = [0.0; 14];
    x[0] = 0.005;
    let mut out = Vec::new();
    for k in 0..n {
        let v = a + (b - a) * k as f64 / (n - 1) as f64;
        sys.set("V", v).expect("a valid speed");
        let end = integrate(&sys, Dop853::new(), x, 20.0, 1e-14).0;
        out.push((v, x, end));
        x = end;
    }
    out
}

/// One method's run over the segments: the largest max-norm error of a segment's end state,
/// the right-hand sides and step attempts of all segments, and the end states.
struct SegmentRun {
    error: f64,
    rhs: u64,
    attempts: u64,
    ends: Vec<[f64; 14]>,
}

/// Every segment integrated by `method()` at `rtol` from its reference start.
fn run_segments<M: Method<14>>(
    bogie: &Bogie,
    segs: &[Segment],
    rtol: f64,
    method: impl Fn() -> M,
) -> SegmentRun {
    let mut sys = bogie.clone();
    let mut run = SegmentRun {
        error: 0.0,
        rhs: 0,
        attempts: 0,
        ends: Vec::with_capacity(segs.len()),
    };
    for (v, start, end) in segs {
        sys.set("V", *v).expect("a valid speed");
        let (x, stats) = integrate(&sys, method(), *start, 20.0, rtol);
        run.error = run.error.max(max_diff(&x, end));
        run.rhs += stats.rhs();
        run.attempts += stats.accepted + stats.rejected;
        run.ends.push(x);
    }
    run
}

/// [`run_segments`] with the method named by `kind`.
fn run_segments_with(bogie: &Bogie, segs: &[Segment], rtol: f64, kind: MethodKind) -> SegmentRun {
    match kind {
        MethodKind::Dop853 => run_segments(bogie, segs, rtol, Dop853::new),
        MethodKind::Verner65 => run_segments(bogie, segs, rtol, Verner65::new),
        MethodKind::Stiff => run_segments(bogie, segs, rtol, Rodas4::new),
        MethodKind::Auto => run_segments(bogie, segs, rtol, Auto::new),
    }
}

/// The work-precision grid of the segments: each method and its tolerances (`Rodas4` in
/// half decades, where its time changes fastest; `Auto` only where it may switch).
fn wp_grid() -> Vec<(MethodKind, Vec<f64>)> {
    let decades = |lo: i32, hi: i32| (lo..=hi).map(|k| 10f64.powi(-k)).collect::<Vec<_>>();
    let halves = (12..=20).map(|k| 10f64.powf(-k as f64 / 2.0)).collect();
    vec![
        (MethodKind::Dop853, decades(6, 11)),
        (MethodKind::Verner65, decades(6, 10)),
        (MethodKind::Stiff, halves),
        (MethodKind::Auto, decades(5, 8)),
    ]
}

/// Which of the sweep's segments a run takes: all, those that start at rest (every state
/// component below `1e-6` in magnitude: the trivial solution, where an explicit method's step
/// is held by its stability region), or the others (hunting, or decaying from 5 mm).
#[derive(Debug, Clone, Copy)]
enum Part {
    All,
    Rest,
    Moving,
}

impl Part {
    fn parse(s: &str) -> Option<Self> {
        match s {
            "all" => Some(Self::All),
            "rest" => Some(Self::Rest),
            "moving" => Some(Self::Moving),
            _ => None,
        }
    }

    fn holds(self, (_, start, _): &Segment) -> bool {
        let at_rest = start.iter().all(|x| x.abs() < 1e-6);
        match self {
            Self::All => true,
            Self::Rest => at_rest,
            Self::Moving => !at_rest,
        }
    }
}

/// Writes the reference segments to `file`, one line `V, start (14), end (14)` per speed.
fn write_segments(segs: &[Segment], file: &str) {
    let lines: Vec<String> = segs
        .iter()
        .map(|(v, a, b)| {
            let nums: Vec<String> = std::iter::once(*v)
                .chain(a.iter().copied())
                .chain(b.iter().copied())
                .map(|x| format!("{x:.17e}"))
                .collect();
            nums.join(",")
        })
        .collect();
    std::fs::write(file, lines.join("\n") + "\n").expect("writable segment file");
}

/// The segments' work-precision table as CSV on stdout (`method,rtol,cpu_ms,error,rhs,
/// attempts,cpu_median_ms`, `#` comment lines, the format of `wp_plot`); with `states`, every
/// run's end states are written there (`method,rtol,segment,x (14)`, for bit-identity checks).
fn segments(repeats: usize, file: &str, states: Option<&str>, part: Part) {
    let bogie = Bogie::from_set(BogieSet::S);
    let segs: Vec<Segment> = reference_segments(&bogie)
        .into_iter()
        .filter(|seg| part.holds(seg))
        .collect();
    write_segments(&segs, file);
    println!("# part {part:?}: {} segments", segs.len());
    println!(
        "# segments written to {file}; reference bound (Verner65 at rtol 1e-14 on the same segments): {:.2e}",
        run_segments(&bogie, &segs, 1e-14, Verner65::new).error
    );
    println!("method,rtol,cpu_ms,error,rhs,attempts,cpu_median_ms");
    let mut out = String::new();
    for (kind, rtols) in wp_grid() {
        for rtol in rtols {
            let (min, med, run) = timed(repeats, || run_segments_with(&bogie, &segs, rtol, kind));
            println!(
                "{},{rtol:.4e},{min:.3},{:.4e},{},{},{med:.3}",
                kind.name(),
                run.error,
                run.rhs,
                run.attempts
            );
            for (k, x) in run.ends.iter().enumerate() {
                let nums: Vec<String> = x.iter().map(|v| format!("{v:.17e}")).collect();
                out += &format!("{},{rtol:.4e},{k},{}\n", kind.name(), nums.join(","));
            }
        }
    }
    if let Some(path) = states.filter(|p| *p != "-") {
        std::fs::write(path, out).expect("writable states file");
    }
}

fn sweep(repeats: usize) {
    let bogie = Bogie::from_set(BogieSet::S);
    let reference = sweep_run(&bogie, 1e-14);
    let list: Vec<String> = reference.iter().map(|v| format!("{v:.17e}")).collect();
    println!("sweep reference (rtol 1e-14) x_end = {}", list.join(","));
    for rtol in [1e-8, 1e-10] {
        let (min, med, x) = timed(repeats, || sweep_run(&bogie, rtol));
        println!(
            "hunting dop853 sweep, set S, 25:35:50 x 20 s, rtol {rtol:e}: cpu min {min:.2} ms, median {med:.2} ms, error of x_end {:.3e}",
            max_diff(&x, &reference)
        );
    }
}

/// CPU ns per call of `sys.rhs` at `x`, the minimum over `repeats` loops of `calls`.
fn rhs_cost<S: System<N>, const N: usize>(sys: &S, x: [f64; N], repeats: usize) -> f64 {
    let calls = 20_000_000u64;
    let (min, ..) = timed(repeats, || {
        let mut dx = [0.0; N];
        let mut y = x;
        for _ in 0..calls {
            sys.rhs(0.0, black_box(&y), &mut dx);
            // Every result is observed and every input opaque: no call can be elided.
            black_box(&mut dx);
            y[0] = black_box(y[0]);
        }
        dx
    });
    min * 1e6 / calls as f64
}

/// A creep law chosen at run time: a `match` in every call instead of a type parameter.
#[derive(Debug, Clone)]
enum RuntimeCreep {
    VermeulenJohnson(VermeulenJohnson),
    Linear(LinearKalker),
}

impl CreepLaw for RuntimeCreep {
    fn from_creep_params(params: &CreepParams) -> Self {
        if std::env::var_os("BOGIE_BENCH_LINEAR").is_some() {
            Self::Linear(LinearKalker::from_creep_params(params))
        } else {
            Self::VermeulenJohnson(VermeulenJohnson::from_creep_params(params))
        }
    }
    fn force(&self, p: f64, q: f64) -> [f64; 2] {
        match self {
            Self::VermeulenJohnson(l) => l.force(p, q),
            Self::Linear(l) => l.force(p, q),
        }
    }
    fn force_with_derivatives(&self, p: f64, q: f64) -> CreepForce {
        match self {
            Self::VermeulenJohnson(l) => l.force_with_derivatives(p, q),
            Self::Linear(l) => l.force_with_derivatives(p, q),
        }
    }
    fn opposed(&self, p: f64, q: f64, s: [f64; 2], a: [f64; 2]) -> [f64; 2] {
        match self {
            Self::VermeulenJohnson(l) => l.opposed(p, q, s, a),
            Self::Linear(l) => l.opposed(p, q, s, a),
        }
    }
}

fn rhs_costs(repeats: usize) {
    let set = BogieSet::S.params();
    let mut bogie = Bogie::from_set(BogieSet::S);
    bogie.set("V", 70.0 * MPH).expect("a valid speed");
    let mut bogie_rt = Bogie::<RuntimeCreep, DeadBandSpring>::with_laws(set).expect("valid");
    bogie_rt.set("V", 70.0 * MPH).expect("a valid speed");
    let mut xb = [0.0; 14];
    (xb[0], xb[2], xb[4], xb[7], xb[8]) = (2e-3, 1e-3, 5e-4, 1e-3, 1e-4);
    let wheelset = Wheelset::new(Params::default()).expect("table 1");
    let wheelset_rt =
        Wheelset::<RuntimeCreep, DeadBandSpring>::with_laws(Params::default()).expect("valid");
    let xw = [2e-3, 1e-3, 1e-4, 1e-4];
    // Interleaved, twice, so that a drift of the machine shows.
    for round in 1..=2 {
        let nb = rhs_cost(&bogie, xb, repeats);
        let nw = rhs_cost(&wheelset, xw, repeats);
        let nbr = rhs_cost(&bogie_rt, xb, repeats);
        let nwr = rhs_cost(&wheelset_rt, xw, repeats);
        println!(
            "round {round}: cost per RHS: bogie {nb:.2} ns, wheelset {nw:.2} ns, ratio {:.2}; \
             run-time creep law: bogie {nbr:.2} ns ({:+.1} %), wheelset {nwr:.2} ns ({:+.1} %)",
            nb / nw,
            100.0 * (nbr / nb - 1.0),
            100.0 * (nwr / nw - 1.0)
        );
    }
}

/// `-- REPEATS sweep RTOL [METHOD]`: the follow-mode sweep alone.
fn sweep_only(repeats: usize, rtol: f64, kind: MethodKind) {
    let bogie = Bogie::from_set(BogieSet::S);
    let (min, med, x) = timed(repeats, || match kind {
        MethodKind::Dop853 => sweep_run(&bogie, rtol),
        MethodKind::Verner65 => sweep_run_with(&bogie, rtol, Verner65::new),
        MethodKind::Stiff => sweep_run_with(&bogie, rtol, Rodas4::new),
        MethodKind::Auto => sweep_run_with(&bogie, rtol, Auto::new),
    });
    println!(
        "sweep only, {}, rtol {rtol:e}: cpu min {min:.2} ms, median {med:.2} ms, x_end[0] {:.17e}",
        kind.name(),
        x[0]
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let repeats = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(5);
    match args.get(2).map(String::as_str) {
        Some("segments") => {
            let file = args.get(3).map_or("bogie_segments.csv", String::as_str);
            let part = args
                .get(5)
                .map_or(Some(Part::All), |s| Part::parse(s))
                .expect("PART: all, rest or moving");
            segments(repeats, file, args.get(4).map(String::as_str), part);
        }
        Some("sweep") => {
            let rtol = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(1e-8);
            let kind = args
                .get(4)
                .map_or(Some(MethodKind::Dop853), |s| MethodKind::parse(s))
                .expect("METHOD: verner65, dop853, stiff or auto");
            sweep_only(repeats, rtol, kind);
        }
        _ => {
            simulation(repeats);
            sweep(repeats);
            rhs_costs(repeats);
        }
    }
}
