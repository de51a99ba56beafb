//! `hunting reproduce`: the whole paper in one command.
//!
//! The pipeline is a list of stages, each one an invocation of another `hunting` subcommand
//! (so every figure comes with the command that makes it alone), run as a child process of the
//! same binary inside the report folder: a stage that fails is reported with its reason and
//! the others still run. The results (the commands' JSON summaries and data files) are then
//! assembled by `hunting_report::document` into `index.html` and `report.md` with the
//! validation table. `--quick` runs the same pipeline at lower resolution.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hunting_report::document::{Block, Document, Figure, Section, Table};
use serde_json::Value;

/// Arguments of `hunting reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Report folder (created if missing).
    #[arg(long, default_value = "report")]
    out: PathBuf,
    /// Low resolution, for a smoke test (well under two minutes on two cores).
    #[arg(long)]
    quick: bool,
}

/// One stage of the pipeline.
struct Stage {
    id: &'static str,
    title: String,
    args: Vec<String>,
    images: Vec<String>,
    data: Vec<String>,
    /// Whether the command's stdout is a JSON summary to keep.
    json: bool,
}

/// What a stage produced.
struct Outcome {
    ok: bool,
    seconds: f64,
    json: Option<Value>,
    error: String,
}

fn stage(
    id: &'static str,
    title: &str,
    args: &str,
    images: &[&str],
    data: &[&str],
    json: bool,
) -> Stage {
    Stage {
        id,
        title: title.to_string(),
        args: args.split_whitespace().map(str::to_string).collect(),
        images: images.iter().map(|s| s.to_string()).collect(),
        data: data.iter().map(|s| s.to_string()).collect(),
        json,
    }
}

/// Resolutions of the two pipelines.
struct Resolution {
    duration: f64,
    transient: f64,
    sweep_points: usize,
    sweep_transient: f64,
    record: usize,
    section_points: usize,
    lyap_points: usize,
    lyap_duration: f64,
    /// Return pairs of the symbolic analysis at 10.125 m/s.
    symbolic_points: usize,
    /// Longest itinerary of the periodic-orbit search.
    orbit_length: usize,
    /// The whole automatic diagram to 50 m/s (else the branches from the Hopf point to
    /// 10.7 m/s, switching at their pitchforks, without seeds).
    follow_auto: bool,
}

const FULL: Resolution = Resolution {
    duration: 12.0,
    transient: 300.0,
    sweep_points: 500,
    sweep_transient: 1000.0,
    record: 300,
    section_points: 10000,
    lyap_points: 161,
    lyap_duration: 500.0,
    symbolic_points: 20000,
    orbit_length: 6,
    follow_auto: true,
};

const QUICK: Resolution = Resolution {
    duration: 8.0,
    transient: 100.0,
    sweep_points: 40,
    sweep_transient: 100.0,
    record: 30,
    section_points: 400,
    lyap_points: 9,
    lyap_duration: 100.0,
    symbolic_points: 3000,
    orbit_length: 3,
    follow_auto: false,
};

fn stages(r: &Resolution) -> Vec<Stage> {
    let ts = |id: &'static str, v: f64, fig: &str| {
        stage(
            id,
            &format!("Figure {fig}: lateral oscillation x1(t) at V = {v} m/s"),
            &format!(
                "simulate --speed {v} --transient {} --duration {} --every 0.002 --out {id}.csv --plot {id}.png --plot {id}.svg --json",
                r.transient, r.duration
            ),
            &[&format!("{id}.png"), &format!("{id}.svg")],
            &[&format!("{id}.csv")],
            true,
        )
    };
    let sweep = |id: &'static str, a: f64, b: f64, fig: &str, dir: &str| {
        stage(
            id,
            &format!("Figure {fig}: amplitude diagram, maxima of x1 at x2 = 0, {a} < V < {b} m/s"),
            &format!(
                "sweep --speed {a}:{b} --points {} --transient {} --record {} --direction {dir} --out {id}.csv --classes {id}.classes.csv --plot {id}.png --plot {id}.svg --quiet --restart",
                r.sweep_points, r.sweep_transient, r.record
            ),
            &[&format!("{id}.png"), &format!("{id}.svg")],
            &[&format!("{id}.csv"), &format!("{id}.classes.csv")],
            false,
        )
    };
    let section = |id: &'static str, v: f64, fig: &str| {
        stage(
            id,
            &format!(
                "Figure {fig}: Poincare section x2 = 0 of the chaotic attractor at V = {v} m/s"
            ),
            &format!(
                "section --speed {v} --points {} --transient {} --out {id}.csv --plot {id}.png --plot {id}.svg",
                r.section_points, r.sweep_transient
            ),
            &[&format!("{id}.png"), &format!("{id}.svg")],
            &[&format!("{id}.csv")],
            false,
        )
    };
    vec![
        stage(
            "hopf",
            "Hopf point of the trivial solution",
            "hopf --json",
            &[],
            &[],
            true,
        ),
        stage(
            "hopf-steel",
            "Hopf point with the shear modulus of steel (model caveat)",
            "hopf --set G=8.08e10 --json",
            &[],
            &[],
            true,
        ),
        stage(
            "table2",
            "Table 2",
            "symbolic --up-to 20 --csv table2.csv --json",
            &[],
            &["table2.csv"],
            true,
        ),
        ts("fig05", 12.0, "5"),
        ts("fig06", 13.5, "6"),
        ts("fig10", 25.0, "10"),
        sweep("fig04", 10.0, 10.7, "4", "both"),
        sweep("fig13", 10.05, 10.08, "13", "up"),
        sweep("fig03", 9.0, 15.0, "3", "both"),
        sweep("fig07", 13.5, 14.2, "7", "both"),
        sweep("fig08", 14.1, 14.9, "8", "both"),
        sweep("fig09", 15.0, 50.0, "9", "both"),
        section("fig11", 37.0, "11"),
        section("fig12", 45.0, "12"),
        stage(
            "fig14",
            "Figure 14: first return map of x1 at V = 10.125 m/s, coloured by the flange contacts between returns",
            &format!(
                "return-map --speed 10.125 --points {} --transient {} --out fig14.csv --plot fig14.png --plot fig14.svg",
                r.section_points, r.sweep_transient
            ),
            &["fig14.png", "fig14.svg"],
            &["fig14.csv"],
            false,
        ),
        stage(
            "symbolic",
            "Symbolic dynamics read off the return map at V = 10.125 m/s, and beyond the paper: the unstable periodic orbit of every admissible itinerary, on the return map",
            &format!(
                "symbolic --speed 10.125 --points {} --transient 1000 --orbits {} --orbits-csv orbits.csv --orbits-plot orbits.png --orbits-plot orbits.svg --markdown symbolic-10.125.md --json",
                r.symbolic_points, r.orbit_length
            ),
            &["orbits.png", "orbits.svg"],
            &["symbolic-10.125.md", "orbits.csv"],
            true,
        ),
        stage(
            "follow",
            "Path following (the paper's PATH): periodic branches from the Hopf point, stable solid, unstable dashed, with the located bifurcation points",
            if r.follow_auto {
                "follow --auto --to 50 --out follow.json --plot follow.png --validation validation.md"
            } else {
                "follow --auto --to 10.7 --seeds none --gap-spacing 0 --out follow.json --plot follow.png --validation validation.md"
            },
            &["follow.png"],
            &["follow.json", "validation.md"],
            false,
        ),
        stage(
            "lyapunov",
            "Beyond the paper: Lyapunov exponents against speed (the two largest, with error bars from independent segments)",
            &format!(
                "lyapunov --speed 10:50 --points {} --transient {} --align {} --duration {} --segments 5 --out lyapunov.csv --plot lyapunov.png --quiet",
                r.lyap_points,
                r.sweep_transient,
                0.1 * r.lyap_duration,
                r.lyap_duration
            ),
            &["lyapunov.png"],
            &["lyapunov.csv"],
            false,
        ),
    ]
}

fn run_stage(exe: &Path, dir: &Path, s: &Stage) -> Outcome {
    let start = Instant::now();
    let out = Command::new(exe).args(&s.args).current_dir(dir).output();
    let seconds = start.elapsed().as_secs_f64();
    match out {
        Err(e) => Outcome {
            ok: false,
            seconds,
            json: None,
            error: format!("could not start: {e}"),
        },
        Ok(o) => {
            let stderr = String::from_utf8_lossy(&o.stderr);
            let error = stderr
                .lines()
                .filter(|l| l.starts_with("error"))
                .collect::<Vec<_>>()
                .join(" ");
            let json = if s.json && o.status.success() {
                serde_json::from_slice(&o.stdout).ok()
            } else {
                None
            };
            Outcome {
                ok: o.status.success(),
                seconds,
                json,
                error: if error.is_empty() {
                    stderr.trim().to_string()
                } else {
                    error
                },
            }
        }
    }
}

/// Runs the command.
pub fn run(a: Args) -> Result<()> {
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the report folder {}", a.out.display()))?;
    let exe = std::env::current_exe().context("cannot locate the hunting binary")?;
    let res = if a.quick { &QUICK } else { &FULL };
    let stages = stages(res);
    let total = Instant::now();
    let mut outcomes = Vec::new();
    for (i, s) in stages.iter().enumerate() {
        eprint!("[{}/{}] {} ... ", i + 1, stages.len(), s.id);
        let o = run_stage(&exe, &a.out, s);
        if o.ok {
            eprintln!("done in {:.1} s", o.seconds);
        } else {
            eprintln!("FAILED after {:.1} s: {}", o.seconds, o.error);
        }
        outcomes.push(o);
    }
    let doc = document(&stages, &outcomes, a.quick, res, &a.out);
    doc.write(&a.out)?;
    eprintln!("stage times:");
    for (s, o) in stages.iter().zip(&outcomes) {
        eprintln!(
            "  {:8} {:7.1} s  {}",
            s.id,
            o.seconds,
            if o.ok { "ok" } else { "failed" }
        );
    }
    eprintln!(
        "total {:.1} s; report in {}",
        total.elapsed().as_secs_f64(),
        a.out.join("index.html").display()
    );
    let failed: Vec<&str> = stages
        .iter()
        .zip(&outcomes)
        .filter(|(_, o)| !o.ok)
        .map(|(s, _)| s.id)
        .collect();
    if !failed.is_empty() {
        bail!(
            "{} stage(s) failed: {} (the report holds what the others made)",
            failed.len(),
            failed.join(", ")
        );
    }
    Ok(())
}

/// A validation row: claim, paper, ours, difference, method and accuracy, verdict.
fn row(
    claim: &str,
    paper: &str,
    ours: String,
    diff: String,
    method: &str,
    verdict: String,
) -> Vec<String> {
    vec![
        claim.into(),
        paper.into(),
        ours,
        diff,
        method.into(),
        verdict,
    ]
}

fn verdict(diff: f64, tol: f64, why: &str) -> String {
    if diff.abs() <= tol {
        format!("agrees (|difference| <= {tol}, the paper's printed precision)")
    } else {
        format!("differs: {why}")
    }
}

fn document(
    stages: &[Stage],
    outcomes: &[Outcome],
    quick: bool,
    r: &Resolution,
    dir: &Path,
) -> Document {
    let find = |id: &str| {
        stages
            .iter()
            .position(|s| s.id == id)
            .map(|i| (&stages[i], &outcomes[i]))
    };
    let mut validation = Vec::new();
    if let Some((_, o)) = find("hopf") {
        match &o.json {
            Some(h) => {
                let v = h["value"].as_f64().unwrap_or(f64::NAN);
                let p = h["period"].as_f64().unwrap_or(f64::NAN);
                let err = h["bracket"].as_f64().unwrap_or(f64::NAN);
                let method = format!(
                    "bisection on max Re(eig J(0)) (nalgebra Schur), bracket +-{err:.1e} m/s"
                );
                validation.push(row(
                    "Hopf speed (trivial solution loses stability) [m/s]",
                    "10.050",
                    format!("{v:.7}"),
                    format!("{:+.1e}", v - 10.050),
                    &method,
                    verdict(v - 10.050, 0.0005, ""),
                ));
                validation.push(row(
                    "period of the bifurcating solution [s]",
                    "1.64",
                    format!("{p:.7}"),
                    format!("{:+.1e}", p - 1.64),
                    "2 pi / Im(lambda) at the Hopf point",
                    verdict(p - 1.64, 0.005, ""),
                ));
            }
            None => validation.push(row(
                "Hopf speed [m/s]",
                "10.050",
                "not computed".into(),
                "-".into(),
                "-",
                format!("differs: stage failed: {}", o.error),
            )),
        }
    }
    let mut table2 = Vec::new();
    if let Some((_, o)) = find("table2")
        && let Some(rep) = &o.json
    {
        let paper_tr: [u64; 20] = [
            3, 7, 27, 79, 228, 679, 2019, 5983, 17739, 52612, 156027, 462703, 1372179, 4069303,
            12067812, 35787967, 106131819, 314741623, 933389139, 2768033284,
        ];
        let paper_n: [u64; 20] = [
            3, 2, 8, 18, 45, 108, 288, 738, 1968, 5238, 14184, 38496, 105552, 290520, 804504,
            2236374, 6243048, 17484624, 49125744, 138399030,
        ];
        let mut all_equal = true;
        for (k, rw) in rep["rows"]
            .as_array()
            .into_iter()
            .flatten()
            .enumerate()
            .take(20)
        {
            let tr = rw["trace"].as_str().unwrap_or("?").to_string();
            let n = rw["prime_orbits"].as_str().unwrap_or("?").to_string();
            let eq = tr == paper_tr[k].to_string() && n == paper_n[k].to_string();
            all_equal &= eq;
            table2.push(vec![
                (k + 1).to_string(),
                tr,
                paper_tr[k].to_string(),
                n,
                paper_n[k].to_string(),
                if eq {
                    "equal".into()
                } else {
                    "DIFFERENT".into()
                },
            ]);
        }
        let h = rep["entropy"].as_f64().unwrap_or(f64::NAN);
        validation.push(row(
            "table 2: tr(A^k) and N(k), k = 1..20",
            "table 2",
            if all_equal {
                "all 40 equal".into()
            } else {
                "some differ".into()
            },
            "0".into(),
            "exact integer arithmetic (u128, big integers beyond)",
            if all_equal {
                "agrees (exactly)".into()
            } else {
                "differs: see table 2".into()
            },
        ));
        validation.push(row(
            "topological entropy h",
            "1.0870701",
            format!("{h:.10}"),
            format!("{:+.1e}", h - 1.0870701),
            "log of the spectral radius (Collatz-Wielandt bounds)",
            verdict(h - 1.0870701, 5e-8, ""),
        ));
        validation.push(row(
            "trace recursion",
            "3,-1,3,-1",
            rep["recursion"].as_str().unwrap_or("?").into(),
            "-".into(),
            "characteristic polynomial from Newton's identities",
            if rep["recursion"].as_str().is_some_and(|s| {
                s.contains("3 tr(A^{k-1}) - tr(A^{k-2}) + 3 tr(A^{k-3}) - tr(A^{k-4})")
            }) {
                "agrees".into()
            } else {
                "differs: see the recursion".into()
            },
        ));
    }
    if let Some((_, o)) = find("symbolic")
        && let Some(j) = &o.json
    {
        let t = &j["analysis"]["transitions"];
        let rows = |m: &Value| {
            m.as_array()
                .map(|r| {
                    r.iter()
                        .map(|row| {
                            row.as_array().map_or(String::new(), |c| {
                                c.iter().map(|v| v.to_string()).collect()
                            })
                        })
                        .collect::<Vec<_>>()
                        .join(",")
                })
                .unwrap_or_default()
        };
        let (observed, covering) = (rows(&t["observed"]), rows(&t["covering"]));
        let paper = "00001,00011,11100,11111,00111";
        let method = "return map x2 = 0 (Verner 6(5), rtol 1e-9), returns labelled I1-I5 by their flange contacts; observed: transitions seen at least 3 times; covering: f(I_i) covers I_j (the paper's definition of A)";
        let diffs: Vec<String> = t["observed_differences"]
            .as_array()
            .into_iter()
            .flatten()
            .map(|d| format!("I{}->I{} seen {} times", d["from"], d["to"], d["count"]))
            .collect();
        validation.push(row(
            "transition matrix A at V = 10.125 (covering definition)",
            paper,
            covering.clone(),
            if covering == paper {
                "none".into()
            } else {
                "see symbolic-10.125.md".into()
            },
            method,
            if covering == paper {
                "agrees (exactly)".into()
            } else {
                "differs: see symbolic-10.125.md".into()
            },
        ));
        validation.push(row("transition matrix A at V = 10.125 (observed transitions)", paper, observed.clone(), if diffs.is_empty() { "none".into() } else { diffs.join("; ") }, method, if observed == paper { "agrees (exactly)".into() } else { "differs: f(I_i) overlaps a few per cent of I_j without covering it (the six boundary points are not an exact five-cycle of the computed map), so rare transitions outside A occur; with the covering definition the matrix is A".into() }));
    }
    if let Some((_, o)) = find("follow")
        && o.ok
    {
        let top = if r.follow_auto { 50.0 } else { 10.7 };
        validation.extend(follow_rows(&dir.join("follow.json"), top));
    }
    if let Some((_, o)) = find("symbolic")
        && let Some(c) = o
            .json
            .as_ref()
            .and_then(|j| j["orbits"]["search"]["counts"].as_array())
    {
        let num = |v: &Value, key: &str| v[key].as_u64().unwrap_or(0);
        let per_k: Vec<String> = c
            .iter()
            .map(|x| format!("{}/{}", num(x, "paper_found"), num(x, "paper_n")))
            .collect();
        let all = c.iter().all(|x| num(x, "paper_found") == num(x, "paper_n"));
        let worst = o.json.as_ref().map_or(String::new(), |j| {
            let orbits = j["orbits"]["search"]["orbits"].as_array();
            let max = |key: &str| {
                orbits
                    .into_iter()
                    .flatten()
                    .filter_map(|x| x[key].as_f64())
                    .fold(0.0f64, f64::max)
            };
            format!(
                "; residual <= {:.1e}, |trivial multiplier - 1| <= {:.1e}",
                max("residual"),
                max("trivial_error")
            )
        });
        validation.push(row(
            &format!(
                "periodic orbits of the flow at V = 10.125 with each itinerary of A, k = 1..{} (not computed in the paper)",
                c.len()
            ),
            "N(k) of table 2 (one orbit per itinerary if the conjugacy holds)",
            format!("found/N(k): {}", per_k.join(", ")),
            if all { "none".into() } else { "see symbolic-10.125.md section 8".into() },
            &format!("Newton on the shooting equations, one segment per return, seeded from the sampled return map; itinerary of each orbit checked{worst}"),
            if all {
                "agrees (every itinerary has its orbit)".into()
            } else {
                "differs: some itineraries of A have no orbit found; see orbits.csv for the reasons".into()
            },
        ));
    }
    for (s, o) in stages.iter().zip(outcomes) {
        if !o.ok && s.id != "hopf" {
            validation.push(row(
                &format!("stage {}", s.id),
                "-",
                "not computed".into(),
                "-".into(),
                "-",
                format!("differs: the stage failed: {}", o.error),
            ));
        }
    }
    let mut figures = Vec::new();
    for (s, o) in stages.iter().zip(outcomes) {
        if s.images.is_empty() {
            continue;
        }
        let comparison = if o.ok {
            comparison(s.id, o, dir)
        } else {
            format!("Not produced: the stage failed ({}).", o.error)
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
    let timing = Table {
        title: "Stages".into(),
        header: vec!["stage".into(), "seconds".into(), "status".into()],
        rows: stages
            .iter()
            .zip(outcomes)
            .map(|(s, o)| {
                vec![
                    s.id.into(),
                    format!("{:.1}", o.seconds),
                    if o.ok {
                        "ok".into()
                    } else {
                        format!("failed: {}", o.error)
                    },
                ]
            })
            .collect(),
    };
    Document {
        title: "Knudsen, Feldberg & True (1992) reproduced by hunting".into(),
        sections: vec![
            Section {
                title: "About this report".into(),
                blocks: vec![Block::Paragraph(format!(
                    "Generated by hunting {} from the built-in parameters (table 1 of the paper). Resolution: {} (sweeps: {} speeds, {} s transient, {} recorded maxima per speed; sections: {} points; time series: {} s after a {} s transient). Each figure lists the command that makes it alone.",
                    env!("CARGO_PKG_VERSION"),
                    if quick { "quick (smoke test)" } else { "full" },
                    r.sweep_points,
                    r.sweep_transient,
                    r.record,
                    r.section_points,
                    r.duration,
                    r.transient
                ))],
            },
            Section {
                title: "Validation against the paper".into(),
                blocks: vec![Block::Table(Table {
                    title: "Paper value, our value, difference, method and accuracy, verdict"
                        .into(),
                    header: [
                        "claim",
                        "paper",
                        "ours",
                        "difference",
                        "method / accuracy",
                        "verdict",
                    ]
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
                    rows: validation,
                })],
            },
            Section {
                title: "Figures".into(),
                blocks: figures,
            },
            Section {
                title: "Table 2: periodic orbits of the subshift".into(),
                blocks: vec![Block::Table(Table {
                    title: "tr(A^k) and prime periodic orbits N(k), computed and printed".into(),
                    header: [
                        "k",
                        "tr(A^k) ours",
                        "tr(A^k) paper",
                        "N(k) ours",
                        "N(k) paper",
                        "",
                    ]
                    .iter()
                    .map(|s| s.to_string())
                    .collect(),
                    rows: table2,
                })],
            },
            Section {
                title: "Model caveats".into(),
                blocks: vec![Block::Paragraph(caveats(find("hopf"), find("hopf-steel")))],
            },
            Section {
                title: "Run".into(),
                blocks: vec![Block::Table(timing)],
            },
        ],
    }
}

/// The attractors found by a sweep, as runs of equal classification along the speed:
/// "up: 10.00-10.05 decaying; 10.06-10.20 not periodic; ...".
fn sweep_summary(path: &Path) -> Option<String> {
    let mut rdr = csv::Reader::from_path(path).ok()?;
    let headers = rdr.headers().ok()?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let (sp, dir, class, maxima, sym) = (
        col("speed")?,
        col("direction")?,
        col("class")?,
        col("distinct_maxima")?,
        col("symmetric")?,
    );
    let mut rows: Vec<(String, f64, String)> = Vec::new();
    for rec in rdr.records().flatten() {
        let speed: f64 = rec.get(sp)?.parse().ok()?;
        let mut label = rec.get(class)?.to_string();
        if label == "periodic" {
            let k = rec.get(maxima).unwrap_or("?");
            let symmetric = match rec.get(sym) {
                Some("yes" | "true") => "symmetric",
                Some("no" | "false") => "asymmetric",
                _ => "",
            };
            label = format!("periodic {symmetric} with {k} maxima");
        }
        rows.push((rec.get(dir)?.to_string(), speed, label));
    }
    let mut parts = Vec::new();
    for d in ["up", "down"] {
        let mut r: Vec<&(String, f64, String)> = rows.iter().filter(|x| x.0 == d).collect();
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
    Some(parts.join(". "))
}

/// The comparison with the paper's text for one figure, from what the stage produced.
fn comparison(id: &str, o: &Outcome, dir: &Path) -> String {
    let text = paper_text(id, o);
    match sweep_summary(&dir.join(format!("{id}.classes.csv"))) {
        Some(ours) => format!("{text} Ours (attractor classification per speed): {ours}."),
        None => text,
    }
}

/// What the paper says about one figure, and what our stage's summary says where it is short.
fn paper_text(id: &str, o: &Outcome) -> String {
    let contacts = o.json.as_ref().and_then(|j| j["flange_contacts"].as_u64());
    match id {
        "fig05" => format!("Paper: at V = 12 m/s two new local extrema develop within one period. Ours: a periodic oscillation between the flanges with {} flange contacts in the window (the plot shows the contacts).", contacts.map_or("?".into(), |c| c.to_string())),
        "fig06" => format!("Paper: at V = 13.5 m/s the two new extrema are fully developed. Ours: {} flange contacts in the window.", contacts.map_or("?".into(), |c| c.to_string())),
        "fig10" => format!("Paper: at V = 25 m/s a symmetric oscillation with two consecutive flange contacts at each rail. Ours: {} flange contacts in the window.", contacts.map_or("?".into(), |c| c.to_string())),
        "fig04" => "Paper: chaos without periodic windows from 10.056, three bands near 10.2 m/s, explosion at 10.21, two asymmetric double-period oscillations reverse-period-doubling at 10.32, symmetric oscillation stable above 10.59 m/s.".into(),
        "fig13" => "Paper: chaos without periodic windows for 10.056 < V < 10.080 m/s.".into(),
        "fig03" => "Paper: stable solutions up to 15 m/s; the lower curve shows the new extrema developing with V.".into(),
        "fig07" => "Paper: the bifurcation to chaos at V = 13.81 m/s on the lower curve.".into(),
        "fig08" => "Paper: bifurcations at 14.33, 14.38 and 14.83 m/s; two asymmetric oscillations with two maxima each right of 14.83.".into(),
        "fig09" => "Paper: two stable asymmetric oscillations on the left, the symmetric two-maxima oscillation from 17.23 to 35.20 m/s, chaos with periodic windows on the right (a window with three maxima near 40 m/s).".into(),
        "fig11" => "Paper: disconnected stripes, asymmetry, and a kink at x1 = 9.1e-3 m, where the flange contacts the rail.".into(),
        "fig12" => "Paper: like figure 11 with thicker, longer stripes (more violent chaos), asymmetric, kinked at 9.1e-3 m.".into(),
        "lyapunov" => "Not in the paper. The largest exponent is positive where the sweeps show chaos and zero (to its error bar) on the periodic attractors; the sum of all four equals the mean divergence of the vector field (checked per speed in the CSV).".into(),
        "symbolic" => o.json.as_ref().map(orbits_text).unwrap_or_default(),
        "follow" => "Paper (section 5 and figures 3, 4, 7-9): the symmetric branch from the Hopf point at 10.050 m/s, the grazing of the flange at 10.056, pitchforks and period doublings up to 40.58 m/s, found by PATH. Ours: the branches computed by continuation with Floquet multipliers; every located point against the paper's value is in the validation table above (rows marked 'path following'), with all located points in validation.md.".into(),
        "fig14" => "Paper: the return map is close to a one-dimensional curve whose x axis splits into five intervals I1-I5 by the flange-contact sequence between returns.".into(),
        _ => String::new(),
    }
}

/// The comparison text of the periodic-orbit figure, from the `symbolic --orbits` JSON.
fn orbits_text(j: &Value) -> String {
    let search = &j["orbits"]["search"];
    let counts: Vec<String> = search["counts"]
        .as_array()
        .into_iter()
        .flatten()
        .map(|x| format!("k = {}: {} of {}", x["k"], x["paper_found"], x["paper_n"]))
        .collect();
    let found: Vec<&Value> = search["orbits"]
        .as_array()
        .into_iter()
        .flatten()
        .filter(|x| x["found"] == true)
        .collect();
    let one_unstable = found
        .iter()
        .filter(|x| x["unstable_dimension"] == 1)
        .count();
    let second = found
        .iter()
        .filter_map(|x| x["multipliers"][1]["re"].as_f64().map(f64::abs))
        .fold(0.0f64, f64::max);
    format!(
        "Not in the paper, which counts the periodic orbits of the subshift (table 2) without computing them. Ours: the orbits of the flow found per itinerary of A, {}; {one_unstable} of the {} found orbits have exactly one multiplier outside the unit circle, and the second multiplier is at most {second:.1e} in modulus (the return map is one-dimensional to that accuracy). The orbits' points are drawn on the return map of figure 14; the full list with periods, multipliers and residuals is in orbits.csv.",
        counts.join(", "),
        found.len()
    )
}

/// The validation rows of `hunting follow` (its JSON's `validation`): every multiplier
/// crossing and grazing of the paper up to `top` m/s (the followed range) matched with a
/// located point, and one row for those above it.
fn follow_rows(path: &Path, top: f64) -> Vec<Vec<String>> {
    let Some(j) = std::fs::read(path)
        .ok()
        .and_then(|b| serde_json::from_slice::<Value>(&b).ok())
    else {
        return vec![row(
            "special points of the periodic branches",
            "section 5",
            "not read".into(),
            "-".into(),
            "-",
            format!("differs: {} is missing or not JSON", path.display()),
        )];
    };
    let all: Vec<&Value> = j["validation"].as_array().into_iter().flatten().collect();
    let above: Vec<String> = all
        .iter()
        .filter_map(|r| r["paper"].as_f64())
        .filter(|&v| v > top)
        .map(|v| v.to_string())
        .collect();
    let mut rows: Vec<Vec<String>> = all
        .iter()
        .filter(|r| r["paper"].as_f64().is_some_and(|v| v <= top))
        .map(|r| {
            row(
                &format!(
                    "{} [m/s] (path following)",
                    r["event"].as_str().unwrap_or("?")
                ),
                &r["paper"].as_f64().unwrap_or(f64::NAN).to_string(),
                r["ours"]
                    .as_f64()
                    .map_or("not found".into(), |v| format!("{v:.6}")),
                r["difference"]
                    .as_f64()
                    .map_or("-".into(), |d| format!("{d:+.4}")),
                r["method"].as_str().unwrap_or(""),
                r["verdict"]
                    .as_str()
                    .unwrap_or("differs: no verdict")
                    .to_string(),
            )
        })
        .collect();
    if !above.is_empty() {
        rows.push(row(
            "special points of the periodic branches above the followed range [m/s]",
            &above.join(", "),
            "not computed".into(),
            "-".into(),
            &format!("this run follows the branches to {top} m/s only"),
            "not compared (--quick; the full run follows to 50 m/s)".into(),
        ));
    }
    rows
}

/// The model caveats, with the Hopf speed at table 1's G and at steel's G as computed.
fn caveats(paper: Option<(&Stage, &Outcome)>, steel: Option<(&Stage, &Outcome)>) -> String {
    let v = |x: Option<(&Stage, &Outcome)>| {
        x.and_then(|(_, o)| o.json.as_ref())
            .and_then(|j| j["value"].as_f64())
    };
    let change = match (v(paper), v(steel)) {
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
