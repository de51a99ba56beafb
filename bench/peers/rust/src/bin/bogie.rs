//! Peer benchmark of the bogie (`shared/reference/bogie-model.md`, 14 states) with the crate
//! `differential-equations` 0.7 (DOP853, or Radau5): one simulation, a sweep of speeds, and
//! the sweep's segments.
//!
//! **Simulation** (default): set `--set` (S) at `--speed` (31.2928 m/s = 70 mph) from
//! `q1(0) = --q1` (0.005 m, the rest 0) over `--duration` (100 s) at `--rtol` (1e-10, atol
//! 1e-3 rtol); prints x(T) (for the error against `--ref`, 14 comma-separated numbers), the
//! accepted and rejected steps, the RHS count and the minimum and median CPU time of
//! `--repeats` runs. With `--ref` and `--target E`, the tolerances are divided by 10^(1/2) per
//! try until the max-norm error of x(T) is at most `E` (equal accuracy), and only that run is
//! timed.
//!
//! **Sweep** (`--sweep A:B:N`): `N` speeds from `A` to `B`, each integrated from the state the
//! previous speed ended on (follow mode, as `hunting sweep --direction up`) for
//! `--duration` seconds, and the CPU time of the whole sweep (minimum of `--repeats`); the
//! final state of the last speed is printed for the equal-work check.
//!
//! **Segments** (`--segments FILE`, from `bogie_bench -- REPEATS segments FILE`): each line
//! `V, start (14), end (14)` of hunting's reference sweep; each segment is integrated for
//! `--duration` seconds from its start, and the largest max-norm error of an end state is
//! printed with the CPU time of all segments (minimum and median of `--repeats`). With
//! `--target E` the tolerances are divided by 10^(1/2) per try until that error is at most `E`
//! (equal accuracy), and only that run is timed. With `--wp R1,R2,...` each tolerance is timed
//! in turn and printed as a CSV row `method,rtol,cpu_ms,error,rhs,attempts,cpu_median_ms`
//! (a work-precision line, the format of `bogie_bench`'s).
//!
//! **Method** (`--method`, every mode): `dop853` (the default, `ExplicitRungeKutta::dop853`) or
//! `radau5` (`ImplicitRungeKutta::radau5`, Radau IIA of order 5 with Newton solves and the
//! crate's default forward-difference Jacobian: `PeerBogie` has no analytic one), both at
//! `atol = 1e-3 rtol`.
//!
//! Run from the repository root:
//! `cargo run --release --manifest-path bench/peers/rust/Cargo.toml --bin bogie -- [options]`

use differential_equations::prelude::{ExplicitRungeKutta, IVP, ImplicitRungeKutta};
use wheelset_rust_peers::bogie::{BogieParams, PeerBogie};
use wheelset_rust_peers::{cpu_ns, median};

/// One run: x(T), accepted, rejected, RHS.
type Outcome = Result<([f64; 14], u64, u64, u64), String>;

/// The peer's method (`--method`): DOP853 (the default) or Radau IIA of order 5 with its
/// default forward-difference Jacobian (`PeerBogie` has no analytic one) and Newton solves.
#[derive(Clone, Copy)]
enum PeerMethod {
    Dop853,
    Radau5,
}

impl PeerMethod {
    fn parse(name: &str) -> Self {
        match name {
            "dop853" => Self::Dop853,
            "radau5" => Self::Radau5,
            _ => panic!("--method dop853 or radau5"),
        }
    }

    fn name(self) -> &'static str {
        match self {
            Self::Dop853 => "de-dop853",
            Self::Radau5 => "de-radau5",
        }
    }
}

fn run(sys: &PeerBogie, x0: [f64; 14], duration: f64, rtol: f64, m: PeerMethod) -> Outcome {
    let ivp = IVP::ode(sys, 0.0, duration, x0).t_eval([duration]);
    let sol = match m {
        PeerMethod::Dop853 => ivp
            .method(
                ExplicitRungeKutta::dop853()
                    .rtol(rtol)
                    .atol(1e-3 * rtol)
                    .max_steps(1_000_000_000),
            )
            .solve(),
        PeerMethod::Radau5 => ivp
            .method(
                ImplicitRungeKutta::radau5()
                    .rtol(rtol)
                    .atol(1e-3 * rtol)
                    .max_steps(1_000_000_000),
            )
            .solve(),
    }
    .map_err(|e| format!("{e:?}"))?;
    let x = *sol.y.last().ok_or("no output")?;
    Ok((
        x,
        sol.steps.accepted as u64,
        sol.steps.rejected as u64,
        sol.evals.function as u64,
    ))
}

fn arg<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map(String::as_str)
}

fn num(args: &[String], name: &str, default: f64) -> f64 {
    arg(args, name).map_or(default, |s| s.parse().expect("a number"))
}

/// CPU milliseconds of `f`, minimum and median over `repeats` runs, and its last result.
fn timed<T>(repeats: usize, mut f: impl FnMut() -> T) -> (f64, f64, T) {
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let c0 = cpu_ns().unwrap_or(0);
        last = Some(f());
        let c1 = cpu_ns().unwrap_or(0);
        times.push((c1 - c0) as f64 * 1e-6);
    }
    let min = times.iter().copied().fold(f64::INFINITY, f64::min);
    let med = median(&mut times).unwrap_or(f64::NAN);
    (min, med, last.expect("at least one run"))
}

fn print_state(x: &[f64; 14]) -> String {
    x.iter()
        .map(|v| format!("{v:.17e}"))
        .collect::<Vec<_>>()
        .join(",")
}

/// The segments of `bogie_bench -- REPEATS segments FILE`, each a line `V, start (14), end (14)`.
fn read_segments(file: &str) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(file).expect("a readable segment file");
    text.lines()
        .map(|l| l.split(',').map(|s| s.parse().expect("a number")).collect())
        .collect()
}

/// Every segment integrated from its start at `rtol`: the largest max-norm error of an end
/// state, the RHS evaluations and the step attempts of all segments.
fn segments_error(
    segs: &[Vec<f64>],
    p: BogieParams,
    duration: f64,
    rtol: f64,
    m: PeerMethod,
) -> (f64, u64, u64) {
    let (mut err, mut rhs, mut attempts) = (0.0f64, 0, 0);
    for s in segs {
        let sys = PeerBogie { p, v: s[0] };
        let start: [f64; 14] = s[1..15].try_into().expect("14 numbers");
        let (x, acc, rej, r) = run(&sys, start, duration, rtol, m).expect("integration");
        rhs += r;
        attempts += acc + rej;
        for (a, b) in x.iter().zip(&s[15..29]) {
            err = err.max((a - b).abs());
        }
    }
    (err, rhs, attempts)
}

/// `--segments FILE`: the timed segments at `rtol` (after the `--target` search), or with
/// `--wp R1,R2,...` one CSV row `method,rtol,cpu_ms,error,rhs,attempts,cpu_median_ms` per
/// tolerance (the format of `bogie_bench`'s work-precision table).
fn segments(
    args: &[String],
    file: &str,
    (p, set): (BogieParams, &str),
    duration: f64,
    mut rtol: f64,
    m: PeerMethod,
) {
    let segs = read_segments(file);
    let repeats = num(args, "--repeats", 5.0) as usize;
    if let Some(list) = arg(args, "--wp") {
        println!("method,rtol,cpu_ms,error,rhs,attempts,cpu_median_ms");
        for r in list.split(',') {
            let r: f64 = r.parse().expect("--wp R1,R2,...");
            let (min, med, (err, rhs, att)) =
                timed(repeats, || segments_error(&segs, p, duration, r, m));
            println!(
                "{},{r:.4e},{min:.3},{err:.4e},{rhs},{att},{med:.3}",
                m.name()
            );
        }
        return;
    }
    if let Some(target) = arg(args, "--target") {
        let target: f64 = target.parse().expect("--target E");
        loop {
            let (err, ..) = segments_error(&segs, p, duration, rtol, m);
            println!("rtol {rtol:.3e}: max segment error {err:.3e}");
            if err <= target || rtol < 1e-15 {
                break;
            }
            rtol /= 10f64.sqrt();
        }
    }
    let (min, med, (err, rhs, _)) = timed(repeats, || segments_error(&segs, p, duration, rtol, m));
    println!(
        "segments set {set} x {duration} s, {}, rtol {rtol:.4e}: cpu min {min:.2} ms, median {med:.2} ms, {rhs} RHS, max segment error {err:.3e}",
        m.name()
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let set = arg(&args, "--set").unwrap_or("S");
    let p = BogieParams::named(set).expect("--set L, M or S");
    let speed = num(&args, "--speed", 70.0 * 0.44704);
    let duration = num(&args, "--duration", 100.0);
    let mut rtol = num(&args, "--rtol", 1e-10);
    let repeats = num(&args, "--repeats", 5.0) as usize;
    let method = PeerMethod::parse(arg(&args, "--method").unwrap_or("dop853"));
    let mut x0 = [0.0; 14];
    x0[0] = num(&args, "--q1", 0.005);
    if let Some(file) = arg(&args, "--segments") {
        segments(&args, file, (p, set), duration, rtol, method);
        return;
    }
    if let Some(spec) = arg(&args, "--sweep") {
        let v: Vec<f64> = spec.split(':').map(|s| s.parse().expect("A:B:N")).collect();
        let n = v[2] as usize;
        let (min, med, (x, rhs)) = timed(repeats, || {
            let mut x = x0;
            let mut rhs = 0;
            for k in 0..n {
                let vk = v[0] + (v[1] - v[0]) * k as f64 / (n - 1).max(1) as f64;
                let sys = PeerBogie { p, v: vk };
                let (x1, _, _, r) = run(&sys, x, duration, rtol, method).expect("integration");
                x = x1;
                rhs += r;
            }
            (x, rhs)
        });
        println!(
            "sweep set {set} {spec} x {duration} s, rtol {rtol:e}: cpu min {min:.2} ms, median {med:.2} ms, {rhs} RHS"
        );
        println!("x_end = {}", print_state(&x));
        return;
    }
    let sys = PeerBogie { p, v: speed };
    if let (Some(r), Some(target)) = (arg(&args, "--ref"), arg(&args, "--target")) {
        let reference: Vec<f64> = r.split(',').map(|s| s.parse().expect("number")).collect();
        let target: f64 = target.parse().expect("--target E");
        loop {
            let (x, ..) = run(&sys, x0, duration, rtol, method).expect("integration");
            let err = x
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            println!("rtol {rtol:.3e}: error {err:.3e}");
            if err <= target || rtol < 1e-15 {
                break;
            }
            rtol /= 10f64.sqrt();
        }
    }
    let (min, med, out) = timed(repeats, || run(&sys, x0, duration, rtol, method));
    let (x, acc, rej, rhs) = out.expect("integration");
    println!(
        "differential-equations 0.7 {}, set {set}, V = {speed} m/s, {duration} s, rtol {rtol:.3e}: cpu min {min:.2} ms, median {med:.2} ms, {acc} accepted, {rej} rejected, {rhs} RHS",
        method.name()
    );
    println!("x_end = {}", print_state(&x));
}
