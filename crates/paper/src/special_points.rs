//! The special points of the periodic branches (section 5) against the located ones: every
//! claim of [`SPECIAL_POINTS`] is matched with the nearest located point of a compatible kind
//! within 0.1 m/s and agrees when `|ours - paper| <= 0.01 m/s` (the printed precision), else
//! differs with the evidence (the location bracket, the change at tolerances / 10, the
//! critical multiplier on the same branch at the paper's speed).

use hunting_analysis::bifurcation::{Kind, SpecialPoint};
use hunting_analysis::diagram::{BranchRecord, Diagram};
use hunting_report::document::{Block, Document, Section};
use hunting_report::write::Provenance;
use serde::Serialize;

use crate::claims::{SPECIAL_POINT_TOLERANCE, SPECIAL_POINTS};
use crate::verdict::{Tolerance, Verdict};

/// The special points worth listing: one per (kind, speed to 1e-5), in the order of the speed.
pub fn significant(d: &Diagram) -> Vec<&SpecialPoint> {
    let mut v: Vec<&SpecialPoint> = Vec::new();
    for s in &d.special {
        if !v
            .iter()
            .any(|o| o.kind == s.kind && (o.value - s.value).abs() < 1e-5)
        {
            v.push(s);
        }
    }
    v.sort_by(|a, b| a.value.total_cmp(&b.value));
    v
}

fn nearest<'a>(d: &'a Diagram, value: f64, kinds: &[Kind]) -> Option<&'a SpecialPoint> {
    d.special
        .iter()
        .filter(|s| kinds.contains(&s.kind) && (s.value - value).abs() < 0.1)
        // A sign change of a test function across a jump of the multipliers is no crossing.
        .filter(|s| s.is_smooth_crossing())
        .min_by(|a, b| (a.value - value).abs().total_cmp(&(b.value - value).abs()))
}

fn branch_word(b: &BranchRecord) -> String {
    format!(
        "{} branch {} ({})",
        if b.symmetric {
            "symmetric"
        } else {
            "asymmetric"
        },
        b.id,
        b.origin
    )
}

/// One row of the validation table: a paper value and the located point matched to it.
#[derive(Debug, Clone, Serialize)]
pub struct PaperRow {
    /// The paper's speed (m/s).
    pub paper: f64,
    /// What the paper says happens there.
    pub event: &'static str,
    /// The matched located speed (m/s).
    pub ours: Option<f64>,
    /// ours - paper (m/s).
    pub difference: Option<f64>,
    /// Kind, branch, bracket, convergence, multiplier, period, nearby points.
    pub method: String,
    /// agrees / differs with the evidence (written as its words).
    #[serde(serialize_with = "crate::verdict::as_words")]
    pub verdict: Verdict,
}

/// The validation rows: every claim of [`SPECIAL_POINTS`] with its nearest located point of a
/// compatible kind within 0.1 m/s (a sign change of a test function across a jump of the
/// multipliers is no crossing) and, with `tight`, the change at tolerances / 10.
pub fn validation_rows(d: &Diagram, tight: Option<&Diagram>) -> Vec<PaperRow> {
    let mut rows = Vec::new();
    for claim in SPECIAL_POINTS {
        let (value, kinds, words) = (claim.speed, claim.kinds, claim.words);
        let Some(sp) = nearest(d, value, kinds) else {
            rows.push(PaperRow {
                paper: value,
                event: words,
                ours: None,
                difference: None,
                method: format!(
                    "no located point of kind {} within 0.1 m/s",
                    kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join("/")
                ),
                verdict: Verdict::differs(
                    "not found (no located point of a compatible kind within 0.1 m/s)",
                ),
            });
            continue;
        };
        rows.push(matched(d, tight, value, words, sp));
    }
    rows
}

/// The row of a claim at `value` matched with the located point `sp`: the method column
/// (kind, branch, bracket, convergence, multiplier, period, nearby points) and the verdict
/// with its evidence.
fn matched(
    d: &Diagram,
    tight: Option<&Diagram>,
    value: f64,
    words: &'static str,
    sp: &SpecialPoint,
) -> PaperRow {
    let diff = sp.value - value;
    let conv = tight
        .and_then(|t| nearest(t, sp.value, &[sp.kind]))
        .map(|t| format!("; conv. {:+.1e}", t.value - sp.value))
        .unwrap_or_default();
    let b = d
        .branches
        .get(sp.branch)
        .map(branch_word)
        .unwrap_or_default();
    let mult = sp
        .multiplier
        .map(|m| {
            if m.im == 0.0 {
                format!("; multiplier {:.6}", m.re)
            } else {
                format!("; multiplier {:.4}{:+.4}i", m.re, m.im)
            }
        })
        .unwrap_or_default();
    let extra = match sp.kind {
        Kind::Hopf => format!(
            "; {}; period {:.6} s",
            if sp.supercritical == Some(true) {
                "supercritical"
            } else {
                "not supercritical"
            },
            sp.period
        ),
        _ => format!("; period {:.5} s, max x1 {:.4} mm", sp.period, 1e3 * sp.max),
    };
    let nearby: Vec<String> = d
        .special
        .iter()
        .filter(|o| (o.value - value).abs() <= 0.01 && !std::ptr::eq(*o, sp))
        .filter(|o| o.kind != sp.kind || (o.value - sp.value).abs() > 1e-5)
        .map(|o| format!("{} {:.6}", o.kind.name(), o.value))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let nearby = if nearby.is_empty() {
        String::new()
    } else {
        format!("; also within 0.01: {}", nearby.join(", "))
    };
    // Evidence for a difference: the critical multiplier on the same branch at the paper's
    // speed.
    let at_paper = d.branches.get(sp.branch).and_then(|b| {
        let q = b
            .points
            .iter()
            .min_by(|x, y| (x.value - value).abs().total_cmp(&(y.value - value).abs()))?;
        let target = match sp.kind {
            Kind::PeriodDoubling => -1.0,
            _ => 1.0,
        };
        let m = q
            .multipliers
            .iter()
            .min_by(|x, y| x.dist(target, 0.0).total_cmp(&y.dist(target, 0.0)))?;
        Some(format!(
            "; on that branch at V = {:.4} the multiplier nearest {target:+} is {:.4}{}",
            q.value,
            m.re,
            if m.im != 0.0 {
                format!("{:+.4}i", m.im)
            } else {
                String::new()
            }
        ))
    });
    let verdict = if diff.abs() <= SPECIAL_POINT_TOLERANCE {
        Verdict::Agrees {
            tolerance: Tolerance::Stated(SPECIAL_POINT_TOLERANCE),
        }
    } else {
        Verdict::Differs {
            by: Some(diff),
            reason: format!(
                "located to {:.0e}{}{}; not tuned",
                sp.bracket.max(1e-12),
                if tight.is_some() {
                    ", unchanged at tolerances / 10 (conv. column)"
                } else {
                    " (run with --convergence for the tolerance study)"
                },
                at_paper.unwrap_or_default()
            ),
        }
    };
    PaperRow {
        paper: value,
        event: words,
        ours: Some(sp.value),
        difference: Some(diff),
        method: format!(
            "{} on {b}; bracket {:.1e}{conv}{mult}{extra}{nearby}",
            sp.kind.name(),
            sp.bracket
        ),
        verdict,
    }
}

/// The command line `command` as a user of the repository types it: an absolute path below
/// the working directory `cwd` is written relative to it, any other absolute path (a
/// temporary folder of the run) as its file name alone, so that a generated document does
/// not record where one run happened to write.
pub fn portable_command(command: &str, cwd: Option<&std::path::Path>) -> String {
    command
        .split(' ')
        .map(|t| {
            let p = std::path::Path::new(t);
            if !p.is_absolute() {
                return t.to_string();
            }
            match cwd.and_then(|c| p.strip_prefix(c).ok()) {
                Some(rel) if !rel.as_os_str().is_empty() => rel.display().to_string(),
                _ => p
                    .file_name()
                    .map_or(t.to_string(), |n| n.to_string_lossy().into_owned()),
            }
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// The Markdown of `hunting follow --validation`: the rows of [`validation_rows`], all
/// located points, the branches and the branch starts that failed.
pub fn validation_markdown(
    d: &Diagram,
    tight: Option<&Diagram>,
    wall: f64,
    prov: &Provenance,
) -> String {
    let intro = vec![
        Block::Paragraph("Generated by `hunting follow` (do not edit by hand). Command:".into()),
        Block::Code(portable_command(
            &prov.command,
            std::env::current_dir().ok().as_deref(),
        )),
        Block::Paragraph(format!(
            "Method: {}. Tolerances: {}. Wall time of the run: {wall:.1} s.",
            prov.method, prov.tolerances
        )),
        Block::Paragraph(
            "The symbolic dynamics of section 6 at V = 10.125 m/s (partition of the return map, \
             transition matrix, slopes, expansion conditions, and the periodic orbit of every \
             itinerary) are validated beside the paper's values in \
             [symbolic-10.125.md](symbolic-10.125.md), generated by `hunting symbolic --speed \
             10.125 ... --markdown`."
                .into(),
        ),
        Block::Paragraph(
            "Each paper value (Knudsen, Feldberg & True 1992, section 5; 3-4 printed digits) is \
             matched with the nearest located point of a compatible kind within 0.1 m/s. \
             'bracket' is the final location bracket in V; 'conv.' is the change of the located \
             value when the whole computation is repeated with all tolerances divided by 10. \
             Verdict: agrees when |ours - paper| <= 0.01 m/s (the printed precision), else \
             differs (with the evidence)."
                .into(),
        ),
        paper_table(&validation_rows(d, tight)),
    ];
    let mut sections = vec![
        Section::new("", intro),
        Section::new("All located points", vec![located_table(d)]),
        Section::new("Branches", vec![branch_table(d)]),
    ];
    if !d.errors.is_empty() {
        let items = d.errors.iter().map(|e| e.to_string()).collect();
        sections.push(Section::new(
            "Branch starts that were skipped or failed",
            vec![Block::List(items)],
        ));
    }
    let doc = Document {
        title: "Validation: special points of the periodic branches".into(),
        sections,
    };
    // One newline at the end of the file.
    format!("{}\n", doc.markdown().trim_end())
}

/// The paper's values beside the located ones.
fn paper_table(rows: &[PaperRow]) -> Block {
    let rows = rows
        .iter()
        .map(|r| {
            let (ours, diff) = match (r.ours, r.difference) {
                (Some(o), Some(d)) => (format!("{o:.6}"), format!("{d:+.4}")),
                _ => ("not found".into(), "-".into()),
            };
            vec![
                r.paper.to_string(),
                r.event.into(),
                ours,
                diff,
                r.method.clone(),
                r.verdict.to_string(),
            ]
        })
        .collect();
    Block::table(
        "",
        &[
            "paper V [m/s]",
            "event in the paper",
            "ours V [m/s]",
            "difference",
            "method / accuracy",
            "verdict",
        ],
        rows,
    )
}

/// Every located point worth listing ([`significant`]).
fn located_table(d: &Diagram) -> Block {
    let rows = significant(d)
        .into_iter()
        .map(|sp| {
            vec![
                sp.kind.name().to_string(),
                format!("{:.6}", sp.value),
                format!("{:.1e}", sp.bracket),
                format!("{:.5}", sp.period),
                format!("{:.4}", 1e3 * sp.max),
                sp.branch.to_string(),
                sp.detail.replace('|', "/"),
            ]
        })
        .collect();
    Block::table(
        "",
        &[
            "kind",
            "V [m/s]",
            "bracket",
            "period [s]",
            "max x1 [mm]",
            "branch",
            "detail",
        ],
        rows,
    )
}

/// The branches with their origin, range and end.
fn branch_table(d: &Diagram) -> Block {
    let rows = d
        .branches
        .iter()
        .map(|b| {
            let (lo, hi) = b
                .points
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                    (l.min(p.value), h.max(p.value))
                });
            vec![
                b.id.to_string(),
                if b.symmetric {
                    "symmetric"
                } else {
                    "asymmetric"
                }
                .into(),
                b.origin.clone(),
                b.points.len().to_string(),
                format!("{lo:.4} - {hi:.4}"),
                b.stop.replace('|', "/"),
            ]
        })
        .collect();
    Block::table(
        "",
        &["branch", "kind", "origin", "points", "V range", "end"],
        rows,
    )
}

#[cfg(test)]
mod tests {
    use super::portable_command;
    use std::path::Path;

    #[test]
    fn a_recorded_command_holds_no_temporary_absolute_path() {
        let cmd = "hunting follow --auto --out /tmp/tmp.X1/val.json --plot /repo/docs/f.png --validation docs/validation.md";
        assert_eq!(
            portable_command(cmd, Some(Path::new("/repo"))),
            "hunting follow --auto --out val.json --plot docs/f.png --validation docs/validation.md"
        );
        assert_eq!(
            portable_command("hunting hopf --json", None),
            "hunting hopf --json"
        );
    }
}
