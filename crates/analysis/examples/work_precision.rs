//! Work-precision data (error against CPU time) of hunting's integrators on the wheelset of
//! Knudsen, Feldberg & True (1992), eqs (1)-(14), table 1, and the step-loop measurement of
//! case A. Driven by `bench/work_precision.sh`; every mode prints CSV on stdout.
//!
//! ```text
//! work_precision periodic [--repeats R]          # V = 12 m/s, 1000 s: error of x(100 s)
//! work_precision lyapunov --speed V [--repeats R] # error of the largest Lyapunov exponent
//! work_precision section --speed V [--repeats R]  # worst relative error of 300 maxima
//! work_precision case-a --method M --rtol R [--repeats R] [--profile]  # --profile: the run alone
//! work_precision rhs-only [--repeats R]          # the right-hand side alone, case A's states
//! ```
//!
//! Errors are against a reference computed here with DOP853 at rtol 1e-14 (periodic: x(100 s)
//! in the max norm, the error of a trajectory; it is a stable limit cycle, so the error stays
//! bounded) resp. rtol 1e-12 (chaotic and sweep statistics: a trajectory error would only
//! measure the divergence of neighbouring orbits). CPU times are of this thread
//! (`/proc/thread-self/schedstat`), the minimum of the repeats.
//!
//! Case A is V = 12 m/s, 1000 s, x0 = (1e-3, 0, 0, 0), rtol 1e-10, atol 1e-13, output only at
//! the end (`simulate` with one sample interval, the whole run); its error is x(100 s) from a
//! second, untimed run sampling every 100 s from the dense output (the same steps: the output
//! does not constrain them). `rhs-only` evaluates the right-hand side on 100000 states of that
//! trajectory (sampled every 10 ms) as often as case A's DOP853 run does, so that the time per
//! right-hand side of the whole run can be compared with the right-hand side alone: once
//! independent of each other (throughput) and once in a dependent chain (latency, as the
//! stages of a step wait for each other).

use std::hint::black_box;

use hunting_analysis::lyapunov::{LyapunovOptions, spectrum};
use hunting_analysis::section::{ContactRule, Extremum, ReturnOptions, poincare_section};
use hunting_analysis::timeseries::simulate;
use hunting_models::{Params, Wheelset};
use hunting_ode::{MethodKind, Options, System};

mod cpu_time;
use cpu_time::timed;

const X0: [f64; 4] = [1e-3, 0.0, 0.0, 0.0];
const T_ERR: f64 = 100.0;

fn wheelset(speed: f64) -> Wheelset {
    Wheelset::new(Params {
        v: speed,
        ..Params::default()
    })
    .expect("table-1 parameters with a positive speed are valid")
}

fn opts(rtol: f64) -> Options {
    Options {
        max_steps: 200_000_000,
        ..Options::with_tol(rtol, rtol * 1e-3)
    }
}

/// The tolerances of each method's line (the implicit method is slow at tight ones).
fn rtols(m: MethodKind) -> Vec<f64> {
    let (lo, hi) = match m {
        MethodKind::Stiff => (5, 10),
        _ => (5, 13),
    };
    (lo..=hi).map(|k| 10f64.powi(-k)).collect()
}

fn x_at(speed: f64, m: MethodKind, o: Options, every: f64, t: f64) -> ([f64; 4], u64, u64) {
    let ts = simulate(&wheelset(speed), X0, 1000.0, every, m, o).expect("integration");
    let k = ts.t.iter().position(|&s| s == t).expect("sample");
    (
        ts.x[k],
        ts.stats.rhs(),
        ts.stats.accepted + ts.stats.rejected,
    )
}

fn max_diff(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    (0..4).map(|i| (a[i] - b[i]).abs()).fold(0.0, f64::max)
}

fn periodic(repeats: usize) {
    let reference = x_at(12.0, MethodKind::Dop853, opts(1e-14), T_ERR, T_ERR).0;
    println!("method,rtol,cpu_ms,error,rhs,attempts");
    for m in MethodKind::ALL {
        for rtol in rtols(m) {
            let (ms, _, (x, rhs, att)) = timed(repeats, || x_at(12.0, m, opts(rtol), T_ERR, T_ERR));
            println!(
                "{m},{rtol:e},{ms:.4},{:.4e},{rhs},{att}",
                max_diff(&x, &reference)
            );
        }
    }
}

fn lyap(speed: f64, m: MethodKind, rtol: f64) -> (f64, f64, u64) {
    let lo = LyapunovOptions {
        transient: 200.0,
        align: 50.0,
        duration: 500.0,
        segments: 10,
        method: m,
        opts: opts(rtol),
        ..LyapunovOptions::default()
    };
    let s = spectrum::<_, 4, 20>(&wheelset(speed), X0, &lo).expect("Lyapunov spectrum");
    (s.exponents[0], s.stderr[0], s.stats.rhs())
}

fn lyapunov(speed: f64, repeats: usize) {
    let (reference, se, _) = lyap(speed, MethodKind::Dop853, 1e-12);
    println!("# V = {speed}: reference lambda1 = {reference:.6e} 1/s, standard error {se:.2e}");
    println!("method,rtol,cpu_ms,error,rhs,lambda1");
    for m in [MethodKind::Dop853, MethodKind::Verner65, MethodKind::Auto] {
        for rtol in rtols(m).into_iter().filter(|&r| r >= 1e-11) {
            let (ms, _, (l, _, rhs)) = timed(repeats, || lyap(speed, m, rtol));
            println!(
                "{m},{rtol:e},{ms:.4},{:.4e},{rhs},{l:.6e}",
                (l - reference).abs()
            );
        }
    }
}

fn maxima(speed: f64, m: MethodKind, rtol: f64) -> (Vec<f64>, u64) {
    let ro = ReturnOptions::paper(1000.0, 300);
    let rule = ContactRule::flanges();
    let s = poincare_section(&wheelset(speed), X0, m, opts(rtol), &ro, &rule).expect("section");
    let v = s.of(Extremum::Maximum).map(|r| r.x[0]).collect();
    (v, s.run.stats.rhs())
}

fn section(speed: f64, repeats: usize) {
    let (reference, _) = maxima(speed, MethodKind::Dop853, 1e-12);
    println!(
        "# V = {speed}: {} maxima of x1 after 1000 s, reference DOP853 rtol 1e-12",
        reference.len()
    );
    println!("method,rtol,cpu_ms,error,rhs");
    for m in MethodKind::ALL {
        for rtol in rtols(m).into_iter().filter(|&r| r >= 1e-11) {
            let (ms, _, (v, rhs)) = timed(repeats, || maxima(speed, m, rtol));
            let err = if v.len() == reference.len() {
                v.iter()
                    .zip(&reference)
                    .map(|(a, b)| ((a - b) / b).abs())
                    .fold(0.0, f64::max)
            } else {
                f64::INFINITY
            };
            println!("{m},{rtol:e},{ms:.4},{err:.4e},{rhs}");
        }
    }
}

fn case_a(m: MethodKind, rtol: f64, repeats: usize, profile: bool) {
    let o = Options {
        max_steps: 200_000_000,
        ..Options::with_tol(rtol, 1e-13)
    };
    let (ms, _, (_, rhs, att)) = timed(repeats, || x_at(12.0, m, o, 1000.0, 1000.0));
    if profile {
        // Only the run itself (for callgrind).
        println!("{m},{rtol:e},{ms:.4},{rhs},{att}");
        return;
    }
    let reference = x_at(12.0, MethodKind::Dop853, opts(1e-14), T_ERR, T_ERR).0;
    let (x, rhs100, _) = x_at(12.0, m, o, T_ERR, T_ERR);
    println!("method,rtol,cpu_ms,rhs,attempts,ns_per_rhs,error_x100,rhs_of_error_run");
    println!(
        "{m},{rtol:e},{ms:.4},{rhs},{att},{:.2},{:.3e},{rhs100}",
        ms * 1e6 / rhs as f64,
        max_diff(&x, &reference)
    );
}

fn rhs_only(repeats: usize) {
    let ws = wheelset(12.0);
    let o = Options::with_tol(1e-10, 1e-13);
    let ts = simulate(&ws, X0, 1000.0, 0.01, MethodKind::Dop853, o).expect("integration");
    let (_, evals, _) = x_at(12.0, MethodKind::Dop853, o, 1000.0, 1000.0);
    let states = &ts.x;
    let (ms, _, sum) = timed(repeats, || {
        let mut acc = 0.0;
        let mut dx = [0.0; 4];
        for k in 0..evals as usize {
            let x = black_box(&states[k % states.len()]);
            ws.rhs(0.0, x, &mut dx);
            acc += black_box(dx[1]);
        }
        acc
    });
    black_box(sum);
    // The same evaluations in a dependent chain, as the stages of a step are: each argument
    // waits for the previous result (a perturbation of 1e-300 of it, which leaves the state
    // unchanged but orders the evaluations).
    let (chain_ms, _, chain_sum) = timed(repeats, || {
        let mut dx = [0.0; 4];
        for k in 0..evals as usize {
            let mut x = states[k % states.len()];
            x[0] += 1e-300 * dx[1];
            ws.rhs(0.0, &x, &mut dx);
        }
        dx[1]
    });
    black_box(chain_sum);
    println!("evaluations,states,cpu_ms,ns_per_rhs,chain_cpu_ms,chain_ns_per_rhs");
    println!(
        "{evals},{},{ms:.4},{:.2},{chain_ms:.4},{:.2}",
        states.len(),
        ms * 1e6 / evals as f64,
        chain_ms * 1e6 / evals as f64
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let get = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let num = |name: &str, d: f64| get(name).map_or(d, |s| s.parse().expect("a number"));
    let repeats = num("--repeats", 3.0) as usize;
    let speed = num("--speed", 12.0);
    let method = get("--method").map_or(MethodKind::Dop853, |s| {
        MethodKind::parse(s).expect("a method name")
    });
    match args.first().map(String::as_str) {
        Some("periodic") => periodic(repeats),
        Some("lyapunov") => lyapunov(speed, repeats),
        Some("section") => section(speed, repeats),
        Some("case-a") => case_a(
            method,
            num("--rtol", 1e-10),
            repeats,
            args.iter().any(|a| a == "--profile"),
        ),
        Some("rhs-only") => rhs_only(repeats),
        _ => eprintln!("usage: work_precision periodic|lyapunov|section|case-a|rhs-only [options]"),
    }
}
