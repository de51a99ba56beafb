//! `hunting critical`: the critical speeds of one parameter set: the linear critical speed
//! `V_L` (Hopf point), its criticality, the nonlinear critical speed `V_NL` (the lowest speed
//! of a hunting attractor, from the periodic branch followed across every fold) with the
//! orbit there, the bistable range `[V_NL, V_L]`, and the cross-checks (attractor searches
//! from large disturbances just above and below `V_NL`, the ramping method at two rates).
//! With `--vary NAME=LO:HI`: the two-parameter curves instead ([`curve`]).
//! See `hunting_analysis::critical` and docs/critical.md.

mod codim;
mod curve;

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Result, bail};
use hunting_analysis::critical::check::{attractor_check, disturbances};
use hunting_analysis::critical::ramp::ramp_check;
use hunting_analysis::critical::{
    AttractorCheck, CheckConfig, CriticalConfig, CriticalSpeeds, RampCheck, RampConfig,
    critical_speeds,
};
use hunting_analysis::periodic::matrix_of;
use hunting_models::Symmetry;
use hunting_report::write::{Provenance, json_pretty, provenance_sidecar};
use serde::Serialize;
use serde_json::json;

use super::Ctx;
use crate::model::{Laws, Loaded, ModelSpec, with_model};
use crate::model_args::ModelArgs;
use crate::options::{positive, relative_tolerance};
use crate::progress::{Busy, NOTHING_WRITTEN};

/// Arguments of `hunting critical`.
#[derive(Debug, clap::Args)]
pub struct Args {
    #[command(flatten)]
    model: ModelArgs,
    /// Lower end of the Hopf search [m/s].
    #[arg(long, default_value_t = 1.0, value_parser = positive)]
    from: f64,
    /// Upper end of the Hopf search [m/s].
    #[arg(long, default_value_t = 200.0, value_parser = positive)]
    to: f64,
    /// Lowest speed the branch is followed to [m/s] (default: V_L / 10).
    #[arg(long, value_parser = positive)]
    floor: Option<f64>,
    /// Highest speed the branch is followed to [m/s] (default: V_L + max(1, V_L / 10)).
    #[arg(long, value_parser = positive)]
    ceiling: Option<f64>,
    /// Largest speed step between branch points [m/s].
    #[arg(long, default_value_t = 0.25, value_parser = positive)]
    max_step: f64,
    /// Relative tolerance of the shooting's integration.
    #[arg(long, default_value_t = 1e-11, value_parser = relative_tolerance)]
    rtol: f64,
    /// Skip the tolerance study (the branch recomputed at tolerances / 10).
    #[arg(long)]
    no_convergence: bool,
    /// Skip the attractor searches from large disturbances.
    #[arg(long)]
    no_search: bool,
    /// Distance of the two search speeds from V_NL [m/s].
    #[arg(long, default_value_t = 0.02, value_parser = positive)]
    search_offset: f64,
    /// Duration of each attractor search [s].
    #[arg(long, default_value_t = 1000.0, value_parser = positive)]
    search_duration: f64,
    /// Skip the ramping method.
    #[arg(long)]
    no_ramp: bool,
    /// The two ramp rates [m/s per s], comma separated.
    #[arg(long, default_value = "0.01,0.0025", value_delimiter = ',', value_parser = positive)]
    rates: Vec<f64>,
    /// Worker threads (default: all cores); the result does not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Write the whole result (with the branch) as JSON, with a provenance sidecar.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Two-parameter mode: continue the Hopf curve V_L(NAME) over LO..HI (any model
    /// parameter, e.g. k2=0:1e6) and compute V_NL at --samples values.
    #[arg(long, value_name = "NAME=LO:HI", value_parser = curve::parse_vary)]
    vary: Option<curve::Vary>,
    /// With --vary: parameter values where the Hopf curve is evaluated exactly (comma
    /// separated).
    #[arg(long, value_delimiter = ',')]
    at: Vec<f64>,
    /// With --vary: number of evenly spaced values at which V_NL is computed (0: none).
    #[arg(long, default_value_t = 11)]
    samples: usize,
    /// With --vary: folder for hopf_curve.csv and nonlinear.csv.
    #[arg(long, value_name = "DIR")]
    csv: Option<PathBuf>,
    /// With --vary: the figure (.png or .svg): V_L and V_NL against the parameter.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    axes: crate::options::PlotAxes,
}

/// The whole output.
#[derive(Debug, Serialize)]
struct Output {
    #[serde(flatten)]
    speeds: CriticalSpeeds,
    search: Option<AttractorCheck>,
    ramp: Option<RampCheck>,
    wall_s: f64,
}

/// Runs the command, its summary to `ctx.out`.
pub fn run(a: Args, ctx: &mut Ctx) -> Result<()> {
    if let Some(dir) = &a.csv {
        // The folder of the curves' CSVs, where a plot may go too: made before the checks.
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", dir.display()))?;
    }
    crate::options::check_outputs(a.out.as_deref(), a.plot.as_deref())?;
    if a.from >= a.to {
        bail!("--from {} must be below --to {}", a.from, a.to);
    }
    if a.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    if a.rates.len() != 2 || a.rates[0] == a.rates[1] {
        bail!("--rates needs two distinct rates, e.g. 0.01,0.0025");
    }
    let threads = crate::options::threads(a.threads, ctx);
    hunting_analysis::sweep::on_threads(threads, || run_inner(a, ctx))?.0
}

fn config(a: &Args) -> CriticalConfig {
    let mut c = CriticalConfig {
        search: (a.from, a.to),
        floor: a.floor,
        ceiling: a.ceiling,
        convergence: !a.no_convergence,
        ..CriticalConfig::default()
    };
    c.diagram.integration.rtol = a.rtol;
    c.diagram.continuation.dp_max = a.max_step;
    c
}

fn run_inner(a: Args, ctx: &mut Ctx) -> Result<()> {
    with_model!(a.model, at None, critical_of(a, ctx))
}

/// The critical speeds of the model `m` (or, with `--vary`, their curves in a parameter).
fn critical_of<M: ModelSpec<N>, L: Laws, const N: usize, const D: usize>(
    m: Loaded<M, L, N>,
    a: Args,
    ctx: &mut Ctx,
) -> Result<()> {
    let model = &m.model;
    m.print_banner(&mut ctx.out)?;
    if let Some(vary) = &a.vary {
        let mut config = config(&a);
        config.convergence = false;
        let _busy = Busy::new("critical speeds along the parameter", NOTHING_WRITTEN);
        return curve::run::<M, L, N, D>(
            &m,
            curve::Request {
                vary,
                at: &a.at,
                samples: a.samples,
                config,
                csv: a.csv.as_ref(),
                out: a.out.as_ref(),
                plot: a.plot.as_ref(),
                axes: &a.axes,
            },
            ctx,
        );
    }
    if a.csv.is_some() || a.plot.is_some() || !a.at.is_empty() {
        bail!("--csv, --plot and --at belong to the two-parameter mode: add --vary NAME=LO:HI");
    }
    let s = matrix_of(|x: &[f64; N]| model.symmetry(x));
    let t0 = Instant::now();
    let c = config(&a);
    let busy = Busy::new("critical speeds and their cross-checks", NOTHING_WRITTEN);
    let speeds = critical_speeds::<_, N, D>(model, Some(s), &c)?;
    let flange_states = M::flange_states(&m.params);
    let mut search = None;
    let mut ramp = None;
    if let Some(v) = &speeds.nonlinear {
        if !a.no_search {
            let cc = CheckConfig {
                offset: a.search_offset,
                duration: a.search_duration,
                ..CheckConfig::default()
            };
            let d = disturbances(&v.x0, &flange_states);
            search = Some(attractor_check(model, "V", v.speed, d, 0, &cc)?);
        }
        if !a.no_ramp {
            // At rest against the flange: the first of the flange states.
            let x_init = flange_states
                .first()
                .map_or_else(|| vec![0.0; N], |(_, x)| x.to_vec());
            let mut rc = RampConfig::new(speeds.hopf.value, v.speed, speeds.floor, x_init);
            rc.rates = a.rates.clone();
            ramp = Some(ramp_check(model, "V", 0, &rc)?);
        }
    }
    drop(busy);
    let res = Output {
        speeds,
        search,
        ramp,
        wall_s: t0.elapsed().as_secs_f64(),
    };
    if let Some(path) = &a.out {
        let mut prov = Provenance::new(super::command_line());
        prov.parameters = m.parameters_json()?;
        prov.method = "V_L: bisection on the spectral abscissa of J(0; V); V_NL: the periodic branch from the Hopf point by pseudo-arclength continuation of the symmetric shooting equations (Floquet multipliers in periodic Schur form), lowest stable speed; cross-checks: attractor searches, ramping".into();
        prov.tolerances = json!({
            "integration_rtol": c.diagram.integration.rtol,
            "newton_residual": c.diagram.continuation.residual_tol,
            "locate_speed": c.diagram.continuation.locate_tol,
            "hopf_bisection": c.hopf_tol,
        });
        json_pretty(path, &res)?;
        provenance_sidecar(path, &prov)?;
    }
    if ctx.json_mode {
        return ctx.json(&res);
    }
    print_text(&mut *ctx.out, &res, M::STATE_NAMES[M::SECTION.measure])
}

fn print_text(out: &mut dyn Write, o: &Output, measure: &str) -> Result<()> {
    let s = &o.speeds;
    let h = &s.hopf;
    writeln!(
        out,
        "V_L  = {:.9} m/s (+- {:.1e}): Hopf point of x = 0, {}, period {:.6} s",
        h.value,
        h.bracket,
        serde_json::to_value(s.criticality)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        h.period
    )?;
    writeln!(
        out,
        "branch from the Hopf point followed in [{:.4}, {:.4}] m/s: {} points, lowest speed {:.6} m/s, {}",
        s.floor,
        s.ceiling,
        s.branch.len(),
        s.lowest_speed,
        s.stop
    )?;
    for sp in &s.special {
        writeln!(
            out,
            "  {:<18} V = {:.9} m/s  period {:.6} s  max {measure} {:.5} mm",
            sp.kind.name(),
            sp.value,
            sp.period,
            1e3 * sp.max
        )?;
    }
    match &s.nonlinear {
        Some(v) => {
            writeln!(
                out,
                "V_NL = {:.9} m/s (+- {:.1e}, {:?}, {:?}): {}",
                v.speed, v.error, v.bound, v.method, v.detail
            )?;
            writeln!(
                out,
                "       orbit there: max {measure} = {:.5} mm, period {:.6} s",
                1e3 * v.amplitude,
                v.period
            )?;
            if let Some(c) = &s.convergence {
                writeln!(
                    out,
                    "       at tolerances / 10: {:.9} m/s (change {:+.1e})",
                    c.speed, c.change
                )?;
            }
        }
        None => writeln!(out, "V_NL: not found on the branch")?,
    }
    match s.bistable {
        Some((lo, hi)) => writeln!(
            out,
            "bistable range [{lo:.6}, {hi:.6}] m/s (width {:.6} m/s): x = 0 and a hunting attractor are both stable",
            hi - lo
        )?,
        None => writeln!(out, "bistable range: none (V_NL = V_L)")?,
    }
    for n in &s.notes {
        writeln!(out, "note: {n}")?;
    }
    if let Some(c) = &o.search {
        print_search(out, c, measure)?;
    }
    if let Some(r) = &o.ramp {
        print_ramp(out, r, s.nonlinear.as_ref().map_or(f64::NAN, |v| v.speed))?;
    }
    writeln!(out, "wall time {:.1} s", o.wall_s)?;
    Ok(())
}

fn print_search(out: &mut dyn Write, c: &AttractorCheck, measure: &str) -> Result<()> {
    writeln!(
        out,
        "attractor searches, {} s from {} disturbances (hunting: max {measure} >= {:.1e} m over the last {} s):",
        c.config.duration,
        c.disturbances.len(),
        c.config.threshold,
        c.config.record
    )?;
    for (k, d) in c.disturbances.iter().enumerate() {
        let amp = |v: f64| {
            c.runs
                .iter()
                .find(|r| r.speed == v && r.disturbance == k)
                .map_or("-".to_string(), |r| {
                    format!(
                        "{:.4} mm{}",
                        1e3 * r.amplitude,
                        if r.decaying { " decaying" } else { "" }
                    )
                })
        };
        writeln!(
            out,
            "  {:<44} x0 = {:?}: at {:.4} max {measure} {}, at {:.4} max {measure} {}",
            d.label,
            d.x0.iter().map(|v| format!("{v:.3e}")).collect::<Vec<_>>(),
            c.above,
            amp(c.above),
            c.below,
            amp(c.below)
        )?;
    }
    writeln!(
        out,
        "  hunting above: {}, below: {} -> {}",
        c.hunting_above,
        c.hunting_below,
        if c.confirms {
            "V_NL confirmed"
        } else {
            "V_NL NOT confirmed"
        }
    )?;
    Ok(())
}

fn print_ramp(out: &mut dyn Write, r: &RampCheck, v_nl: f64) -> Result<()> {
    writeln!(
        out,
        "ramping from {:.4} to {:.4} m/s (oscillation dead when its maxima stay below {} of the start amplitude):",
        r.config.start, r.config.end, r.config.fraction
    )?;
    for run in &r.runs {
        match run.speed {
            Some(v) => writeln!(
                out,
                "  rate {:.4} m/s^2: dies at {v:.6} m/s (V_NL - V_r = {:+.6} m/s)",
                run.rate,
                v_nl - v
            )?,
            None => writeln!(
                out,
                "  rate {:.4} m/s^2: still hunting at the end",
                run.rate
            )?,
        }
    }
    for (law, v0) in [
        ("bias ~ rate", r.extrapolated_linear),
        ("bias ~ rate^(2/3)", r.extrapolated_two_thirds),
    ] {
        if let Some(v0) = v0 {
            writeln!(
                out,
                "  extrapolated to rate 0 ({law}): {v0:.6} m/s (V_NL - V_0 = {:+.6} m/s)",
                v_nl - v0
            )?;
        }
    }
    Ok(())
}
