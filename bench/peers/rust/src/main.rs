//! Peer benchmark: the wheelset of Knudsen, Feldberg & True (1992) with the Rust crates
//! `differential-equations` (DOP853, DOPRI5, Verner 6(5) `rkv656e`) and `ode_solvers`
//! (DOP853, DOPRI5).
//!
//! The vector field is the library's `Wheelset` (`src/lib.rs`), written from the paper, eqs
//! (1)-(14) and table 1 (see `bench/peers/python/wheelset_peers.py` for the formulas).
//!
//! Runs the same problem as `hunting-analysis`'s `bench_table` example: V = 12 m/s, 1000 s,
//! x0 = (1e-3, 0, 0, 0), rtol 1e-10, atol 1e-13, the solution sampled at t = 100 s and 1000 s
//! from each crate's dense output, and reports the median CPU and wall times of `--repeats` runs, the
//! accepted and rejected steps and RHS evaluations the crates count, and the max-norm error of
//! x(100 s) against `bench/peers/reference.json`. A peer whose error is above hunting's (the
//! `targets` in that file) is rerun with rtol and atol divided by 10^(1/2) per try until it
//! reaches that accuracy.
//!
//! Run from the repository root:
//! `cargo run --release --manifest-path bench/peers/rust/Cargo.toml -- [--repeats 5] [--ref PATH]`

use std::time::Instant;

use differential_equations::prelude::{ExplicitRungeKutta, IVP};
use ode_solvers::OutputType;
use wheelset_rust_peers::{State, Wheelset, cpu_ns, median};

const X0: [f64; 4] = [1e-3, 0.0, 0.0, 0.0];
const T_ERR: f64 = 100.0;

/// A benchmark case.
#[derive(Clone, Copy)]
struct Case {
    speed: f64,
    duration: f64,
    rtol: f64,
    atol: f64,
}

const FAST: Case = Case {
    speed: 12.0,
    duration: 1000.0,
    rtol: 1e-10,
    atol: 1e-13,
};

/// What one run returns: x(100 s), accepted, rejected, RHS evaluations.
type Outcome = Result<([f64; 4], u64, u64, u64), String>;

#[derive(Clone, Copy)]
enum Peer {
    DeDop853,
    DeDopri5,
    DeVerner65,
    OsDop853,
    OsDopri5,
}

impl Peer {
    const ALL: [Peer; 5] = [
        Peer::DeDop853,
        Peer::DeDopri5,
        Peer::DeVerner65,
        Peer::OsDop853,
        Peer::OsDopri5,
    ];

    fn name(self) -> &'static str {
        match self {
            Peer::DeDop853 => "differential-equations 0.7 DOP853",
            Peer::DeDopri5 => "differential-equations 0.7 DOPRI5",
            Peer::DeVerner65 => "differential-equations 0.7 Verner 6(5) rkv656e",
            Peer::OsDop853 => "ode_solvers 0.6 Dop853",
            Peer::OsDopri5 => "ode_solvers 0.6 Dopri5",
        }
    }

    /// Short name for the work-precision CSV.
    fn key(self) -> &'static str {
        match self {
            Peer::DeDop853 => "de-dop853",
            Peer::DeDopri5 => "de-dopri5",
            Peer::DeVerner65 => "de-rkv656e",
            Peer::OsDop853 => "os-dop853",
            Peer::OsDopri5 => "os-dopri5",
        }
    }

    fn run(self, case: Case, rtol: f64, atol: f64) -> Outcome {
        let sys = Wheelset { v: case.speed };
        match self {
            Peer::DeDop853 => de_run(
                &sys,
                case,
                ExplicitRungeKutta::dop853()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(100_000_000),
            ),
            Peer::DeDopri5 => de_run(
                &sys,
                case,
                ExplicitRungeKutta::dopri5()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(100_000_000),
            ),
            Peer::DeVerner65 => de_run(
                &sys,
                case,
                ExplicitRungeKutta::rkv656e()
                    .rtol(rtol)
                    .atol(atol)
                    .max_steps(100_000_000),
            ),
            Peer::OsDop853 => {
                let mut s = ode_solvers::Dop853::from_param(
                    sys,
                    0.0,
                    case.duration,
                    T_ERR,
                    State::from(X0),
                    rtol,
                    atol,
                    0.9,
                    0.0,
                    0.333,
                    6.0,
                    case.duration,
                    0.0,
                    u32::MAX,
                    1000,
                    OutputType::Dense,
                );
                let st = s.integrate().map_err(|e| format!("{e:?}"))?;
                os_result(s.x_out(), s.y_out(), st)
            }
            Peer::OsDopri5 => {
                let mut s = ode_solvers::Dopri5::from_param(
                    sys,
                    0.0,
                    case.duration,
                    T_ERR,
                    State::from(X0),
                    rtol,
                    atol,
                    0.9,
                    0.04,
                    0.2,
                    10.0,
                    case.duration,
                    0.0,
                    u32::MAX,
                    1000,
                    OutputType::Dense,
                );
                let st = s.integrate().map_err(|e| format!("{e:?}"))?;
                os_result(s.x_out(), s.y_out(), st)
            }
        }
    }
}

fn de_run<S>(sys: &Wheelset, case: Case, method: S) -> Outcome
where
    S: differential_equations::ode::OrdinaryNumericalMethod<f64, [f64; 4]>
        + differential_equations::interpolate::Interpolation<f64, [f64; 4]>,
{
    let sol = IVP::ode(sys, 0.0, case.duration, X0)
        .t_eval([T_ERR, case.duration])
        .method(method)
        .solve()
        .map_err(|e| format!("{e:?}"))?;
    let k = sol
        .t
        .iter()
        .position(|&t| (t - T_ERR).abs() < 1e-9)
        .ok_or("no output at t = 100 s")?;
    Ok((
        sol.y[k],
        sol.steps.accepted as u64,
        sol.steps.rejected as u64,
        sol.evals.function as u64,
    ))
}

fn os_result(t: &[f64], y: &[State], st: ode_solvers::dop_shared::Stats) -> Outcome {
    let k = t
        .iter()
        .position(|&t| (t - T_ERR).abs() < 1e-9)
        .ok_or("no output at t = 100 s")?;
    let x = [y[k][0], y[k][1], y[k][2], y[k][3]];
    Ok((
        x,
        st.accepted_steps as u64,
        st.rejected_steps as u64,
        st.num_eval as u64,
    ))
}

fn max_err(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

struct Row {
    name: String,
    rtol: f64,
    atol: f64,
    median_ms: f64,
    cpu_median_ms: Option<f64>,
    accepted: u64,
    rejected: u64,
    rhs: u64,
    error: f64,
}

fn measure(
    peer: Peer,
    case: Case,
    rtol: f64,
    atol: f64,
    repeats: usize,
    xref: &[f64; 4],
) -> Result<Row, String> {
    let mut times = Vec::new();
    let mut cpu_times = Vec::new();
    let mut last = None;
    let mut n = repeats;
    let mut i = 0;
    while i < n {
        i += 1;
        let cpu0 = cpu_ns();
        let t0 = Instant::now();
        let out = peer.run(case, rtol, atol)?;
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        if i == 1 && times[0] < 10.0 {
            // Short runs (< 10 ms) are repeated 20 times as often, as in bench_table.
            n = repeats * 20;
        }
        if let (Some(a), Some(b)) = (cpu0, cpu_ns()) {
            cpu_times.push(b.saturating_sub(a) as f64 * 1e-6);
        }
        last = Some(out);
    }
    let (x, accepted, rejected, rhs) = last.ok_or("no repeat")?;
    Ok(Row {
        name: peer.name().to_string(),
        rtol,
        atol,
        median_ms: median(&mut times).unwrap_or(f64::NAN),
        cpu_median_ms: median(&mut cpu_times),
        accepted,
        rejected,
        rhs,
        error: max_err(&x, xref),
    })
}

fn state(v: &serde_json::Value) -> Option<[f64; 4]> {
    let a = v.as_array()?;
    if a.len() != 4 {
        return None;
    }
    let mut x = [0.0; 4];
    for (xi, vi) in x.iter_mut().zip(a) {
        *xi = vi.as_f64()?;
    }
    Some(x)
}

/// Work-precision lines (CSV on stdout): every peer at rtol 1e-5 .. 1e-14 (atol = 1e-3 rtol),
/// the minimum CPU time of `repeats` runs and the max-norm error of x(100 s).
fn work_precision(repeats: usize, xref: &[f64; 4]) {
    println!("method,rtol,cpu_ms,error,rhs,attempts");
    for peer in Peer::ALL {
        for k in 5..=14 {
            let rtol = 10f64.powi(-k);
            let mut best = f64::INFINITY;
            let mut last = None;
            for _ in 0..repeats {
                let a = cpu_ns();
                let out = peer.run(FAST, rtol, rtol * 1e-3);
                if let (Some(a), Some(b)) = (a, cpu_ns()) {
                    best = best.min(b.saturating_sub(a) as f64 * 1e-6);
                }
                last = Some(out);
            }
            match last {
                Some(Ok((x, acc, rej, rhs))) => println!(
                    "{},{rtol:e},{best:.4},{:.4e},{rhs},{}",
                    peer.key(),
                    max_err(&x, xref),
                    acc + rej
                ),
                Some(Err(e)) => eprintln!("{} at rtol {rtol:e} failed: {e}", peer.name()),
                None => {}
            }
        }
    }
}

/// Case A (issue 25): the crate's DOP853 alone at `rtol`, `atol`: the minimum CPU time of
/// `repeats` runs, the RHS count and the error of x(100 s), as one CSV line.
fn case_a(repeats: usize, rtol: f64, atol: f64, xref: &[f64; 4]) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeats {
        let a = cpu_ns();
        let out = Peer::DeDop853.run(FAST, rtol, atol);
        if let (Some(a), Some(b)) = (a, cpu_ns()) {
            best = best.min(b.saturating_sub(a) as f64 * 1e-6);
        }
        last = Some(out);
    }
    match last {
        Some(Ok((x, _, _, rhs))) => println!(
            "de-dop853,{rtol:e},{atol:e},{best:.4},{rhs},{:.2},{:.3e}",
            best * 1e6 / rhs as f64,
            max_err(&x, xref)
        ),
        Some(Err(e)) => eprintln!("DOP853 at rtol {rtol:e} failed: {e}"),
        None => {}
    }
}

fn main() {
    let mut repeats = 5usize;
    let mut wp = false;
    let mut case: Option<(f64, f64)> = None;
    let mut ref_path = "bench/peers/reference.json".to_string();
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
            "--ref" => {
                ref_path = args.next().unwrap_or_else(|| {
                    eprintln!("--ref needs a path");
                    std::process::exit(2)
                })
            }
            "--wp" => wp = true,
            "--case-a" => {
                let mut num = || args.next().and_then(|v| v.parse().ok());
                case = num().zip(num());
            }
            other => {
                eprintln!(
                    "unknown argument {other}; usage: [--repeats N] [--ref PATH] [--wp] [--case-a RTOL ATOL]"
                );
                std::process::exit(2)
            }
        }
    }
    let text = std::fs::read_to_string(&ref_path).unwrap_or_else(|e| {
        eprintln!("cannot read {ref_path}: {e} (run from the repository root or pass --ref)");
        std::process::exit(1)
    });
    let json: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| {
        eprintln!("{ref_path}: {e}");
        std::process::exit(1)
    });
    let (Some(xref), Some(target)) = (
        state(&json["v12"]["x"]),
        json["targets"]["v12_error"].as_f64(),
    ) else {
        eprintln!("{ref_path}: missing v12.x or targets.v12_error");
        std::process::exit(1)
    };
    if wp {
        work_precision(repeats, &xref);
        return;
    }
    if let Some((rtol, atol)) = case {
        case_a(repeats, rtol, atol, &xref);
        return;
    }

    let mut rows = Vec::new();
    for peer in Peer::ALL {
        match measure(peer, FAST, FAST.rtol, FAST.atol, repeats, &xref) {
            Ok(r) => {
                eprintln!(
                    "{}: {:.1} ms wall, error {:.2e}",
                    r.name, r.median_ms, r.error
                );
                let err = r.error;
                rows.push(r);
                if err > target {
                    // Equal-accuracy rerun: tighten until x(100 s) is as accurate as hunting's.
                    let (mut rtol, mut atol) = (FAST.rtol, FAST.atol);
                    for _ in 0..8 {
                        rtol /= 10f64.sqrt();
                        atol /= 10f64.sqrt();
                        match peer.run(FAST, rtol, atol) {
                            Ok((x, ..)) => {
                                let e = max_err(&x, &xref);
                                eprintln!("  rtol {rtol:.2e} atol {atol:.2e} -> error {e:.2e}");
                                if e <= target {
                                    if let Ok(mut m) =
                                        measure(peer, FAST, rtol, atol, repeats, &xref)
                                    {
                                        m.name.push_str(" (matched accuracy)");
                                        rows.push(m);
                                    }
                                    break;
                                }
                            }
                            Err(e) => {
                                eprintln!("  rtol {rtol:.2e} failed: {e}");
                                break;
                            }
                        }
                    }
                }
            }
            Err(e) => eprintln!("{} failed: {e}", peer.name()),
        }
    }
    println!("target (hunting's error of x(100 s) at V = 12): {target:.2e}");
    println!(
        "| peer | V (m/s) | T (s) | rtol | atol | CPU (ms, median of {repeats}) | wall (ms, median) | accepted | rejected | RHS evals | error of x(100 s) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        println!(
            "| {} | {} | {} | {:.2e} | {:.2e} | {} | {:.2} | {} | {} | {} | {:.2e} |",
            r.name,
            FAST.speed,
            FAST.duration,
            r.rtol,
            r.atol,
            r.cpu_median_ms
                .map_or("n/a".to_string(), |c| format!("{c:.2}")),
            r.median_ms,
            r.accepted,
            r.rejected,
            r.rhs,
            r.error
        );
    }
}
