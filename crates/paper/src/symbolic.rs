//! The symbolic dynamics of section 6 read off a computed return map, beside the paper's: the
//! record of one run ([`FlowRun`], what `hunting symbolic --speed V` computes and prints as
//! JSON), its plain-text summary ([`FlowText`]) and its Markdown report ([`markdown`]).
//!
//! The analysis (`hunting_analysis::symbolic_flow`) measures the partition `I1..I5`, the
//! transition matrices, the slopes of `f` and the expansion conditions `aec, aed, aee, bd,
//! eb > 1` against [`crate::claims::INTERVAL_MODEL`]; this module words the comparison.

mod explain;
mod markdown;

use std::fmt;

use hunting_analysis::orbits::OrbitSearch;
use hunting_analysis::symbolic::SymbolicReport;
use hunting_analysis::symbolic_flow::FlowSymbolics;
use serde::Serialize;

pub use markdown::render as markdown;

/// What `hunting symbolic --speed V` computes, with the settings (its JSON output).
#[derive(Debug, Serialize)]
pub struct FlowRun {
    /// The command line.
    pub command: String,
    /// V (m/s).
    pub speed: f64,
    /// Return pairs requested.
    pub points: usize,
    /// Transient (s).
    pub transient_s: f64,
    /// Initial state.
    pub x0: [f64; 4],
    /// Method name.
    pub method: String,
    /// Relative tolerance.
    pub rtol: f64,
    /// Absolute tolerance.
    pub atol: f64,
    /// Flange clearance delta (m).
    pub delta: f64,
    /// The attractor class (`hunting_analysis::attractor`).
    pub attractor: String,
    /// Wall time of the integration (s).
    pub wall_time_s: f64,
    /// The analysis.
    pub analysis: FlowSymbolics,
    /// The largest Lyapunov exponent of the flow with its standard error (1/s) and the
    /// averaging time (s), when asked for (`--flow-lyapunov`).
    pub flow_lyapunov: Option<FlowLyapunov>,
    /// The paper's matrix, for comparison.
    pub paper: SymbolicReport,
    /// The periodic orbits per itinerary, when asked for (`--orbits`).
    pub orbits: Option<Orbits>,
}

/// The largest Lyapunov exponent of the flow (`hunting_analysis::lyapunov`).
#[derive(Debug, Serialize)]
pub struct FlowLyapunov {
    /// lambda_1 (1/s).
    pub lambda1: f64,
    /// Its standard error over the segments.
    pub stderr: f64,
    /// Averaging time (s).
    pub duration_s: f64,
}

/// The orbit search with its settings (part of the JSON output).
#[derive(Debug, Serialize)]
pub struct Orbits {
    /// The computed (observed) matrix the itineraries come from, besides the paper's.
    pub computed_matrix: String,
    /// Wall time of the search (s).
    pub wall_time_s: f64,
    /// The search.
    pub search: OrbitSearch,
}

impl fmt::Display for Orbits {
    /// The counts per length against N(k) of both matrices and the accuracy of the found orbits.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.search;
        writeln!(
            f,
            "periodic orbits by itinerary (computed matrix {}, paper's A), {:.1} s:",
            self.computed_matrix, self.wall_time_s
        )?;
        table(
            f,
            "   k  N(k) computed  found   N(k) paper  found   not seen on the trajectory".into(),
            s.counts.iter().map(|c| {
                format!(
                    "{:>4} {:>15} {:>6} {:>12} {:>6} {:>6}",
                    c.k, c.computed_n, c.computed_found, c.paper_n, c.paper_found, c.unseen
                )
            }),
        )?;
        if let Some((res, triv, lo, hi)) = s.worst() {
            writeln!(
                f,
                "found orbits: residual <= {res:.1e}, |trivial multiplier - 1| <= {triv:.1e}, leading |multiplier| {lo:.3} .. {hi:.3e}"
            )?;
        }
        Ok(())
    }
}

/// Writes a plain-text table: the header line, then one line per row.
fn table(
    f: &mut fmt::Formatter<'_>,
    header: String,
    rows: impl Iterator<Item = String>,
) -> fmt::Result {
    writeln!(f, "{header}")?;
    for r in rows {
        writeln!(f, "{r}")?;
    }
    Ok(())
}

/// The plain-text report of a [`FlowSymbolics`]: partition, slopes, constants, matrices
/// against the paper's, differences (`format!("{}", FlowText(&analysis))`).
#[derive(Debug, Clone, Copy)]
pub struct FlowText<'a>(pub &'a FlowSymbolics);

impl fmt::Display for FlowText<'_> {
    /// A plain-text report: partition, slopes, constants, matrices, differences.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        partition_text(f, self.0)?;
        slopes_text(f, self.0)?;
        transitions_text(f, self.0)
    }
}

/// Pairs, labels, partition and boundary points.
fn partition_text(f: &mut fmt::Formatter<'_>, me: &FlowSymbolics) -> fmt::Result {
    let p = &me.partition;
    writeln!(
        f,
        "{} return pairs, {} labelled by the intervals of figure 14",
        me.pairs, me.labelled
    )?;
    if !me.unlabelled_words.is_empty() {
        let w: Vec<String> = me
            .unlabelled_words
            .iter()
            .map(|(w, c)| format!("{w} x{c}"))
            .collect();
        writeln!(f, "unlabelled contact words: {}", w.join(", "))?;
    }
    writeln!(
        f,
        "partition of the x1 axis ({}):",
        if p.ordered {
            "disjoint, ordered I1 < I2 < I3 < I4 < I5"
        } else {
            "NOT disjoint and ordered"
        }
    )?;
    table(
        f,
        format!(
            "  {:<3} {:>6}  {:>14} {:>14}  {:>14} {:>14}",
            "", "points", "x1 from", "x1 to", "f from", "f to"
        ),
        p.intervals.iter().map(|iv| {
            format!(
                "  I{}  {:>6}  {:>14.8e} {:>14.8e}  {:>14.8e} {:>14.8e}",
                iv.interval, iv.points, iv.lo, iv.hi, iv.image_lo, iv.image_hi
            )
        }),
    )?;
    for b in &p.borders {
        writeln!(
            f,
            "  border I{}|I{} at {:.8e}: {} {:.3e} m, {} misplaced points",
            b.left,
            b.left + 1,
            b.at,
            if b.gap > 0.0 { "gap" } else { "OVERLAP" },
            b.gap.abs(),
            b.misplaced
        )?;
    }
    writeln!(
        f,
        "boundary points and their images (paper: the cycle b0 b4 b5 b2 b3 and b1 -> b5):"
    )?;
    for b in &me.boundary_images {
        let side = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.8e}"));
        writeln!(
            f,
            "  b{} = {:.8e}: f from the left {}, from the right {}; paper b{} = {:.8e}, miss {:+.3e} m",
            b.k,
            b.x,
            side(b.image_from_left),
            side(b.image_from_right),
            b.target,
            b.target_x,
            b.miss
        )?;
    }
    Ok(())
}

/// Slopes, constants, expansion conditions and the Lyapunov exponent of the map.
fn slopes_text(f: &mut fmt::Formatter<'_>, me: &FlowSymbolics) -> fmt::Result {
    writeln!(f, "slopes of the map (least squares; local: bin fits):")?;
    for s in &me.slopes {
        writeln!(
            f,
            "  I{}: f' = {:+.4} +- {:.1e} (rms {:.1e}, sign {} {}), local {:+.4} .. {:+.4} over {} bins of {:.2e} m, thickness {:.1e}",
            s.interval,
            s.slope,
            s.slope_stderr,
            s.residual_rms,
            if s.expected_sign > 0 { "+" } else { "-" },
            if s.sign_ok && s.local_sign_ok {
                "ok"
            } else if s.sign_ok {
                "ok overall, not in every bin"
            } else {
                "WRONG"
            },
            s.local_min.0,
            s.local_max.0,
            s.bins.len(),
            s.bin_width,
            s.thickness
        )?;
        for t in &s.turning_points {
            writeln!(
                f,
                "      turning point {:.2e} m from the {} end (x1 = {:.8e}), image overshoot {:.2e} m",
                t.distance,
                if t.left_end { "left" } else { "right" },
                t.x,
                t.overshoot
            )?;
        }
    }
    writeln!(
        f,
        "constants (lower bounds of the sign-corrected bin slopes):"
    )?;
    for c in &me.constants {
        writeln!(
            f,
            "  {} = {:.4} on I{} (at x1 = {:.6e}); needs {} < {}: {}{}",
            c.name,
            c.value,
            c.interval,
            c.at,
            c.bound,
            c.name,
            if c.holds { "holds" } else { "FAILS" },
            if c.turning_point {
                " (away from a turning point, where it fails)"
            } else {
                ""
            }
        )?;
    }
    let prods: Vec<String> = me
        .products
        .iter()
        .map(|q| {
            format!(
                "{} = {:.4} {}",
                q.name,
                q.value,
                if q.holds { "> 1" } else { "<= 1 FAILS" }
            )
        })
        .collect();
    writeln!(f, "expansion conditions: {}", prods.join(", "))?;
    let e = &me.expansion;
    writeln!(
        f,
        "along the orbit: |(f^3)'| from I1 >= {:.4} ({}; {} of {} <= 1), |(f^2)'| from I2 >= {:.4} ({}; {} of {} <= 1)",
        e.min_i1.0,
        e.min_i1.1,
        e.contracting_i1,
        e.through_i1,
        e.min_i2.0,
        e.min_i2.1,
        e.contracting_i2,
        e.through_i2
    )?;
    writeln!(
        f,
        "Lyapunov exponent of the map <log|f'|> = {:.4} per return, mean return time {:.4} s: {:.4} 1/s",
        e.lyapunov_per_return, e.mean_return_time, e.lyapunov_per_second
    )?;
    Ok(())
}

/// The transition matrices against the paper's and the symbolic dynamics.
fn transitions_text(f: &mut fmt::Formatter<'_>, me: &FlowSymbolics) -> fmt::Result {
    let t = &me.transitions;
    writeln!(
        f,
        "transitions (counts; observed matrix: count >= {}; [paper's A]; covering fraction of I_j):",
        t.min_count
    )?;
    for i in 0..5 {
        let cells: Vec<String> = (0..5)
            .map(|j| {
                format!(
                    "{:>6} {} [{}] {:>5.1}%",
                    t.counts[i][j],
                    t.observed[i][j],
                    t.paper[i][j],
                    100.0 * t.coverage[i][j]
                )
            })
            .collect();
        writeln!(f, "  I{}: {}", i + 1, cells.join(" |"))?;
    }
    let rows = |m: &[[u8; 5]; 5]| -> String {
        m.iter()
            .map(|r| r.iter().map(|v| v.to_string()).collect::<String>())
            .collect::<Vec<_>>()
            .join(",")
    };
    writeln!(f, "observed matrix  {}", rows(&t.observed))?;
    writeln!(f, "covering matrix  {}", rows(&t.covering))?;
    writeln!(f, "paper's matrix A {}", rows(&t.paper))?;
    for (name, eq, d) in [
        ("observed", t.observed_equals_paper, &t.observed_differences),
        ("covering", t.covering_equals_paper, &t.covering_differences),
    ] {
        if eq {
            writeln!(f, "the {name} matrix equals the paper's")?;
        } else {
            writeln!(f, "the {name} matrix differs from the paper's:")?;
            for x in d {
                writeln!(
                    f,
                    "  I{} -> I{}: computed {}, paper {}: {}",
                    x.from, x.to, x.computed, x.paper, x.explanation
                )?;
            }
        }
    }
    for (i, j, c) in &t.rare {
        writeln!(
            f,
            "rare transition I{i} -> I{j}: seen {c} times (below the threshold)"
        )?;
    }
    match (&me.symbolic, &me.symbolic_error) {
        (Some(r), _) => write!(f, "symbolic dynamics of the observed matrix:\n{r}"),
        (None, e) => writeln!(
            f,
            "no symbolic dynamics of the observed matrix: {}",
            e.as_ref().map_or("not computed".into(), |e| e.to_string())
        ),
    }
}
