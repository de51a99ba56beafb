//! The reproduction of the paper as data: the pipeline is a list of [`Stage`]s, each one a
//! `hunting` command line (so that every figure comes with the command that makes it alone)
//! at one of two [`Resolution`]s; the caller runs the stages (the command-line program runs
//! them in process) and hands back one typed [`StageRun`] per stage, from which [`document`]
//! assembles the report (`index.html`, `report.md`) with the validation table.

mod document;
mod figures;

use hunting_analysis::equilibrium::HopfPoint;
use hunting_analysis::symbolic::SymbolicReport;

pub use document::document;

use crate::special_points::PaperRow;
use crate::symbolic::FlowRun;

/// One stage of the pipeline.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    /// Identifier, e.g. `"fig04"` (also the stem of its files).
    pub id: &'static str,
    /// Caption.
    pub title: String,
    /// The arguments of the `hunting` command that runs it.
    pub args: Vec<String>,
    /// Image files it writes.
    pub images: Vec<String>,
    /// Data files it writes.
    pub data: Vec<String>,
}

/// What a stage produced, typed by the command that ran it.
#[derive(Debug)]
pub enum StageOutput {
    /// `hunting hopf`: the Hopf point of the trivial solution.
    Hopf(HopfPoint),
    /// `hunting symbolic` with a matrix: its traces, orbit counts, recursion and entropy.
    Table(SymbolicReport),
    /// `hunting simulate`: the flange contacts in the recorded window.
    TimeSeries {
        /// Flange contacts.
        flange_contacts: usize,
    },
    /// `hunting symbolic --speed V`: the symbolic dynamics read off the return map.
    Symbolic(Box<FlowRun>),
    /// `hunting follow`: the special points matched with the paper's.
    Follow(Vec<PaperRow>),
    /// `hunting sweep`: the attractor class at every speed.
    Sweep(Vec<SweepPoint>),
    /// A command whose results are its files (sections, the return map, Lyapunov).
    Files,
}

/// One speed of a sweep, as the report summarises it.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// `up` or `down`.
    pub direction: &'static str,
    /// V (m/s).
    pub speed: f64,
    /// The attractor class (`periodic`, `not-periodic`, ...; `failed` without one).
    pub class: &'static str,
    /// Distinct maxima per period of a periodic attractor.
    pub distinct_maxima: Option<usize>,
    /// Whether the attractor is symmetric (periodic and not periodic ones).
    pub symmetric: Option<bool>,
}

/// The run of one stage.
#[derive(Debug)]
pub struct StageRun {
    /// Wall time (s).
    pub seconds: f64,
    /// What it produced, or the error message.
    pub result: Result<StageOutput, String>,
}

impl StageRun {
    /// Whether the stage succeeded.
    pub fn ok(&self) -> bool {
        self.result.is_ok()
    }

    /// The error message of a failed stage (empty when it succeeded).
    pub fn error(&self) -> &str {
        self.result.as_ref().err().map_or("", String::as_str)
    }

    fn output(&self) -> Option<&StageOutput> {
        self.result.as_ref().ok()
    }
}

fn stage(id: &'static str, title: &str, args: &str, images: &[&str], data: &[&str]) -> Stage {
    Stage {
        id,
        title: title.to_string(),
        args: args.split_whitespace().map(str::to_string).collect(),
        images: images.iter().map(|s| s.to_string()).collect(),
        data: data.iter().map(|s| s.to_string()).collect(),
    }
}

/// Resolutions of the two pipelines.
pub struct Resolution {
    /// Recorded time of the time series (s).
    pub duration: f64,
    /// Transient of the time series (s).
    pub transient: f64,
    /// Speeds per sweep.
    pub sweep_points: usize,
    /// Transient per speed of the sweeps, sections and Lyapunov scans (s).
    pub sweep_transient: f64,
    /// Maxima recorded per speed.
    pub record: usize,
    /// Points of the Poincare sections and the return map.
    pub section_points: usize,
    /// Speeds of the Lyapunov scan.
    pub lyap_points: usize,
    /// Averaging time of the Lyapunov exponents (s).
    pub lyap_duration: f64,
    /// Return pairs of the symbolic analysis at 10.125 m/s.
    pub symbolic_points: usize,
    /// Longest itinerary of the periodic-orbit search.
    pub orbit_length: usize,
    /// The whole automatic diagram to 50 m/s (else the branches from the Hopf point to
    /// 10.7 m/s, switching at their pitchforks, without seeds).
    pub follow_auto: bool,
}

/// The full report.
pub const FULL: Resolution = Resolution {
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

/// The smoke test (well under two minutes on two cores).
pub const QUICK: Resolution = Resolution {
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

/// A time series (figures 5, 6, 10).
fn time_series_stage(r: &Resolution, id: &'static str, v: f64, fig: &str) -> Stage {
    stage(
        id,
        &format!("Figure {fig}: lateral oscillation x1(t) at V = {v} m/s"),
        &format!(
            "simulate --speed {v} --transient {} --duration {} --every 0.002 --method verner65 --rtol 1e-9 --out {id}.csv --plot {id}.png --plot {id}.svg --json",
            r.transient, r.duration
        ),
        &[&format!("{id}.png"), &format!("{id}.svg")],
        &[&format!("{id}.csv")],
    )
}

/// An amplitude diagram (figures 3, 4, 7-9, 13).
fn sweep_stage(r: &Resolution, id: &'static str, a: f64, b: f64, fig: &str, dir: &str) -> Stage {
    stage(
        id,
        &format!("Figure {fig}: amplitude diagram, maxima of x1 at x2 = 0, {a} < V < {b} m/s"),
        &format!(
            "sweep --speed {a}:{b} --points {} --transient {} --record {} --direction {dir} --out {id}.csv --classes {id}.classes.csv --plot {id}.png --plot {id}.svg --quiet --restart",
            r.sweep_points, r.sweep_transient, r.record
        ),
        &[&format!("{id}.png"), &format!("{id}.svg")],
        &[&format!("{id}.csv"), &format!("{id}.classes.csv")],
    )
}

/// A Poincare section (figures 11, 12).
fn section_stage(r: &Resolution, id: &'static str, v: f64, fig: &str) -> Stage {
    stage(
        id,
        &format!("Figure {fig}: Poincare section x2 = 0 of the chaotic attractor at V = {v} m/s"),
        &format!(
            "section --speed {v} --points {} --transient {} --method verner65 --rtol 1e-9 --out {id}.csv --plot {id}.png --plot {id}.svg",
            r.section_points, r.sweep_transient
        ),
        &[&format!("{id}.png"), &format!("{id}.svg")],
        &[&format!("{id}.csv")],
    )
}

/// The stages of the report at resolution `r`, in the order they run.
pub fn stages(r: &Resolution) -> Vec<Stage> {
    vec![
        stage(
            "hopf",
            "Hopf point of the trivial solution",
            "hopf --json",
            &[],
            &[],
        ),
        stage(
            "hopf-steel",
            "Hopf point with the shear modulus of steel (model caveat)",
            "hopf --set G=8.08e10 --json",
            &[],
            &[],
        ),
        stage(
            "table2",
            "Table 2",
            "symbolic --up-to 20 --csv table2.csv --json",
            &[],
            &["table2.csv"],
        ),
        time_series_stage(r, "fig05", 12.0, "5"),
        time_series_stage(r, "fig06", 13.5, "6"),
        time_series_stage(r, "fig10", 25.0, "10"),
        sweep_stage(r, "fig04", 10.0, 10.7, "4", "both"),
        sweep_stage(r, "fig13", 10.05, 10.08, "13", "up"),
        sweep_stage(r, "fig03", 9.0, 15.0, "3", "both"),
        sweep_stage(r, "fig07", 13.5, 14.2, "7", "both"),
        sweep_stage(r, "fig08", 14.1, 14.9, "8", "both"),
        sweep_stage(r, "fig09", 15.0, 50.0, "9", "both"),
        section_stage(r, "fig11", 37.0, "11"),
        section_stage(r, "fig12", 45.0, "12"),
    ]
    .into_iter()
    .chain(return_map_stages(r))
    .collect()
}

/// The return map, its symbolic dynamics, the path following and the Lyapunov scan.
fn return_map_stages(r: &Resolution) -> Vec<Stage> {
    vec![
        stage(
            "fig14",
            "Figure 14: first return map of x1 at V = 10.125 m/s, coloured by the flange contacts between returns",
            &format!(
                "return-map --speed 10.125 --points {} --transient {} --method verner65 --rtol 1e-9 --out fig14.csv --plot fig14.png --plot fig14.svg",
                r.section_points, r.sweep_transient
            ),
            &["fig14.png", "fig14.svg"],
            &["fig14.csv"],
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
        ),
        stage(
            "follow",
            "Path following (the paper's PATH): periodic branches from the Hopf point, stable solid, unstable dashed, with the located bifurcation points",
            if r.follow_auto {
                "follow --auto --to 50 --method verner65 --rtol 1e-11 --out follow.json --plot follow.png --validation validation.md"
            } else {
                "follow --auto --to 10.7 --seeds none --gap-spacing 0 --method verner65 --rtol 1e-11 --out follow.json --plot follow.png --validation validation.md"
            },
            &["follow.png"],
            &["follow.json", "validation.md"],
        ),
        stage(
            "lyapunov",
            "Beyond the paper: Lyapunov exponents against speed (the two largest, with error bars from independent segments)",
            &format!(
                "lyapunov --speed 10:50 --points {} --transient {} --align {} --duration {} --segments 5 --method verner65 --rtol 1e-9 --out lyapunov.csv --plot lyapunov.png --quiet",
                r.lyap_points,
                r.sweep_transient,
                0.1 * r.lyap_duration,
                r.lyap_duration
            ),
            &["lyapunov.png"],
            &["lyapunov.csv"],
        ),
    ]
}
