//! The Hopf speed of the bogie's trivial solution for each parameter set L, M, S
//! (`reference/bogie-model.md`; a reconstruction, see [`hunting_models::RECONSTRUCTION_NOTE`]),
//! through the generic analysis API ([`hunting_analysis::equilibrium::locate_hopf`] on
//! `System<14>`), in m/s and mph (1 mph = 0.44704 m/s exactly), against the published
//! 68.66 mph (Seydel; Kaas-Petersen 1986).
//!
//! For each set it first scans the spectral abscissa `max Re lambda(V)` of `J(0; V)` on
//! `V = 1, 2, ..., 120` m/s and lists every sign change (a re-stabilisation or a second
//! crossing would show there), then locates the first loss of stability by bisection to
//! 1e-9 m/s. The error of the located speed is the bisection bracket plus the eigenvalue
//! solver's backward error `N eps |J|_F` divided by the transversality `d Re lambda / dV`
//! (both printed). As a check of the shared creep code, the 1992 wheelset's Hopf speed is
//! computed by the same call (the paper: 10.050 m/s).
//!
//! Then the sources' two runs (Seydel): from `y1(0) = q1(0) = 0.1` (read as metres, the unit is
//! not stated; all other states 0) at 60 and 70 mph, 60 s with verner65, for each set: the
//! largest `|q1|` over the last 5 s (decay, or the amplitude of the attractor reached) and the
//! number of flange-surface crossings. The error estimate of the amplitude is its difference
//! between `rtol = 1e-9` and `rtol = 1e-11` (`atol = 1e-3 rtol`).
//!
//! Usage: `cargo run -p hunting-analysis --example bogie_hopf`

use hunting_analysis::AnalysisError;
use hunting_analysis::equilibrium::{
    HopfPoint, backward_error, jacobian, locate_hopf, spectral_abscissa,
};
use hunting_analysis::timeseries::simulate;
use hunting_models::{
    Bogie, BogieParams, BogieSet, MPH, Parametric, Params, RECONSTRUCTION_NOTE, Wheelset,
};
use hunting_ode::{MethodKind, Options};

/// The speeds of the scan, m/s.
const SCAN: std::ops::RangeInclusive<u32> = 1..=120;

/// Every sign change of `max Re lambda` on the scan, as `(V_before, V_after, stable_after)`.
fn sign_changes(bogie: &Bogie) -> Result<Vec<(f64, f64, bool)>, AnalysisError> {
    let mut model = bogie.clone();
    let mut changes = Vec::new();
    let mut previous: Option<(f64, bool)> = None;
    for v in SCAN.map(f64::from) {
        model.set("V", v)?;
        let stable = spectral_abscissa(&model, &[0.0; 14])? < 0.0;
        if let Some((v0, s0)) = previous
            && s0 != stable
        {
            changes.push((v0, v, stable));
        }
        previous = Some((v, stable));
    }
    Ok(changes)
}

fn report(set: BogieSet) -> Result<HopfPoint, AnalysisError> {
    let bogie = Bogie::from_set(set);
    println!("set {set}: {}", set.origin());
    let changes = sign_changes(&bogie)?;
    for (a, b, stable) in &changes {
        let what = if *stable { "regains" } else { "loses" };
        println!("  scan: the trivial solution {what} stability between {a} and {b} m/s");
    }
    let from = changes
        .first()
        .map_or(f64::from(*SCAN.start()), |&(a, _, _)| a);
    let hopf = locate_hopf(&bogie, &[0.0; 14], "V", from, f64::from(*SCAN.end()), 1e-9)?;
    let mut at = bogie.clone();
    at.set("V", hopf.value)?;
    let be = backward_error(&jacobian(&at, &[0.0; 14]));
    let solver_error = be / hopf.transversality.abs();
    println!(
        "  Hopf: V = {:.6} m/s = {:.4} mph (+- {:.1e} m/s bisection, +- {:.1e} m/s eigenvalue backward error {:.1e} / transversality {:.4e} 1/m)",
        hopf.value,
        hopf.value / MPH,
        hopf.bracket,
        solver_error,
        be,
        hopf.transversality
    );
    println!(
        "        omega = {:.6} rad/s, period = {:.6} s; published 68.66 mph = {:.4} m/s: {:+.2} %",
        hopf.omega,
        hopf.period,
        68.66 * MPH,
        100.0 * (hopf.value / (68.66 * MPH) - 1.0)
    );
    Ok(hopf)
}

/// The largest `|q1|` over the last 5 s of 60 s from `q1(0) = 0.1` m at `mph`, and the number
/// of surface crossings, at relative tolerance `rtol`.
fn source_run(set: BogieSet, mph: f64, rtol: f64) -> Result<(f64, usize), AnalysisError> {
    let bogie = Bogie::new(BogieParams {
        v: mph * MPH,
        ..set.params()
    })?;
    let mut y0 = [0.0; 14];
    y0[0] = 0.1;
    let opts = Options::with_tol(rtol, 1e-3 * rtol);
    let ts = simulate(&bogie, y0, 60.0, 0.01, MethodKind::Verner65, opts)?;
    let last = ts.x[ts.x.len() - 500..]
        .iter()
        .map(|y| y[0].abs())
        .fold(0.0, f64::max);
    Ok((last, ts.crossings.len()))
}

fn source_runs() -> Result<(), AnalysisError> {
    println!("the sources' runs: q1(0) = 0.1 m, 60 s, verner65; max |q1| over t in [55, 60] s");
    for set in BogieSet::ALL {
        for mph in [60.0, 70.0] {
            let (a, crossings) = source_run(set, mph, 1e-9)?;
            let (b, _) = source_run(set, mph, 1e-11)?;
            println!(
                "  set {set}, {mph} mph: {b:.4e} m (+- {:.1e}, rtol 1e-9 vs 1e-11), {crossings} flange-surface crossings",
                (a - b).abs()
            );
        }
    }
    Ok(())
}

fn main() -> Result<(), AnalysisError> {
    println!("Bogie Hopf speeds; {RECONSTRUCTION_NOTE}.");
    for set in BogieSet::ALL {
        report(set)?;
    }
    let wheelset = Wheelset::new(Params::default())?;
    let w = locate_hopf(&wheelset, &[0.0; 4], "V", 1.0, 20.0, 1e-9)?;
    println!(
        "check, the 1992 wheelset with the same creep code: V = {:.9} m/s (+- {:.1e}; `hunting hopf` gives the same)",
        w.value, w.bracket
    );
    source_runs()
}
