//! Peer benchmark of the bogie (`shared/reference/bogie-model.md`, 14 states) with the crate
//! `differential-equations` 0.7 DOP853: one simulation, and a sweep of speeds.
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
//! (equal accuracy), and only that run is timed.
//!
//! Run from the repository root:
//! `cargo run --release --manifest-path bench/peers/rust/Cargo.toml --bin bogie -- [options]`

use differential_equations::prelude::{ExplicitRungeKutta, IVP};
use wheelset_rust_peers::bogie::{BogieParams, PeerBogie};
use wheelset_rust_peers::{cpu_ns, median};

/// One run: x(T), accepted, rejected, RHS.
type Outcome = Result<([f64; 14], u64, u64, u64), String>;

fn run(sys: &PeerBogie, x0: [f64; 14], duration: f64, rtol: f64) -> Outcome {
    let method = ExplicitRungeKutta::dop853()
        .rtol(rtol)
        .atol(1e-3 * rtol)
        .max_steps(1_000_000_000);
    let sol = IVP::ode(sys, 0.0, duration, x0)
        .t_eval([duration])
        .method(method)
        .solve()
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

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let set = arg(&args, "--set").unwrap_or("S");
    let p = BogieParams::named(set).expect("--set L, M or S");
    let speed = num(&args, "--speed", 70.0 * 0.44704);
    let duration = num(&args, "--duration", 100.0);
    let mut rtol = num(&args, "--rtol", 1e-10);
    let repeats = num(&args, "--repeats", 5.0) as usize;
    let mut x0 = [0.0; 14];
    x0[0] = num(&args, "--q1", 0.005);
    if let Some(file) = arg(&args, "--segments") {
        let text = std::fs::read_to_string(file).expect("a readable segment file");
        let segs: Vec<Vec<f64>> = text
            .lines()
            .map(|l| l.split(',').map(|s| s.parse().expect("a number")).collect())
            .collect();
        let sweep_error = |rtol: f64| {
            let mut err: f64 = 0.0;
            let mut rhs = 0;
            for s in &segs {
                let sys = PeerBogie { p, v: s[0] };
                let start: [f64; 14] = s[1..15].try_into().expect("14 numbers");
                let (x, _, _, r) = run(&sys, start, duration, rtol).expect("integration");
                rhs += r;
                for (a, b) in x.iter().zip(&s[15..29]) {
                    err = err.max((a - b).abs());
                }
            }
            (err, rhs)
        };
        if let Some(target) = arg(&args, "--target") {
            let target: f64 = target.parse().expect("--target E");
            loop {
                let (err, _) = sweep_error(rtol);
                println!("rtol {rtol:.3e}: max segment error {err:.3e}");
                if err <= target || rtol < 1e-15 {
                    break;
                }
                rtol /= 10f64.sqrt();
            }
        }
        let (min, med, (err, rhs)) = timed(repeats, || sweep_error(rtol));
        println!(
            "segments set {set} x {duration} s, rtol {rtol:.4e}: cpu min {min:.2} ms, median {med:.2} ms, {rhs} RHS, max segment error {err:.3e}"
        );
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
                let (x1, _, _, r) = run(&sys, x, duration, rtol).expect("integration");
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
            let (x, ..) = run(&sys, x0, duration, rtol).expect("integration");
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
    let (min, med, out) = timed(repeats, || run(&sys, x0, duration, rtol));
    let (x, acc, rej, rhs) = out.expect("integration");
    println!(
        "differential-equations 0.7 DOP853, set {set}, V = {speed} m/s, {duration} s, rtol {rtol:.3e}: cpu min {min:.2} ms, median {med:.2} ms, {acc} accepted, {rej} rejected, {rhs} RHS"
    );
    println!("x_end = {}", print_state(&x));
}
