//! Benchmark table for `docs/benchmarks.md`: every integration method on the wheelset of
//! Knudsen, Feldberg & True (1992), eqs (1)-(14), table 1.
//!
//! Runs, per method, the 1000 s trajectory at V = 12 m/s from x0 = (1e-3, 0, 0, 0) (flange
//! contact every half period) at rtol = 1e-10, atol = 1e-13, and the automatic method (plus the
//! explicit pair, for comparison) on the stiff case V = 0.2 m/s, 200 s, rtol = 1e-8,
//! atol = 1e-11. The solution is sampled every 100 s from the dense output
//! ([`hunting_analysis::timeseries::simulate`]), so the sample at t = 100 s does not constrain
//! the steps. For each run it prints the median CPU time (of this thread, from
//! `/proc/thread-self/schedstat`: the machine may be shared, and the CPU time does not count
//! the time other processes hold the CPU) and wall time of `--repeats` runs (runs under 10 ms
//! are repeated 20 times as often), the accepted and
//! rejected steps, the right-hand-side evaluations (method stages, dense-output stages and the
//! driver's restarts on the flange surfaces), and the max-norm error of x(100 s) against a
//! reference: DOP853 at rtol = 1e-14 integrated to exactly t = 100 s, cross-checked by Verner65
//! at rtol = 1e-14, whose max-norm difference is reported as the reference's own error bound.
//!
//! Usage (release build; the numbers in docs/benchmarks.md come from this):
//!
//! ```text
//! cargo run --release -p hunting-analysis --example bench_table -- \
//!     [--repeats 5] [--write-ref bench/peers/reference.json] [--only dop853]
//! ```
//!
//! `--only LABEL` runs only the rows with that label (e.g. `dop853`, `verner65`, for profiling).
//!
//! `--write-ref` writes the two reference states (and their cross-check bounds) as JSON for the
//! peer scripts in `bench/peers/`.

use std::time::Instant;

use hunting_analysis::timeseries::simulate;
use hunting_models::{Params, Wheelset};
use hunting_ode::method::{Dop853, Verner65};
use hunting_ode::{Integrator, Method, MethodKind, Options};

/// One benchmark case.
#[derive(Clone, Copy)]
struct Case {
    speed: f64,
    duration: f64,
    rtol: f64,
    atol: f64,
}

/// V = 12 m/s, 1000 s, rtol 1e-10 (issue 2).
const FAST: Case = Case {
    speed: 12.0,
    duration: 1000.0,
    rtol: 1e-10,
    atol: 1e-13,
};

/// V = 0.2 m/s, 200 s, rtol 1e-8 (issue 2): stiff creep damping.
const SLOW: Case = Case {
    speed: 0.2,
    duration: 200.0,
    rtol: 1e-8,
    atol: 1e-11,
};

/// Initial state (m, m/s, rad, rad/s).
const X0: [f64; 4] = [1e-3, 0.0, 0.0, 0.0];

/// Runs shorter than this (ms) are repeated [`SHORT_FACTOR`] times as often.
const SHORT_MS: f64 = 10.0;

/// See [`SHORT_MS`].
const SHORT_FACTOR: usize = 20;

/// Time at which the error is measured, s.
const T_ERR: f64 = 100.0;

fn wheelset(speed: f64) -> Wheelset {
    let params = Params {
        v: speed,
        ..Params::default()
    };
    Wheelset::new(params).expect("table-1 parameters with a positive speed are valid")
}

/// x(T_ERR) from a run that ends exactly at T_ERR, at rtol = 1e-14.
fn reference<M: Method<4>>(sys: &Wheelset, m: M) -> [f64; 4] {
    let opts = Options {
        max_steps: 100_000_000,
        ..Options::with_tol(1e-14, 1e-17)
    };
    let mut it = Integrator::new(sys, m, 0.0, X0, opts).expect("finite initial state");
    it.integrate_to(T_ERR).expect("reference integration");
    *it.x()
}

fn max_diff(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

impl Row {
    /// The time used for comparisons: CPU time where available, else wall time (ms).
    fn time(&self) -> f64 {
        self.cpu_median_ms.unwrap_or(self.median_ms)
    }
}

/// One timed row.
struct Row {
    label: String,
    case: Case,
    median_ms: f64,
    cpu_median_ms: Option<f64>,
    accepted: u64,
    rejected: u64,
    rhs: u64,
    jacobians: u64,
    error: f64,
}

fn run(
    label: &str,
    method: MethodKind,
    case: Case,
    locate: bool,
    repeats: usize,
    xref: &[f64; 4],
) -> Result<Row, String> {
    let sys = wheelset(case.speed);
    let opts = Options {
        locate_surfaces: locate,
        max_steps: 100_000_000,
        ..Options::with_tol(case.rtol, case.atol)
    };
    let mut times = Vec::with_capacity(repeats);
    let mut cpu_times = Vec::with_capacity(repeats);
    let mut last = None;
    let mut n = repeats;
    let mut i = 0;
    while i < n {
        i += 1;
        let cpu0 = cpu_ns();
        let start = Instant::now();
        match simulate(&sys, X0, case.duration, T_ERR, method, opts) {
            Ok(ts) => {
                times.push(start.elapsed().as_secs_f64() * 1e3);
                if i == 1 && times[0] < SHORT_MS {
                    n = repeats * SHORT_FACTOR;
                }
                if let (Some(a), Some(b)) = (cpu0, cpu_ns()) {
                    cpu_times.push(b.saturating_sub(a) as f64 * 1e-6);
                }
                last = Some(ts);
            }
            Err(e) => {
                let cause = std::error::Error::source(&e).map(|s| s.to_string());
                return Err(format!("{e}: {}", cause.unwrap_or_default()));
            }
        }
    }
    let ts = last.expect("at least one repeat");
    let k =
        ts.t.iter()
            .position(|&t| t == T_ERR)
            .expect("sample at t = 100 s");
    Ok(Row {
        label: label.to_string(),
        case,
        median_ms: median(&mut times).unwrap_or(f64::NAN),
        cpu_median_ms: median(&mut cpu_times),
        accepted: ts.stats.accepted,
        rejected: ts.stats.rejected,
        rhs: ts.stats.rhs(),
        jacobians: ts.stats.method.jacobian,
        error: max_diff(&ts.x[k], xref),
    })
}

/// The median of `v` (sorted in place), `None` when empty.
fn median(v: &mut [f64]) -> Option<f64> {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

/// CPU time of this thread in ns, from `/proc/thread-self/schedstat` (Linux; `None`
/// elsewhere). The yield first makes the kernel bring the running task's account up to date.
/// Under load the wall time also counts the time other processes hold the CPU; the CPU time
/// does not.
fn cpu_ns() -> Option<u64> {
    std::thread::yield_now();
    let s = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = s.split_whitespace().next()?.parse().ok()?;
    (ns > 0).then_some(ns)
}

fn fmt_state(x: &[f64; 4]) -> String {
    let parts: Vec<String> = x.iter().map(|v| format!("{v:.17e}")).collect();
    format!("[{}]", parts.join(", "))
}

/// The command line: `[--repeats N] [--write-ref PATH] [--only LABEL]`.
struct CommandLine {
    repeats: usize,
    write_ref: Option<String>,
    only: Option<String>,
}

/// Reads [`CommandLine`] from the command line; exits with status 2 on a bad argument.
fn parse_args() -> CommandLine {
    let mut repeats = 5usize;
    let mut write_ref: Option<String> = None;
    let mut only: Option<String> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--repeats" => {
                repeats = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .filter(|&n: &usize| n > 0)
                    .unwrap_or_else(|| {
                        eprintln!("--repeats needs a positive integer");
                        std::process::exit(2)
                    })
            }
            "--write-ref" => {
                write_ref = Some(args.next().unwrap_or_else(|| {
                    eprintln!("--write-ref needs a path");
                    std::process::exit(2)
                }))
            }
            "--only" => {
                only = Some(args.next().unwrap_or_else(|| {
                    eprintln!("--only needs a row label, e.g. dop853");
                    std::process::exit(2)
                }))
            }
            other => {
                eprintln!(
                    "unknown argument {other}; usage: bench_table [--repeats N] [--write-ref PATH] [--only LABEL]"
                );
                std::process::exit(2)
            }
        }
    }
    CommandLine {
        repeats,
        write_ref,
        only,
    }
}

fn main() {
    let CommandLine {
        repeats,
        write_ref,
        only,
    } = parse_args();
    let fast = wheelset(FAST.speed);
    let slow = wheelset(SLOW.speed);
    let t0 = Instant::now();
    let ref_fast = reference(&fast, Dop853::<4>::new());
    let chk_fast = reference(&fast, Verner65::<4>::new());
    let ref_slow = reference(&slow, Dop853::<4>::new());
    let chk_slow = reference(&slow, Verner65::<4>::new());
    let bound_fast = max_diff(&ref_fast, &chk_fast);
    let bound_slow = max_diff(&ref_slow, &chk_slow);
    eprintln!("references computed in {:.1} s", t0.elapsed().as_secs_f64());
    println!("Reference x(100 s), DOP853 rtol 1e-14 atol 1e-17:");
    println!(
        "- V = 12:  {}  (|DOP853 - Verner65| = {bound_fast:.2e})",
        fmt_state(&ref_fast)
    );
    println!(
        "- V = 0.2: {}  (|DOP853 - Verner65| = {bound_slow:.2e})",
        fmt_state(&ref_slow)
    );
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    let mut push = |label: String, kind: MethodKind, case: Case, locate: bool, xref: &[f64; 4]| {
        if only.as_ref().is_some_and(|o| *o != label) {
            return;
        }
        match run(&label, kind, case, locate, repeats, xref) {
            Ok(r) => rows.push(r),
            Err(e) => failures.push(format!("hunting {label} at V = {}: {e}", case.speed)),
        }
    };
    for kind in MethodKind::ALL {
        push(kind.name().to_string(), kind, FAST, true, &ref_fast);
    }
    for kind in [MethodKind::Verner65, MethodKind::Dop853] {
        let label = format!("{} (kinks not located)", kind.name());
        push(label, kind, FAST, false, &ref_fast);
    }
    for kind in [MethodKind::Auto, MethodKind::Stiff, MethodKind::Verner65] {
        push(kind.name().to_string(), kind, SLOW, true, &ref_slow);
    }

    print_table(&rows, &failures, repeats);
    // The targets of the peers: hunting's fastest explicit method at V = 12 (kinks located)
    // and the automatic method at V = 0.2.
    let fastest = rows
        .iter()
        .filter(|r| r.case.speed == FAST.speed && (r.label == "verner65" || r.label == "dop853"))
        .min_by(|a, b| a.time().total_cmp(&b.time()));
    let auto_slow = rows
        .iter()
        .find(|r| r.case.speed == SLOW.speed && r.label == "auto");
    if only.is_some() {
        return;
    }
    let (Some(fastest), Some(auto_slow)) = (fastest, auto_slow) else {
        eprintln!("no explicit run at V = 12 or no automatic run at V = 0.2 succeeded");
        std::process::exit(1)
    };
    println!(
        "\nfastest explicit at V = 12: {} ({:.2} ms, error {:.2e}); auto at V = 0.2: {:.2} ms, error {:.2e} (CPU time where available)",
        fastest.label,
        fastest.time(),
        fastest.error,
        auto_slow.time(),
        auto_slow.error
    );
    if let Some(path) = write_ref {
        let json = format!(
            "{{\n  \"t\": {T_ERR:.1},\n  \"x0\": {},\n  \"method\": \"hunting dop853, rtol 1e-14, atol 1e-17, kinks located\",\n  \"cross_check\": \"hunting verner65, rtol 1e-14, atol 1e-17\",\n  \"v12\": {{\"speed\": 12.0, \"x\": {}, \"cross_check_x\": {}, \"bound\": {bound_fast:.3e}}},\n  \"v02\": {{\"speed\": 0.2, \"x\": {}, \"cross_check_x\": {}, \"bound\": {bound_slow:.3e}}},\n  \"targets\": {{\"v12_method\": \"{}\", \"v12_ms\": {:.3}, \"v12_error\": {:.3e}, \"v02_method\": \"auto\", \"v02_ms\": {:.3}, \"v02_error\": {:.3e}}}\n}}\n",
            fmt_state(&X0),
            fmt_state(&ref_fast),
            fmt_state(&chk_fast),
            fmt_state(&ref_slow),
            fmt_state(&chk_slow),
            fastest.label,
            fastest.time(),
            fastest.error,
            auto_slow.time(),
            auto_slow.error,
        );
        std::fs::write(&path, json).unwrap_or_else(|e| {
            eprintln!("cannot write {path}: {e}");
            std::process::exit(1)
        });
        eprintln!("wrote {path}");
    }
}

/// Prints the Markdown table of the runs and the failures.
fn print_table(rows: &[Row], failures: &[String], repeats: usize) {
    println!();
    println!(
        "| method | V (m/s) | T (s) | rtol | atol | CPU (ms, median of {repeats}; x{SHORT_FACTOR} if < {SHORT_MS} ms) | wall (ms, median) | accepted | rejected | RHS evals | Jacobians | error of x(100 s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        println!(
            "| hunting {} | {} | {} | {:.0e} | {:.0e} | {} | {:.2} | {} | {} | {} | {} | {:.2e} |",
            r.label,
            r.case.speed,
            r.case.duration,
            r.case.rtol,
            r.case.atol,
            r.cpu_median_ms
                .map_or("n/a".to_string(), |c| format!("{c:.2}")),
            r.median_ms,
            r.accepted,
            r.rejected,
            r.rhs,
            r.jacobians,
            r.error
        );
    }
    for f in failures {
        println!("\nFAILED: {f}");
    }
}
