//! The figures' comparison with the paper's text (the paper's words beside a summary of what
//! the stage computed: the flange contacts of a time series, the attractor classes of a
//! sweep, the periodic orbits per itinerary) and the model caveats.

use hunting_analysis::equilibrium::HopfPoint;

use super::{StageOutput, SweepPoint};
use crate::symbolic::Orbits;

/// The attractors found by a sweep, as runs of equal classification along the speed:
/// "up: 10.00-10.05 decaying; 10.06-10.20 not periodic; ...".
fn sweep_summary(points: &[SweepPoint]) -> String {
    let rows: Vec<(&str, f64, String)> = points
        .iter()
        .map(|p| {
            let label = match (p.class, p.distinct_maxima, p.symmetric) {
                ("periodic", Some(k), Some(sym)) => format!(
                    "periodic {} with {k} maxima",
                    if sym { "symmetric" } else { "asymmetric" }
                ),
                (class, _, _) => class.to_string(),
            };
            (p.direction, p.speed, label)
        })
        .collect();
    let mut parts = Vec::new();
    for d in ["up", "down"] {
        let mut r: Vec<&(&str, f64, String)> = rows.iter().filter(|x| x.0 == d).collect();
        if r.is_empty() {
            continue;
        }
        r.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut runs: Vec<String> = Vec::new();
        let mut start = 0;
        for i in 1..=r.len() {
            if i == r.len() || r[i].2 != r[start].2 {
                runs.push(format!(
                    "{:.3}-{:.3} {}",
                    r[start].1,
                    r[i - 1].1,
                    r[start].2
                ));
                start = i;
            }
        }
        parts.push(format!("sweeping {d}: {}", runs.join("; ")));
    }
    parts.join(". ")
}

/// The comparison with the paper's text for one figure, from what the stage produced.
pub(super) fn comparison(id: &str, out: &StageOutput) -> String {
    let text = paper_text(id, out);
    match out {
        StageOutput::Sweep(points) => format!(
            "{text} Ours (attractor classification per speed): {}.",
            sweep_summary(points)
        ),
        _ => text,
    }
}

/// What the paper says about one figure, and what our stage's summary says where it is short.
fn paper_text(id: &str, out: &StageOutput) -> String {
    let contacts = match out {
        StageOutput::TimeSeries { flange_contacts } => flange_contacts.to_string(),
        _ => "?".into(),
    };
    match id {
        "fig05" => format!(
            "Paper: at V = 12 m/s two new local extrema develop within one period. Ours: a periodic oscillation between the flanges with {contacts} flange contacts in the window (the plot shows the contacts)."
        ),
        "fig06" => format!(
            "Paper: at V = 13.5 m/s the two new extrema are fully developed. Ours: {contacts} flange contacts in the window."
        ),
        "fig10" => format!(
            "Paper: at V = 25 m/s a symmetric oscillation with two consecutive flange contacts at each rail. Ours: {contacts} flange contacts in the window."
        ),
        "symbolic" => match out {
            StageOutput::Symbolic(f) => orbits_text(f.orbits.as_ref()),
            _ => String::new(),
        },
        _ => FIGURE_TEXTS
            .iter()
            .find(|(k, _)| *k == id)
            .map_or(String::new(), |(_, t)| t.to_string()),
    }
}

/// What the paper says about the figures whose comparison is the paper's text alone.
const FIGURE_TEXTS: [(&str, &str); 11] = [
    (
        "fig04",
        "Paper: chaos without periodic windows from 10.056, three bands near 10.2 m/s, explosion at 10.21, two asymmetric double-period oscillations reverse-period-doubling at 10.32, symmetric oscillation stable above 10.59 m/s.",
    ),
    (
        "fig13",
        "Paper: chaos without periodic windows for 10.056 < V < 10.080 m/s.",
    ),
    (
        "fig03",
        "Paper: stable solutions up to 15 m/s; the lower curve shows the new extrema developing with V.",
    ),
    (
        "fig07",
        "Paper: the bifurcation to chaos at V = 13.81 m/s on the lower curve.",
    ),
    (
        "fig08",
        "Paper: bifurcations at 14.33, 14.38 and 14.83 m/s; two asymmetric oscillations with two maxima each right of 14.83.",
    ),
    (
        "fig09",
        "Paper: two stable asymmetric oscillations on the left, the symmetric two-maxima oscillation from 17.23 to 35.20 m/s, chaos with periodic windows on the right (a window with three maxima near 40 m/s).",
    ),
    (
        "fig11",
        "Paper: disconnected stripes, asymmetry, and a kink at x1 = 9.1e-3 m, where the flange contacts the rail.",
    ),
    (
        "fig12",
        "Paper: like figure 11 with thicker, longer stripes (more violent chaos), asymmetric, kinked at 9.1e-3 m.",
    ),
    (
        "lyapunov",
        "Not in the paper. The largest exponent is positive where the sweeps show chaos and zero (to its error bar) on the periodic attractors; the sum of all four equals the mean divergence of the vector field (checked per speed in the CSV).",
    ),
    (
        "follow",
        "Paper (section 5 and figures 3, 4, 7-9): the symmetric branch from the Hopf point at 10.050 m/s, the grazing of the flange at 10.056, pitchforks and period doublings up to 40.58 m/s, found by PATH. Ours: the branches computed by continuation with Floquet multipliers; every located point against the paper's value is in the validation table above (rows marked 'path following'), with all located points in validation.md.",
    ),
    (
        "fig14",
        "Paper: the return map is close to a one-dimensional curve whose x axis splits into five intervals I1-I5 by the flange-contact sequence between returns.",
    ),
];

/// The comparison text of the periodic-orbit figure, from the orbit search.
fn orbits_text(o: Option<&Orbits>) -> String {
    let (counts, orbits) = o.map_or((&[][..], &[][..]), |o| {
        (&o.search.counts[..], &o.search.orbits[..])
    });
    let counts: Vec<String> = counts
        .iter()
        .map(|x| format!("k = {}: {} of {}", x.k, x.paper_found, x.paper_n))
        .collect();
    let found: Vec<_> = orbits.iter().filter(|x| x.found).collect();
    let one_unstable = found
        .iter()
        .filter(|x| x.unstable_dimension == Some(1))
        .count();
    let second = found
        .iter()
        .filter_map(|x| x.multipliers.get(1).map(|m| m.re.abs()))
        .fold(0.0f64, f64::max);
    format!(
        "Not in the paper, which counts the periodic orbits of the subshift (table 2) without computing them. Ours: the orbits of the flow found per itinerary of A, {}; {one_unstable} of the {} found orbits have exactly one multiplier outside the unit circle, and the second multiplier is at most {second:.1e} in modulus (the return map is one-dimensional to that accuracy). The orbits' points are drawn on the return map of figure 14; the full list with periods, multipliers and residuals is in orbits.csv.",
        counts.join(", "),
        found.len()
    )
}

/// The model caveats, with the Hopf speed at table 1's G and at steel's G as computed.
pub(super) fn caveats(paper: Option<&HopfPoint>, steel: Option<&HopfPoint>) -> String {
    let change = match (paper.map(|h| h.value), steel.map(|h| h.value)) {
        (Some(a), Some(b)) => format!(
            "With G = 8.08e10 N/m^2 the trivial solution loses stability at V = {b:.4} m/s instead of {a:.4} m/s ({:+.1} %; `hunting hopf --set G=8.08e10`); the creep coefficient C = G pi a_e b_e is 100 times larger.",
            100.0 * (b - a) / a
        ),
        _ => "The Hopf speed at steel's G was not computed (stage hopf-steel failed).".into(),
    };
    format!(
        "G = 808 MN/m^2 (table 1) is about 100 times below the shear modulus of steel (about 80 GPa); it is inherited from earlier bogie papers and reproduces the paper's figures, so it is the default. A realistic G is one option away: --set G=8.08e10. {change} The Vermeulen-Johnson creep law is only C^1 at the trivial solution (a |w| w term), so the Hopf bifurcation is classified from the computed branch; spin creep is neglected, as in the paper."
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(direction: &'static str, speed: f64, class: &'static str) -> SweepPoint {
        SweepPoint {
            direction,
            speed,
            class,
            distinct_maxima: (class == "periodic").then_some(1),
            symmetric: Some(true),
        }
    }

    #[test]
    fn a_sweep_is_summarised_as_runs_of_equal_class() {
        let points = [
            point("up", 10.1, "periodic"),
            point("up", 10.0, "periodic"),
            point("up", 10.2, "not-periodic"),
            point("down", 10.2, "failed"),
        ];
        assert_eq!(
            sweep_summary(&points),
            "sweeping up: 10.000-10.100 periodic symmetric with 1 maxima; 10.200-10.200 \
             not-periodic. sweeping down: 10.200-10.200 failed"
        );
    }
}
