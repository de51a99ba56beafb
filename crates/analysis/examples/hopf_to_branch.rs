//! The library used the way a user would: the wheelset's parameters (table 1 of Knudsen,
//! Feldberg & True 1992) -> the Hopf point of the trivial solution (§5) -> the branch of
//! periodic orbits born there, stepped point by point with an observer -> a printed table.
//!
//! `cargo run -p hunting-analysis --example hopf_to_branch`
//!
//! The Hopf point is located by bisection of the spectral abscissa to 1e-8 m/s; every orbit of
//! the branch is converged to a scaled residual of 1e-10 (continuation settings) with the
//! shooting integration at rtol 1e-11, and its stability is that of its Floquet multipliers.

use hunting_analysis::AnalysisError;
use hunting_analysis::bifurcation::hopf_start;
use hunting_analysis::continuation::{Settings, Step, Verdict};
use hunting_analysis::equilibrium::locate_hopf;
use hunting_analysis::periodic::{Integration, matrix_of};
use hunting_models::{Params, Symmetry, Wheelset};

fn main() -> Result<(), AnalysisError> {
    let wheelset = Wheelset::new(Params::default())?;
    let equilibrium = [0.0; 4];
    let hopf = locate_hopf(&wheelset, &equilibrium, "V", 5.0, 20.0, 1e-8)?;
    println!(
        "Hopf point V = {:.6} m/s (bracket {:.1e}), omega = {:.4} rad/s, period {:.4} s",
        hopf.value, hopf.bracket, hopf.omega, hopf.period
    );
    // The symmetric formulation: orbits with x(t + T/2) = S x(t), S the wheelset's mirror.
    let symmetry = matrix_of(|x: &[f64; 4]| wheelset.symmetry(x));
    let settings = Settings {
        p_max: hopf.value + 0.5,
        max_points: 40,
        ds: 0.02,
        ..Settings::default()
    };
    let (mut start, supercritical) = hopf_start::<_, 4, 20>(
        &wheelset,
        &equilibrium,
        &hopf,
        1e-4,
        0,
        1,
        Some(symmetry),
        Integration::default(),
        settings,
    )?;
    println!(
        "first orbit at V = {:.6} m/s; the Hopf bifurcation is {}",
        start.first.p,
        if supercritical {
            "supercritical"
        } else {
            "subcritical"
        }
    );
    // Step the branch with an observer that counts the retried steps.
    let mut retries = 0;
    let branch = start.engine.trace(
        start.first.clone(),
        |_, _| Verdict::Accept,
        |step, _| {
            if matches!(step, Step::Retry { .. }) {
                retries += 1;
            }
        },
    );
    println!(
        "{:>12} {:>12} {:>14} {:>8}",
        "V [m/s]", "period [s]", "max x1 [m]", "stable"
    );
    for pt in &branch.points {
        println!(
            "{:>12.6} {:>12.6} {:>14.6e} {:>8}",
            pt.p, pt.info.period, pt.info.profile.max[0], pt.info.stable
        );
    }
    println!(
        "{} points, {} retried steps; the branch ended: {}",
        branch.points.len(),
        retries,
        branch.stop
    );
    for sp in &branch.special {
        println!("special point {:?} at V = {:.6} m/s", sp.test, sp.point.p);
    }
    Ok(())
}
