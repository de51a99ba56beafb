//! Peer benchmark for issue 3: the figure-4 brute-force sweep on the crate
//! `differential-equations` 0.7 with its event detection.
//!
//! The sweep of `hunting sweep --speed 10.0:10.7 --points 1400 --transient 1000 --record 300
//! --direction up` (Knudsen, Feldberg & True 1992, figure 4), written on the crate: for each
//! speed V, in increasing order, start from the state the previous speed ended on (follow
//! mode), integrate a 1000 s transient (`IVP::ode(..).t_eval([T])`), then record 300 maxima of
//! `x1` on the Poincare section `x2 = 0` crossed from `x2 > 0` to `x2 < 0`: an `Event` with
//! `g = x2`, `CrossingDirection::Negative` and `terminate_after(300)`, located by the crate's
//! Brent-Dekker search on its dense output (the crate's `crossing` solout finds the same
//! crossings but has no count to stop at). The next speed starts from the state at the last
//! maximum, as hunting's. The vector field is the library's `Wheelset` (eqs (1)-(14)).
//!
//! Single thread; the CPU time of each speed is read from `/proc/thread-self/schedstat`.
//! `--check` runs V = 10.4 and 10.65 from `x0 = (1e-3, 0, 0, 0)` instead (the default of
//! `hunting section`), for the equal-work check of the maxima against
//! `hunting section --speed V --points 300 --transient 1000 --rtol 1e-7 --parts max`.
//!
//! Run from the repository root:
//! `cargo run --release --manifest-path bench/peers/rust/Cargo.toml --bin sweep --
//!  [--speeds 1400] [--method dop853|rkv656e|dopri5] [--rtol 1e-7] [--atol 1e-12] [--check]
//!  [--out maxima.csv]`

use std::io::Write as _;
use std::time::Instant;

use differential_equations::interpolate::Interpolation;
use differential_equations::ode::OrdinaryNumericalMethod;
use differential_equations::prelude::{
    CrossingDirection, Event, EventConfig, ExplicitRungeKutta, IVP,
};
use wheelset_rust_peers::{Wheelset, cpu_ns, median};

/// The section `x2 = 0`, maxima of `x1` only, stopping at the `count`-th crossing.
struct Maxima {
    count: u32,
}

impl Event<f64, [f64; 4]> for Maxima {
    fn config(&self) -> EventConfig {
        EventConfig::new(CrossingDirection::Negative, Some(self.count))
    }

    fn event(&self, _t: f64, y: &[f64; 4]) -> f64 {
        y[1]
    }
}

/// Step and evaluation counts of one speed.
#[derive(Default, Clone, Copy)]
struct Counts {
    accepted: u64,
    rejected: u64,
    rhs: u64,
}

/// One speed: transient, then `record` maxima. Returns the maxima (full states) and the
/// counts; the next speed starts from the last maximum.
fn speed_run<S>(
    sys: &Wheelset,
    x: [f64; 4],
    transient: f64,
    record: u32,
    method: impl Fn() -> S,
) -> Result<(Vec<[f64; 4]>, Counts), String>
where
    S: OrdinaryNumericalMethod<f64, [f64; 4]> + Interpolation<f64, [f64; 4]>,
{
    let a = IVP::ode(sys, 0.0, transient, x)
        .t_eval([transient])
        .method(method())
        .solve()
        .map_err(|e| format!("transient: {e:?}"))?;
    let start = *a.y.last().ok_or("transient: no end state")?;
    let ev = Maxima { count: record };
    // 2000 s holds 300 returns of the hunting motion (period about 1.64 s) with room to spare.
    let b = IVP::ode(sys, 0.0, 2000.0, start)
        .t_eval(Vec::<f64>::new())
        .event(&ev)
        .method(method())
        .solve()
        .map_err(|e| format!("recording: {e:?}"))?;
    let counts = Counts {
        accepted: (a.steps.accepted + b.steps.accepted) as u64,
        rejected: (a.steps.rejected + b.steps.rejected) as u64,
        rhs: (a.evals.function + b.evals.function) as u64,
    };
    Ok((b.y, counts))
}

#[derive(Clone, Copy)]
enum Which {
    Dop853,
    Verner65,
    Dopri5,
}

/// What a sweep returns: per speed the maxima, the CPU time per speed (s), the counts, the
/// wall time (s) and the speeds redone with the fallback method.
type SweepOut = (Vec<(f64, Vec<[f64; 4]>)>, Vec<f64>, Counts, f64, Vec<f64>);

fn run<S, F>(
    speeds: &[f64],
    check: bool,
    transient: f64,
    record: u32,
    method: impl Fn() -> S + Copy,
    fallback: Option<impl Fn() -> F + Copy>,
) -> Result<SweepOut, String>
where
    S: OrdinaryNumericalMethod<f64, [f64; 4]> + Interpolation<f64, [f64; 4]>,
    F: OrdinaryNumericalMethod<f64, [f64; 4]> + Interpolation<f64, [f64; 4]>,
{
    let x0 = [1e-3, 0.0, 0.0, 0.0];
    let mut redone = Vec::new();
    let mut x = x0;
    let mut out = Vec::with_capacity(speeds.len());
    let mut cpu = Vec::with_capacity(speeds.len());
    let mut total = Counts::default();
    let wall = Instant::now();
    for &v in speeds {
        if check {
            x = x0;
        }
        let sys = Wheelset { v };
        let c0 = cpu_ns();
        let (maxima, c) = match (speed_run(&sys, x, transient, record, method), fallback) {
            (Ok(r), _) => r,
            // The crate's DOP853 and DOPRI5 stop with "stiffness detected" where the motion
            // has decayed to the trivial solution (below the Hopf speed); a user redoes such a
            // speed with another explicit method, here the crate's Verner 6(5).
            (Err(e), Some(fb)) => {
                eprintln!("V = {v}: {e}; redone with rkv656e");
                redone.push(v);
                speed_run(&sys, x, transient, record, fb).map_err(|e| format!("V = {v}: {e}"))?
            }
            (Err(e), None) => return Err(format!("V = {v}: {e}")),
        };
        if let (Some(a), Some(b)) = (c0, cpu_ns()) {
            cpu.push(b.saturating_sub(a) as f64 * 1e-9);
        }
        total.accepted += c.accepted;
        total.rejected += c.rejected;
        total.rhs += c.rhs;
        if let Some(last) = maxima.last() {
            x = *last;
        }
        out.push((v, maxima));
    }
    Ok((out, cpu, total, wall.elapsed().as_secs_f64(), redone))
}

fn main() {
    let mut n = 1400usize;
    let (mut start, mut end) = (10.0f64, 10.7f64);
    let mut transient = 1000.0f64;
    let mut record = 300u32;
    let (mut rtol, mut atol) = (1e-7f64, 1e-12f64);
    let mut which = Which::Dop853;
    let mut check = false;
    let mut out_path: Option<String> = None;
    let mut args = std::env::args().skip(1);
    let usage = "usage: [--speeds N] [--start A] [--end B] [--transient T] [--record K] \
                 [--rtol R] [--atol A] [--method dop853|rkv656e|dopri5] [--check] [--out CSV]";
    let fail = |m: &str| -> ! {
        eprintln!("{m}; {usage}");
        std::process::exit(2)
    };
    while let Some(a) = args.next() {
        let mut val = || {
            args.next()
                .unwrap_or_else(|| fail(&format!("{a} needs a value")))
        };
        match a.as_str() {
            "--speeds" => n = val().parse().unwrap_or_else(|_| fail("bad --speeds")),
            "--start" => start = val().parse().unwrap_or_else(|_| fail("bad --start")),
            "--end" => end = val().parse().unwrap_or_else(|_| fail("bad --end")),
            "--transient" => transient = val().parse().unwrap_or_else(|_| fail("bad --transient")),
            "--record" => record = val().parse().unwrap_or_else(|_| fail("bad --record")),
            "--rtol" => rtol = val().parse().unwrap_or_else(|_| fail("bad --rtol")),
            "--atol" => atol = val().parse().unwrap_or_else(|_| fail("bad --atol")),
            "--method" => {
                which = match val().as_str() {
                    "dop853" => Which::Dop853,
                    "rkv656e" => Which::Verner65,
                    "dopri5" => Which::Dopri5,
                    m => fail(&format!("unknown method {m}")),
                }
            }
            "--check" => check = true,
            "--out" => out_path = Some(val()),
            other => fail(&format!("unknown argument {other}")),
        }
    }
    if !check && (n < 2 || start >= end) {
        fail("need --speeds >= 2 and --start < --end");
    }
    let speeds: Vec<f64> = if check {
        vec![10.4, 10.65]
    } else {
        (0..n)
            .map(|i| {
                if i + 1 == n {
                    end
                } else {
                    start + (end - start) * (i as f64 / (n - 1) as f64)
                }
            })
            .collect()
    };
    let steps = 100_000_000;
    let verner = move || {
        ExplicitRungeKutta::rkv656e()
            .rtol(rtol)
            .atol(atol)
            .max_steps(steps)
    };
    let (name, res) = match which {
        Which::Dop853 => (
            "differential-equations 0.7 DOP853 + Event",
            run(
                &speeds,
                check,
                transient,
                record,
                || {
                    ExplicitRungeKutta::dop853()
                        .rtol(rtol)
                        .atol(atol)
                        .max_steps(steps)
                },
                Some(verner),
            ),
        ),
        Which::Verner65 => (
            "differential-equations 0.7 Verner 6(5) rkv656e + Event",
            run(
                &speeds,
                check,
                transient,
                record,
                || {
                    ExplicitRungeKutta::rkv656e()
                        .rtol(rtol)
                        .atol(atol)
                        .max_steps(steps)
                },
                Some(verner),
            ),
        ),
        Which::Dopri5 => (
            "differential-equations 0.7 DOPRI5 + Event",
            run(
                &speeds,
                check,
                transient,
                record,
                || {
                    ExplicitRungeKutta::dopri5()
                        .rtol(rtol)
                        .atol(atol)
                        .max_steps(steps)
                },
                Some(verner),
            ),
        ),
    };
    let (rows, mut cpu, counts, wall, redone) = res.unwrap_or_else(|e| {
        eprintln!("{name}: {e}");
        std::process::exit(1)
    });
    let total_cpu: f64 = cpu.iter().sum();
    let k = speeds.len() as f64;
    println!(
        "{{\"peer\": \"{name}\", \"speeds\": {}, \"rtol\": {rtol:e}, \"atol\": {atol:e}, \
         \"transient\": {transient}, \"record\": {record}, \"cpu_s\": {total_cpu:.3}, \
         \"wall_s\": {wall:.3}, \"cpu_per_speed_ms\": {:.2}, \"cpu_per_speed_median_ms\": {:.2}, \
         \"accepted\": {}, \"rejected\": {}, \"rhs\": {}, \"scaled_1400_cpu_s\": {:.2}, \"redone_with_rkv656e\": {}}}",
        speeds.len(),
        1e3 * total_cpu / k,
        1e3 * median(&mut cpu).unwrap_or(f64::NAN),
        counts.accepted,
        counts.rejected,
        counts.rhs,
        total_cpu / k * 1400.0,
        redone.len()
    );
    if let Some(p) = out_path {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap_or_else(|e| {
            eprintln!("cannot create {p}: {e}");
            std::process::exit(1)
        }));
        let _ = writeln!(f, "speed,return,x1");
        for (v, m) in &rows {
            for (i, x) in m.iter().enumerate() {
                let _ = writeln!(f, "{v:?},{i},{:?}", x[0]);
            }
        }
    }
}
