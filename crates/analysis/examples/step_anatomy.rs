//! Step anatomy: where the sweep's integrator spends its steps on an attractor.
//!
//! Integrates the wheelset with DOP853 at the sweep's tolerances (rtol 1e-8, atol 1e-12,
//! flange kinks located) through a transient, then writes one CSV line per accepted step:
//! `t,h,x1,x2,x3,x4,p,q,rejected,redone,contact,h_lambda`. `p` and `q` are the creepages of
//! eq. (7) (what the creep law sees), `rejected` the attempts rejected before the step,
//! `redone` whether the step was redone to end on a flange kink, `contact` whether it was
//! taken in the flange (`|x1| > delta` at its start; a restart lies strictly past a kink), and `h_lambda` the largest `|h lambda|` over the
//! eigenvalues of the Jacobian at its end (DOP853 is stable for `|h lambda|` up to about 6 on
//! the negative real axis). A summary per phase (free, in contact) goes to stderr.
//!
//! ```text
//! cargo run --release -p hunting-analysis --example step_anatomy -- [SPEED] [TRANSIENT] [DURATION] > steps.csv
//! ```
//!
//! Defaults: 10.3 m/s (the chaotic band of figure 4), 1000 s, 4 s. docs/benchmarks.md ("Notes
//! for the integrator") reads such a log.

use std::error::Error;

use hunting_models::{Params, Wheelset};
use hunting_ode::method::Dop853;
use hunting_ode::{EventRecord, Integrator, NoEvents, Options, System};

/// Counters of one phase.
#[derive(Default)]
struct Phase {
    steps: u64,
    time: f64,
    rejected: u64,
    redone: u64,
}

impl Phase {
    fn add(&mut self, h: f64, rejected: u64, redone: u64) {
        self.steps += 1;
        self.time += h;
        self.rejected += rejected;
        self.redone += redone;
    }

    fn report(&self, name: &str) {
        let mean = if self.steps > 0 {
            self.time / self.steps as f64
        } else {
            0.0
        };
        eprintln!(
            "{name:>8}: {} steps over {:.3} s (mean h {:.2e} s), {} rejected attempts, {} redone on a kink",
            self.steps, self.time, mean, self.rejected, self.redone
        );
    }
}

/// Argument `n` (1: speed, 2: transient, 3: duration), `default` when absent; it must be a
/// finite number at least `min`.
fn arg(n: usize, name: &str, default: f64, min: f64) -> Result<f64, Box<dyn Error>> {
    let v = match std::env::args().nth(n) {
        None => default,
        Some(s) => s
            .parse()
            .map_err(|e| format!("{name} {s:?} is not a number: {e}"))?,
    };
    if v.is_finite() && v >= min {
        Ok(v)
    } else {
        Err(format!("{name} {v} must be finite and at least {min}").into())
    }
}

/// The largest `|lambda|` of the Jacobian at `x`.
fn spectral_radius(sys: &Wheelset, x: &[f64; 4]) -> f64 {
    let mut j = [[0.0; 4]; 4];
    sys.jacobian(0.0, x, &mut j);
    nalgebra::Matrix4::from_fn(|r, c| j[r][c])
        .complex_eigenvalues()
        .iter()
        .map(|e| e.norm())
        .fold(0.0, f64::max)
}

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("step_anatomy: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn Error>> {
    let speed = arg(1, "speed [m/s]", 10.3, 0.0)?;
    let transient = arg(2, "transient [s]", 1000.0, 0.0)?;
    let duration = arg(3, "duration [s]", 4.0, 0.0)?;
    let params = Params {
        v: speed,
        ..Params::default()
    };
    let delta = params.delta;
    let sys = Wheelset::new(params)?;
    let opts = Options {
        max_steps: 100_000_000,
        ..Options::with_tol(1e-8, 1e-12)
    };
    let mut it = Integrator::new(&sys, Dop853::<4>::new(), 0.0, [0.001, 0.0, 0.0, 0.0], opts)?;
    it.integrate_to(transient)?;
    let t_end = transient + duration;
    let (mut free, mut contact) = (Phase::default(), Phase::default());
    let mut last = it.stats();
    println!("t,h,x1,x2,x3,x4,p,q,rejected,redone,contact,h_lambda");
    while it.t() < t_end {
        let (t0, start) = (it.t(), it.x()[0]);
        it.step(t_end, &NoEvents, &mut |_: &EventRecord<4>| {})?;
        let (s, x) = (it.stats(), *it.x());
        let h = it.t() - t0;
        let (rejected, redone) = (s.rejected - last.rejected, s.redone - last.redone);
        let (p, q) = sys.creepages(&x);
        let in_flange = start.abs() > delta;
        let phase = if in_flange { &mut contact } else { &mut free };
        phase.add(h, rejected, redone);
        println!(
            "{t0},{h},{},{},{},{},{p},{q},{rejected},{redone},{},{}",
            x[0],
            x[1],
            x[2],
            x[3],
            u8::from(in_flange),
            h * spectral_radius(&sys, &x)
        );
        last = s;
    }
    free.report("free");
    contact.report("contact");
    Ok(())
}
