//! The command-line options that several commands share, each defined once and flattened into
//! the commands' arguments (`#[command(flatten)]`): the integration ([`Integration`]), the start
//! state ([`Start`]), the output files ([`Output`]) and the plots' axes ([`PlotAxes`]), with the value parsers they use. A
//! command that needs other defaults (the sweep integrates with DOP853 at rtol 1e-8) names
//! them by a marker type implementing [`IntegrationDefaults`] or [`StartDefaults`].

use std::fmt::Debug;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Id;
use clap::builder::Resettable;
use hunting_ode::{MethodKind, Options};
use hunting_report::plot::{AxisUnits, Overlap, PlotWarning};

use crate::model::{ModelSpec, resolve_state};

/// The defaults and help of the integration options of one command.
pub trait IntegrationDefaults: Debug + Clone + Send + Sync + 'static {
    /// Method name.
    const METHOD: &'static str = "verner65";
    /// Relative tolerance, as `f64`'s `Display` writes it (a string: clap's derive keeps
    /// the text of a typed default in one static per field, shared by every `D`).
    const RTOL: &'static str = "0.000000001";
    /// Maximum number of step attempts (a string, as [`IntegrationDefaults::RTOL`]).
    const MAX_STEPS: &'static str = "50000000";
    /// The argument the options need (`symbolic` integrates only with `--speed`), or none.
    fn requires() -> Resettable<Id> {
        Resettable::Reset
    }
    /// Help of `--method`.
    const METHOD_HELP: &'static str = "Integration method";
    /// Help of `--rtol`.
    const RTOL_HELP: &'static str = "Relative tolerance";
    /// Help of `--atol`.
    const ATOL_HELP: &'static str = "Absolute tolerance [state units]";
    /// Help of `--max-steps`.
    const MAX_STEPS_HELP: &'static str = "Maximum number of step attempts";
}

/// `--method`, `--rtol`, `--atol`, `--max-steps`.
#[derive(Debug, Clone, clap::Args)]
pub struct Integration<D: IntegrationDefaults> {
    #[arg(long, default_value = D::METHOD, value_parser = parse_method, requires = D::requires(), help = D::METHOD_HELP)]
    pub method: MethodKind,
    #[arg(long, default_value = D::RTOL, value_parser = relative_tolerance, requires = D::requires(), help = D::RTOL_HELP)]
    pub rtol: f64,
    #[arg(long, default_value = "0.000000000001", value_parser = positive, requires = D::requires(), help = D::ATOL_HELP)]
    pub atol: f64,
    #[arg(long, default_value = D::MAX_STEPS, requires = D::requires(), help = D::MAX_STEPS_HELP)]
    pub max_steps: u64,
    #[arg(skip)]
    defaults: PhantomData<D>,
}

impl<D: IntegrationDefaults> Integration<D> {
    /// The step-size control of the ODE solver: the tolerances and the step limit.
    pub fn options(&self) -> Options {
        Options {
            max_steps: self.max_steps,
            ..Options::with_tol(self.rtol, self.atol)
        }
    }
}

/// The defaults and help of the start state of one command.
pub trait StartDefaults: Debug + Clone + Send + Sync + 'static {
    /// The default start: this value in the model's first coordinate (the wheelset's `x1`, the
    /// bogie's `q1`, in m), zero elsewhere.
    const FIRST: f64 = 0.001;
    /// The argument the option needs, or none.
    fn requires() -> Resettable<Id> {
        Resettable::Reset
    }
    /// Help of `--x0`.
    const HELP: &'static str = "Initial state: one number per state of the model, comma-separated (the wheelset: x1 [m], x2 [m/s], x3 [rad], x4 [rad/s]), or named coordinates `q1=0.005,dq1=0.1` (the others zero); default 0.001 m in the first coordinate, zero elsewhere";
}

/// `--x0`, read against the model's coordinates by [`Start::state`].
#[derive(Debug, Clone, clap::Args)]
pub struct Start<D: StartDefaults> {
    #[arg(long, value_name = "STATE", allow_hyphen_values = true, requires = D::requires(), help = D::HELP)]
    x0: Option<String>,
    #[arg(skip)]
    defaults: PhantomData<D>,
}

impl<D: StartDefaults> Start<D> {
    /// The start state of model `M`.
    ///
    /// # Errors
    /// A wrong count of numbers or an unknown coordinate (the message names the model's
    /// coordinates), or a value that is not a finite number.
    /// A state outside the range the model was made for is a warning, printed once
    /// ([`crate::model::warn_implausible`]).
    pub fn state<M: ModelSpec<N>, const N: usize>(&self) -> Result<[f64; N]> {
        let x = resolve_state(self.x0.as_deref(), D::FIRST, M::NAME, &M::STATE_NAMES)?;
        crate::model::warn_implausible(&M::state_plausibility(&x));
        Ok(x)
    }
}

/// The start of most commands: `x0 = (0.001, 0, 0, 0)`.
#[derive(Debug, Clone)]
pub struct Standard;
impl StartDefaults for Standard {}

/// The integration of `hunting section` and `hunting return-map`: long runs, 2e8 steps;
/// DOP853 at rtol 1e-11, the least CPU time that reaches the accuracy of the former default
/// (Verner 6(5) at 1e-9) on the work-precision diagram of one sweep speed
/// (docs/wp/wp-sweep-10.4.png).
#[derive(Debug, Clone)]
pub struct Sections;
impl IntegrationDefaults for Sections {
    const METHOD: &'static str = "dop853";
    const RTOL: &'static str = "0.00000000001";
    const MAX_STEPS: &'static str = "200000000";
    const METHOD_HELP: &'static str = "Integration method (verner65: the paper's RK 6(5)). Default `dop853` at rtol 1e-11: of all methods and tolerances the least CPU time that reaches the accuracy of the former default, Verner 6(5) at 1e-9 (worst relative error of 300 maxima of x1 at V = 10.4 m/s 2.1e-11 against 1.9e-10, in 0.76 of its time; figure docs/wp/wp-sweep-10.4.png, docs/benchmarks.md \"Work-precision\")";
}

/// Whether a command must write `--out`.
pub trait OutputDefaults: Debug + Clone + Send + Sync + 'static {
    /// `--out` is required.
    const REQUIRED: bool = true;
    /// Help of `--out`.
    const OUT_HELP: &'static str = "Output CSV";
    /// Help of `--plot`.
    const PLOT_HELP: &'static str = "Plot (.png or .svg; repeat for both)";
}

/// `--out FILE` and `--plot FILE` (repeatable).
#[derive(Debug, Clone, clap::Args)]
pub struct Output<D: OutputDefaults> {
    #[arg(long, value_name = "FILE", required = D::REQUIRED, help = D::OUT_HELP)]
    out: Option<PathBuf>,
    #[arg(long, value_name = "FILE", help = D::PLOT_HELP)]
    pub plot: Vec<PathBuf>,
    #[arg(skip)]
    defaults: PhantomData<D>,
}

impl<D: OutputDefaults> Output<D> {
    /// The output file, when given.
    pub fn out(&self) -> Option<&Path> {
        self.out.as_deref()
    }

    /// The output file of a command that requires it.
    pub fn required(&self) -> Result<&Path> {
        self.out().context("--out FILE is required")
    }

    /// Fails early for an output or plot path that cannot be written.
    pub fn check(&self) -> Result<()> {
        if let Some(p) = self.out() {
            check_writable(p)?;
        }
        for p in &self.plot {
            check_plot_path(p)?;
            check_writable(p)?;
        }
        Ok(())
    }
}

/// The worker threads of `--threads`: 0 (all cores) when not given; a request above four
/// threads per core (and at most [`hunting_analysis::sweep::MAX_THREADS`], beyond which the
/// run is refused) is cut to four per core with a warning: more threads than that only cost
/// the time of starting them.
pub fn threads(requested: Option<usize>, ctx: &mut crate::cmd::Ctx) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
    let cap = 4 * cores;
    match requested {
        None => 0,
        Some(n) if n > cap && n <= hunting_analysis::sweep::MAX_THREADS => {
            ctx.warn(format!(
                "--threads {n} is more than four per core ({cores} cores): using {cap}"
            ));
            cap
        }
        Some(n) => n,
    }
}

/// Parses a method name.
pub fn parse_method(s: &str) -> Result<MethodKind, String> {
    MethodKind::parse(s).ok_or_else(|| {
        let names: Vec<&str> = MethodKind::ALL.iter().map(|k| k.name()).collect();
        format!("unknown method '{s}'; choose one of {}", names.join(", "))
    })
}

/// Parses a strictly positive finite number.
pub fn positive(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} must be positive and finite"))
    }
}

/// Parses the relative tolerance of an integration: positive and below 1 (at 1 or above a step
/// may be wrong by as much as the solution itself).
pub fn relative_tolerance(s: &str) -> Result<f64, String> {
    let v = positive(s)?;
    if v < 1.0 {
        Ok(v)
    } else {
        Err(format!(
            "{s} must be below 1: a relative tolerance of 1 or more allows errors as large as the solution"
        ))
    }
}

/// Parses a non-negative finite number.
pub fn non_negative(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("'{s}' is not a number"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{s} must be finite and not negative"))
    }
}

/// Fails early, before any computation, for a data file or a plot that cannot be written
/// (a missing or read-only folder, a plot extension no writer knows).
///
/// # Errors
/// The first path that cannot be written, with the reason.
pub fn check_outputs<'a>(
    files: impl IntoIterator<Item = &'a Path>,
    plots: impl IntoIterator<Item = &'a Path>,
) -> Result<()> {
    for p in files {
        check_writable(p)?;
    }
    for p in plots {
        check_plot_path(p)?;
        check_writable(p)?;
    }
    Ok(())
}

/// Parses `NAME=LO:HI` (a parameter and its range) into `(NAME, LO, HI)`, with finite numbers;
/// `hint` follows the message of a text that is not of that form (e.g. ` (e.g. k2=0:1.6e5)`).
///
/// # Errors
/// The message of clap's value parser.
pub fn parse_named_range(s: &str, hint: &str) -> Result<(String, f64, f64), String> {
    let (name, range) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not NAME=LO:HI{hint}"))?;
    let (lo, hi) = range
        .split_once(':')
        .ok_or_else(|| format!("'{range}' is not a range LO:HI"))?;
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("'{t}' in '{s}' is not a finite number"))
    };
    Ok((name.trim().to_string(), num(lo)?, num(hi)?))
}

/// Fails early for a plot path whose extension no plot writer knows.
pub fn check_plot_path(p: &Path) -> Result<()> {
    let ext = p
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    if ext != "png" && ext != "svg" {
        bail!("plot file {} must end in .png or .svg", p.display());
    }
    Ok(())
}

/// Fails early when `path`'s folder does not exist or cannot be written.
pub fn check_writable(path: &Path) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if path.file_name().is_none() {
        bail!("output path {} has no file name", path.display());
    }
    if path.is_dir() {
        bail!(
            "output path {} is a folder; give a file name",
            path.display()
        );
    }
    if dir.exists() && !dir.is_dir() {
        bail!(
            "cannot write {}: {} is a file, not a folder",
            path.display(),
            dir.display()
        );
    }
    if !dir.is_dir() {
        bail!(
            "cannot write {}: the folder {} does not exist",
            path.display(),
            dir.display()
        );
    }
    let probe = dir.join(format!(".hunting-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").with_context(|| {
        format!(
            "cannot write {}: the folder {} is not writable",
            path.display(),
            dir.display()
        )
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// `--units` of the plots: how axes in metres (radians) label their values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum PlotUnits {
    /// Millimetres (milliradians) when every value shown is below 0.1 m (rad), metres otherwise.
    #[default]
    Auto,
    /// Millimetres and milliradians.
    Mm,
    /// Metres and radians.
    M,
}

/// `--overlap` of the amplitude diagrams: how an up and a down sweep are drawn where they
/// coincide and where they differ.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum PlotOverlap {
    /// Each pixel coloured by which sweeps reach it: up only, down only, or both (dark grey,
    /// "up and down" in the legend), so that the hysteresis windows stand out.
    #[default]
    Coverage,
    /// The up sweep in panels on the left, the down sweep in panels on the right, with the
    /// same y ranges.
    Split,
    /// The down sweep's pixel columns beside the up sweep's.
    Dodge,
    /// The down sweep painted over the up sweep.
    Overdraw,
}

impl PlotOverlap {
    /// The overlap rule of the report crate.
    pub fn overlap(self) -> Overlap {
        match self {
            PlotOverlap::Coverage => Overlap::Coverage,
            PlotOverlap::Split => Overlap::Split,
            PlotOverlap::Dodge => Overlap::Dodge,
            PlotOverlap::Overdraw => Overlap::Overdraw,
        }
    }
}

/// `--x-range`, `--y-range` and `--units` of every plotting command (ranges in the data's SI
/// units, or with a `mm` suffix on each bound).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PlotAxes {
    /// Horizontal range of the plots LO:HI, in SI units (m/s, m, s; `5mm` for millimetres);
    /// default the data's extent.
    #[arg(long, value_name = "LO:HI", value_parser = parse_plot_range, allow_hyphen_values = true)]
    pub x_range: Option<(f64, f64)>,
    /// Vertical range of the plots LO:HI, in SI units (m; `8.5mm` for millimetres); default:
    /// the band where the data are dense.
    #[arg(long, value_name = "LO:HI", value_parser = parse_plot_range, allow_hyphen_values = true)]
    pub y_range: Option<(f64, f64)>,
    /// Units of the axes in metres (radians): auto (mm below 0.1 m), mm, m.
    #[arg(long, value_enum, default_value_t = PlotUnits::Auto)]
    pub units: PlotUnits,
}

impl PlotAxes {
    /// The axis units of the report crate.
    pub fn axis_units(&self) -> AxisUnits {
        match self.units {
            PlotUnits::Auto => AxisUnits::Auto,
            PlotUnits::Mm => AxisUnits::Milli,
            PlotUnits::M => AxisUnits::AsGiven,
        }
    }
}

/// Parses a plot range `LO:HI`: finite numbers with LO < HI, each optionally suffixed `mm`
/// (millimetres, converted to metres) or `m`.
pub fn parse_plot_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("'{s}' is not a range LO:HI (e.g. 0.0085:0.0095 or 8.5mm:9.5mm)"))?;
    let num = |p: &str| -> Result<f64, String> {
        let p = p.trim();
        let (text, factor) = match p.strip_suffix("mm") {
            Some(t) => (t, 1e-3),
            None => (p.strip_suffix('m').unwrap_or(p), 1.0),
        };
        let v: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("'{p}' in '{s}' is not a number"))?;
        if v.is_finite() {
            Ok(v * factor)
        } else {
            Err(format!("{p} in '{s}' is not finite"))
        }
    };
    let (lo, hi) = (num(a)?, num(b)?);
    if lo < hi {
        Ok((lo, hi))
    } else {
        Err(format!("range '{s}' needs LO < HI"))
    }
}

/// Parses a per-figure plot range `FIG=LO:HI` (`hunting reproduce --y-range fig07=8.5mm:9.6mm`):
/// the figure's id and the range as given, checked by [`parse_plot_range`].
pub fn parse_figure_range(s: &str) -> Result<(String, String), String> {
    let (fig, range) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not FIG=LO:HI (e.g. fig07=8.5mm:9.6mm)"))?;
    parse_plot_range(range)?;
    Ok((fig.trim().to_string(), range.trim().to_string()))
}

/// Says each distinct warning of the plots once ([`crate::cmd::Ctx::warn`]: on stderr as
/// `warning: <plot files>: ...`, and kept for the command's JSON summary) and returns them as
/// text. `plots` holds each plot file with the warnings its drawing returned; the same figure
/// written as PNG and SVG warns once.
pub fn report_plot_warnings(
    ctx: &mut crate::cmd::Ctx,
    plots: &[(PathBuf, Vec<PlotWarning>)],
) -> Vec<String> {
    let lines = plot_warning_lines(plots);
    for line in &lines {
        ctx.warn(line.clone());
    }
    lines
}

/// The distinct warnings of the plots as text (`<plot files>: ...`), each once.
fn plot_warning_lines(plots: &[(PathBuf, Vec<PlotWarning>)]) -> Vec<String> {
    let mut seen: Vec<(String, Vec<String>)> = Vec::new();
    for (path, warnings) in plots {
        for w in warnings {
            let text = w.to_string();
            match seen.iter_mut().find(|(t, _)| *t == text) {
                Some((_, files)) => files.push(path.display().to_string()),
                None => seen.push((text, vec![path.display().to_string()])),
            }
        }
    }
    seen.into_iter()
        .map(|(text, files)| format!("{}: {text}", files.join(", ")))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plot_ranges_parse_with_and_without_units() {
        assert_eq!(parse_plot_range("10:12"), Ok((10.0, 12.0)));
        let (lo, hi) = parse_plot_range("8.5mm:9.5mm").unwrap();
        assert!((lo - 0.0085).abs() < 1e-15 && (hi - 0.0095).abs() < 1e-15);
        assert_eq!(parse_plot_range("-0.01:0.01m"), Ok((-0.01, 0.01)));
        assert!(parse_plot_range("2:1").is_err());
        assert!(parse_plot_range("1,2").is_err());
        assert!(parse_plot_range("a:2").is_err());
        assert!(parse_plot_range("inf:2").is_err());
    }

    #[test]
    fn a_warning_of_two_files_is_reported_once() {
        let w = PlotWarning::EmptyRange {
            axis: "y",
            range: (1.0, 2.0),
        };
        let plots = vec![
            (PathBuf::from("a.png"), vec![w.clone()]),
            (PathBuf::from("a.svg"), vec![w]),
        ];
        let lines = plot_warning_lines(&plots);
        assert_eq!(lines.len(), 1);
        assert!(lines[0].starts_with("a.png, a.svg: the y range (1, 2) holds no data"));
    }
}
