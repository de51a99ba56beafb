//! The report assembled from the typed stage results: the validation table (paper value, our
//! value, difference, method and accuracy, [`Verdict`]), the figures with their comparison
//! with the paper's text, table 2 beside the paper's, the model caveats and the stage times,
//! as `hunting_report::document` blocks.

use hunting_analysis::equilibrium::HopfPoint;
use hunting_analysis::symbolic::SymbolicReport;
use hunting_report::document::{Block, Document, Figure, Section};

use super::figures::{caveats, comparison};
use super::{Resolution, Stage, StageOutput, StageRun};
use crate::claims::{
    ENTROPY, ENTROPY_TEXT, ENTROPY_TOLERANCE, HOPF_PERIOD, HOPF_PERIOD_TEXT, HOPF_PERIOD_TOLERANCE,
    HOPF_SPEED, HOPF_SPEED_TEXT, HOPF_SPEED_TOLERANCE, TABLE2_PRIME_ORBITS, TABLE2_TRACES,
    TRACE_RECURSION, TRACE_RECURSION_COEFFICIENTS, TRANSITION_MATRIX, matrix_text,
};
use crate::special_points::PaperRow;
use crate::symbolic::{FlowRun, Orbits};
use crate::verdict::{Tolerance, Verdict};

/// One row of the validation table.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidationRow {
    /// What is compared.
    pub claim: String,
    /// The paper's value as printed.
    pub paper: String,
    /// Ours.
    pub ours: String,
    /// Ours minus the paper's.
    pub difference: String,
    /// How ours was computed and how accurate it is.
    pub method: String,
    /// The verdict.
    pub verdict: Verdict,
}

fn row(
    claim: &str,
    paper: &str,
    ours: String,
    difference: String,
    method: &str,
    verdict: Verdict,
) -> ValidationRow {
    ValidationRow {
        claim: claim.into(),
        paper: paper.into(),
        ours,
        difference,
        method: method.into(),
        verdict,
    }
}

/// A row comparing a number with a value the paper prints: the difference `ours - paper`
/// shown as `{:+.1e}`, [`Verdict::printed`] against `tol` (the printed precision).
fn printed_row(
    claim: &str,
    paper: &str,
    ours: String,
    difference: f64,
    method: &str,
    tol: f64,
) -> ValidationRow {
    row(
        claim,
        paper,
        ours,
        format!("{difference:+.1e}"),
        method,
        Verdict::printed(difference, tol, ""),
    )
}

impl ValidationRow {
    fn cells(&self) -> Vec<String> {
        vec![
            self.claim.clone(),
            self.paper.clone(),
            self.ours.clone(),
            self.difference.clone(),
            self.method.clone(),
            self.verdict.to_string(),
        ]
    }
}

/// The stage runs by stage id.
struct Runs<'a> {
    stages: &'a [Stage],
    runs: &'a [StageRun],
}

impl<'a> Runs<'a> {
    fn find(&self, id: &str) -> Option<&'a StageRun> {
        self.stages
            .iter()
            .position(|s| s.id == id)
            .map(|i| &self.runs[i])
    }

    fn output(&self, id: &str) -> Option<&'a StageOutput> {
        self.find(id).and_then(StageRun::output)
    }

    fn hopf(&self, id: &str) -> Option<&'a HopfPoint> {
        match self.output(id) {
            Some(StageOutput::Hopf(h)) => Some(h),
            _ => None,
        }
    }

    fn flow(&self) -> Option<&'a FlowRun> {
        match self.output("symbolic") {
            Some(StageOutput::Symbolic(f)) => Some(f),
            _ => None,
        }
    }
}

/// The Hopf speed and period (section 5).
fn hopf_rows(run: &StageRun, h: Option<&HopfPoint>) -> Vec<ValidationRow> {
    let Some(h) = h else {
        return vec![row(
            "Hopf speed [m/s]",
            HOPF_SPEED_TEXT,
            "not computed".into(),
            "-".into(),
            "-",
            Verdict::differs(format!("stage failed: {}", run.error())),
        )];
    };
    let (v, p) = (h.value, h.period);
    let method = format!(
        "bisection on max Re(eig J(0)) (nalgebra Schur), bracket +-{:.1e} m/s",
        h.bracket
    );
    vec![
        printed_row(
            "Hopf speed (trivial solution loses stability) [m/s]",
            HOPF_SPEED_TEXT,
            format!("{v:.7}"),
            v - HOPF_SPEED,
            &method,
            HOPF_SPEED_TOLERANCE,
        ),
        printed_row(
            "period of the bifurcating solution [s]",
            HOPF_PERIOD_TEXT,
            format!("{p:.7}"),
            p - HOPF_PERIOD,
            "2 pi / Im(lambda) at the Hopf point",
            HOPF_PERIOD_TOLERANCE,
        ),
    ]
}

/// Table 2 beside the paper's (the rows of the table section) and whether all are equal.
fn table2_rows(rep: &SymbolicReport) -> (Vec<Vec<String>>, bool) {
    let mut all_equal = true;
    let mut rows = Vec::new();
    for (k, rw) in rep.rows.iter().enumerate().take(20) {
        let (tr, n) = (rw.trace.to_string(), rw.prime_orbits.to_string());
        let (ptr, pn) = (
            TABLE2_TRACES[k].to_string(),
            TABLE2_PRIME_ORBITS[k].to_string(),
        );
        let eq = tr == ptr && n == pn;
        all_equal &= eq;
        let mark = if eq { "equal" } else { "DIFFERENT" };
        rows.push(vec![(k + 1).to_string(), tr, ptr, n, pn, mark.into()]);
    }
    (rows, all_equal)
}

/// Table 2, the entropy and the trace recursion (section 6).
fn symbolic_table_rows(rep: &SymbolicReport, all_equal: bool) -> Vec<ValidationRow> {
    let h = rep.entropy;
    vec![
        row(
            "table 2: tr(A^k) and N(k), k = 1..20",
            "table 2",
            if all_equal {
                "all 40 equal"
            } else {
                "some differ"
            }
            .into(),
            "0".into(),
            "exact integer arithmetic (u128, big integers beyond)",
            Verdict::when(all_equal, Tolerance::Exact, "see table 2"),
        ),
        printed_row(
            "topological entropy h",
            ENTROPY_TEXT,
            format!("{h:.10}"),
            h - ENTROPY,
            "log of the spectral radius (Collatz-Wielandt bounds)",
            ENTROPY_TOLERANCE,
        ),
        row(
            "trace recursion",
            TRACE_RECURSION_COEFFICIENTS,
            rep.recursion.clone(),
            "-".into(),
            "characteristic polynomial from Newton's identities",
            Verdict::when(
                rep.recursion.contains(TRACE_RECURSION),
                Tolerance::Same,
                "see the recursion",
            ),
        ),
    ]
}

/// The transition matrix read off the return map, by both definitions.
fn transition_rows(flow: &FlowRun) -> Vec<ValidationRow> {
    let t = &flow.analysis.transitions;
    let (observed, covering) = (matrix_text(&t.observed, ","), matrix_text(&t.covering, ","));
    let paper = matrix_text(&TRANSITION_MATRIX, ",");
    let method = "return map x2 = 0 (Verner 6(5), rtol 1e-9), returns labelled I1-I5 by their flange contacts; observed: transitions seen at least 3 times; covering: f(I_i) covers I_j (the paper's definition of A)";
    let diffs: Vec<String> = t
        .observed_differences
        .iter()
        .map(|d| format!("I{}->I{} seen {} times", d.from, d.to, d.count))
        .collect();
    let cover_ok = covering == paper;
    vec![
        row(
            "transition matrix A at V = 10.125 (covering definition)",
            &paper,
            covering,
            if cover_ok {
                "none"
            } else {
                "see symbolic-10.125.md"
            }
            .into(),
            method,
            Verdict::when(cover_ok, Tolerance::Exact, "see symbolic-10.125.md"),
        ),
        row(
            "transition matrix A at V = 10.125 (observed transitions)",
            &paper,
            observed.clone(),
            if diffs.is_empty() {
                "none".into()
            } else {
                diffs.join("; ")
            },
            method,
            Verdict::when(
                observed == paper,
                Tolerance::Exact,
                "f(I_i) overlaps a few per cent of I_j without covering it (the six boundary points are not an exact five-cycle of the computed map), so rare transitions outside A occur; with the covering definition the matrix is A",
            ),
        ),
    ]
}

/// The periodic orbit of every itinerary (not computed in the paper).
fn orbit_rows(o: &Orbits) -> Vec<ValidationRow> {
    let c = &o.search.counts;
    let per_k: Vec<String> = c
        .iter()
        .map(|x| format!("{}/{}", x.paper_found, x.paper_n))
        .collect();
    let all = c.iter().all(|x| x.paper_found == x.paper_n);
    let max = |f: &dyn Fn(&hunting_analysis::orbits::PeriodicOrbit) -> Option<f64>| {
        o.search.orbits.iter().filter_map(f).fold(0.0f64, f64::max)
    };
    let worst = format!(
        "; residual <= {:.1e}, |trivial multiplier - 1| <= {:.1e}",
        max(&|x| x.residual),
        max(&|x| x.trivial_error)
    );
    vec![row(
        &format!(
            "periodic orbits of the flow at V = 10.125 with each itinerary of A, k = 1..{} (not computed in the paper)",
            c.len()
        ),
        "N(k) of table 2 (one orbit per itinerary if the conjugacy holds)",
        format!("found/N(k): {}", per_k.join(", ")),
        if all {
            "none"
        } else {
            "see symbolic-10.125.md section 8"
        }
        .into(),
        &format!(
            "Newton on the shooting equations, one segment per return, seeded from the sampled return map; itinerary of each orbit checked{worst}"
        ),
        Verdict::when(
            all,
            Tolerance::Every("itinerary has its orbit"),
            "some itineraries of A have no orbit found; see orbits.csv for the reasons",
        ),
    )]
}

/// The rows of the path following: every special point of the paper up to `top` m/s (the
/// followed range) matched with a located point, and one row for those above it.
fn follow_rows(rows: &[PaperRow], top: f64) -> Vec<ValidationRow> {
    let above: Vec<String> = rows
        .iter()
        .map(|r| r.paper)
        .filter(|&v| v > top)
        .map(|v| v.to_string())
        .collect();
    let mut out: Vec<ValidationRow> = rows
        .iter()
        .filter(|r| r.paper <= top)
        .map(|r| {
            row(
                &format!("{} [m/s] (path following)", r.event),
                &r.paper.to_string(),
                r.ours.map_or("not found".into(), |v| format!("{v:.6}")),
                r.difference.map_or("-".into(), |d| format!("{d:+.4}")),
                &r.method,
                r.verdict.clone(),
            )
        })
        .collect();
    if !above.is_empty() {
        out.push(row(
            "special points of the periodic branches above the followed range [m/s]",
            &above.join(", "),
            "not computed".into(),
            "-".into(),
            &format!("this run follows the branches to {top} m/s only"),
            Verdict::NotCompared {
                reason: "--quick; the full run follows to 50 m/s".into(),
            },
        ));
    }
    out
}

/// The validation table (in the order: Hopf point, table 2, transition matrix, path
/// following, periodic orbits, failed stages) and the rows of table 2.
fn validation(runs: &Runs, r: &Resolution) -> (Vec<ValidationRow>, Vec<Vec<String>>) {
    let mut rows = Vec::new();
    if let Some(run) = runs.find("hopf") {
        rows.extend(hopf_rows(run, runs.hopf("hopf")));
    }
    let mut table2 = Vec::new();
    if let Some(StageOutput::Table(rep)) = runs.output("table2") {
        let (t, all_equal) = table2_rows(rep);
        table2 = t;
        rows.extend(symbolic_table_rows(rep, all_equal));
    }
    if let Some(flow) = runs.flow() {
        rows.extend(transition_rows(flow));
    }
    if let Some(StageOutput::Follow(f)) = runs.output("follow") {
        rows.extend(follow_rows(f, if r.follow_auto { 50.0 } else { 10.7 }));
    }
    if let Some(o) = runs.flow().and_then(|f| f.orbits.as_ref()) {
        rows.extend(orbit_rows(o));
    }
    for (s, o) in runs.stages.iter().zip(runs.runs) {
        if !o.ok() && s.id != "hopf" {
            rows.push(row(
                &format!("stage {}", s.id),
                "-",
                "not computed".into(),
                "-".into(),
                "-",
                Verdict::differs(format!("the stage failed: {}", o.error())),
            ));
        }
    }
    (rows, table2)
}

/// The figures: every stage with images, with the command that makes it alone.
fn figures(runs: &Runs) -> Vec<Block> {
    let mut figures = Vec::new();
    for (s, o) in runs.stages.iter().zip(runs.runs) {
        if s.images.is_empty() {
            continue;
        }
        let comparison = match &o.result {
            Ok(out) => comparison(s.id, out),
            Err(e) => format!("Not produced: the stage failed ({e})."),
        };
        figures.push(Block::Figure(Figure {
            id: s.id.to_string(),
            title: s.title.clone(),
            images: s.images.clone(),
            data: s.data.clone(),
            command: format!("hunting {}", s.args.join(" ")),
            comparison,
        }));
    }
    figures
}

/// The stage times.
fn timing(runs: &Runs) -> Block {
    let rows = runs
        .stages
        .iter()
        .zip(runs.runs)
        .map(|(s, o)| {
            vec![
                s.id.into(),
                format!("{:.1}", o.seconds),
                match &o.result {
                    Ok(_) => "ok".into(),
                    Err(e) => format!("failed: {e}"),
                },
            ]
        })
        .collect();
    Block::table("Stages", &["stage", "seconds", "status"], rows)
}

/// The report of one run of the pipeline: `runs[i]` is the run of `stages[i]`, `quick` and
/// `r` the resolution, `version` the program's.
pub fn document(
    stages: &[Stage],
    runs: &[StageRun],
    quick: bool,
    r: &Resolution,
    version: &str,
) -> Document {
    let runs = Runs { stages, runs };
    let (validation, table2) = validation(&runs, r);
    let about = format!(
        "Generated by hunting {version} from the built-in parameters (table 1 of the paper). Resolution: {} (sweeps: {} speeds, {} s transient, {} recorded maxima per speed; sections: {} points; time series: {} s after a {} s transient). Each figure lists the command that makes it alone.",
        if quick { "quick (smoke test)" } else { "full" },
        r.sweep_points,
        r.sweep_transient,
        r.record,
        r.section_points,
        r.duration,
        r.transient
    );
    let validation = Block::table(
        "Paper value, our value, difference, method and accuracy, verdict",
        &[
            "claim",
            "paper",
            "ours",
            "difference",
            "method / accuracy",
            "verdict",
        ],
        validation.iter().map(ValidationRow::cells).collect(),
    );
    let table2 = Block::table(
        "tr(A^k) and prime periodic orbits N(k), computed and printed",
        &[
            "k",
            "tr(A^k) ours",
            "tr(A^k) paper",
            "N(k) ours",
            "N(k) paper",
            "",
        ],
        table2,
    );
    let caveats = caveats(runs.hopf("hopf"), runs.hopf("hopf-steel"));
    Document {
        title: "Knudsen, Feldberg & True (1992) reproduced by hunting".into(),
        sections: vec![
            Section::new("About this report", vec![Block::Paragraph(about)]),
            Section::new("Validation against the paper", vec![validation]),
            Section::new("Figures", figures(&runs)),
            Section::new("Table 2: periodic orbits of the subshift", vec![table2]),
            Section::new("Model caveats", vec![Block::Paragraph(caveats)]),
            Section::new("Run", vec![timing(&runs)]),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{QUICK, stages};

    #[test]
    fn failed_stages_are_rows_that_differ() {
        let stages = stages(&QUICK);
        let runs: Vec<StageRun> = stages
            .iter()
            .map(|_| StageRun {
                seconds: 0.0,
                result: Err("error: broken".into()),
            })
            .collect();
        let md = document(&stages, &runs, true, &QUICK, "0").markdown();
        assert!(md.contains(
            "| Hopf speed [m/s] | 10.050 | not computed | - | - | differs: stage failed: error: broken |"
        ));
        assert!(md.contains(
            "| stage follow | - | not computed | - | - | differs: the stage failed: error: broken |"
        ));
        assert!(md.contains("Not produced: the stage failed (error: broken)."));
        assert!(md.contains("| hopf | 0.0 | failed: error: broken |"));
    }

    #[test]
    fn the_hopf_point_agrees_within_the_printed_precision() {
        let h = HopfPoint {
            parameter: "V".into(),
            value: HOPF_SPEED + 4e-4,
            bracket: 1e-9,
            omega: 3.83,
            period: HOPF_PERIOD + 0.006,
            transversality: 1.0,
            eigenvalues: vec![],
        };
        let run = StageRun {
            seconds: 0.0,
            result: Err(String::new()),
        };
        let rows = hopf_rows(&run, Some(&h));
        assert!(rows[0].verdict.agrees(), "{:?}", rows[0]);
        assert!(!rows[1].verdict.agrees(), "{:?}", rows[1]);
    }
}
