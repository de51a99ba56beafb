//! Criterion benchmark of the integration methods on the wheelset of Knudsen, Feldberg & True
//! (1992), eqs (1)-(14), table 1.
//!
//! - Group `wheelset_v12_1000s`: 1000 s at V = 12 m/s from x0 = (1e-3, 0, 0, 0), where the
//!   trajectory settles on the flange-contact oscillation (two flange contacts per period of
//!   about 1.6 s, four kinks of the vector field per period), rtol = 1e-10, atol = 1e-13, with
//!   every [`MethodKind`]. The absolute tolerance is 1e-3 rtol: the states are of order 1e-2
//!   (m, m/s, rad, rad/s), so near their zero crossings the relative part still dominates for
//!   all but a 1e-3 fraction of each component's range.
//! - Group `wheelset_v0.2_200s`: the automatic method on the stiff case V = 0.2 m/s (creep
//!   damping ~ 1/V), 200 s, rtol = 1e-8, atol = 1e-11.
//!
//! Each run is [`simulate`] sampled every 100 s from the dense output. A method that fails on a
//! case is reported on stderr and left out, not benchmarked. Sample counts are small so that
//! `cargo bench -p hunting-analysis --bench integrators` takes about a minute; the step counts,
//! accuracies and peer comparison are in `docs/benchmarks.md` (from the `bench_table` example).
#![allow(missing_docs)] // criterion's macros generate undocumented public functions

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, SamplingMode, criterion_group, criterion_main};
use hunting_analysis::timeseries::simulate;
use hunting_models::{Params, Wheelset};
use hunting_ode::{MethodKind, Options};

const X0: [f64; 4] = [1e-3, 0.0, 0.0, 0.0];

fn wheelset(speed: f64) -> Wheelset {
    Wheelset::new(Params {
        v: speed,
        ..Params::default()
    })
    .expect("table-1 parameters with a positive speed are valid")
}

fn options(rtol: f64, atol: f64) -> Options {
    Options {
        max_steps: 100_000_000,
        ..Options::with_tol(rtol, atol)
    }
}

fn bench_v12(c: &mut Criterion) {
    let sys = wheelset(12.0);
    let opts = options(1e-10, 1e-13);
    let mut g = c.benchmark_group("wheelset_v12_1000s");
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    for kind in MethodKind::ALL {
        match simulate(&sys, X0, 1000.0, 100.0, kind, opts) {
            Ok(ts) => eprintln!(
                "{kind}: {} accepted, {} rejected, {} RHS evaluations",
                ts.stats.accepted,
                ts.stats.rejected,
                ts.stats.rhs()
            ),
            Err(e) => {
                let cause = std::error::Error::source(&e).map(|s| s.to_string());
                eprintln!(
                    "{kind}: skipped, the run fails: {e}: {}",
                    cause.unwrap_or_default()
                );
                continue;
            }
        }
        g.bench_function(kind.name(), |b| {
            b.iter(|| simulate(&sys, black_box(X0), 1000.0, 100.0, kind, opts))
        });
    }
    g.finish();
}

fn bench_v02(c: &mut Criterion) {
    let sys = wheelset(0.2);
    let opts = options(1e-8, 1e-11);
    let mut g = c.benchmark_group("wheelset_v0.2_200s");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    g.bench_function("auto", |b| {
        b.iter(|| simulate(&sys, black_box(X0), 200.0, 100.0, MethodKind::Auto, opts))
    });
    g.finish();
}

criterion_group!(benches, bench_v12, bench_v02);
criterion_main!(benches);
