//! What `hunting section` and `hunting return-map` share: the returns of one attractor at one
//! speed `V` to the model's Poincare section `x[index] = 0` (the wheelset: `x2 = 0`), recorded
//! after a transient from `--x0` (`hunting_analysis::section::poincare_section`, maxima and
//! minima of `x[measure]`), and the attractor they belong to
//! (`hunting_analysis::attractor::classify`).

use std::marker::PhantomData;
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use hunting_analysis::attractor::{Attractor, ClassifyOptions, classify};
use hunting_analysis::section::{PoincareSection, ReturnOptions, poincare_section};

use crate::model::{Laws, Loaded, ModelSpec};
use crate::model_args::ModelArgs;
use crate::options::{
    Integration, Output, OutputDefaults, Sections, Standard, Start, non_negative, positive,
};
use crate::progress::{Busy, NOTHING_WRITTEN};

/// The help of `--points`, which counts different things in the two commands.
pub trait PointsHelp: std::fmt::Debug + Clone + Send + Sync + 'static {
    /// Help of `--points`.
    const POINTS_HELP: &'static str;
}

/// `--speed`, `--points` and `--transient` of a command at one speed.
#[derive(Debug, Clone, clap::Args)]
pub struct OneSpeed<D: PointsHelp> {
    /// Speed V [m/s].
    #[arg(long, value_parser = positive)]
    pub speed: f64,
    #[arg(long, default_value_t = 2000, help = D::POINTS_HELP)]
    pub points: usize,
    /// Transient integrated before recording [s].
    #[arg(long, default_value_t = 1000.0, value_parser = non_negative, allow_hyphen_values = true)]
    pub transient: f64,
    #[arg(skip)]
    help: PhantomData<D>,
}

impl<D: PointsHelp> OneSpeed<D> {
    /// The checks before the integration: `--out` given, `--points` at least 1, the outputs
    /// writable; the output file.
    ///
    /// # Errors
    /// As described.
    pub fn check<'a, O: OutputDefaults>(&self, output: &'a Output<O>) -> Result<&'a Path> {
        let out = output.required()?;
        if self.points == 0 {
            bail!("--points must be at least 1");
        }
        output.check()?;
        Ok(out)
    }
}

/// The recorded returns of one run.
pub struct Recorded<M: ModelSpec<N>, L: Laws, const N: usize> {
    /// The model at the speed.
    pub m: Loaded<M, L, N>,
    /// The initial state.
    pub x0: [f64; N],
    /// The returns.
    pub sec: PoincareSection<N>,
    /// The wall time of the integration [s].
    pub wall: f64,
    /// The attractor of the returns.
    pub attractor: Attractor,
}

/// Records `maxima` maxima of the section measure (and the minima between them) at
/// `run.speed` after `run.transient` from `start`, showing `what` on the spinner (and naming
/// it in an error).
///
/// # Errors
/// An invalid state, parameter set or tolerance; an integration that fails.
pub fn record<M: ModelSpec<N>, L: Laws, D: PointsHelp, const N: usize>(
    (model, run, maxima): (&ModelArgs, &OneSpeed<D>, usize),
    start: &Start<Standard>,
    integration: &Integration<Sections>,
    what: &str,
) -> Result<Recorded<M, L, N>> {
    let x0 = start.state::<M, N>()?;
    let m = Loaded::<M, L, N>::new(model, Some(run.speed))?;
    let ro = ReturnOptions {
        minima: true,
        index: M::SECTION.index,
        ..ReturnOptions::paper(run.transient, maxima)
    };
    let clock = Instant::now();
    let busy = Busy::new(what, NOTHING_WRITTEN);
    let sec = poincare_section(
        &m.model,
        x0,
        integration.method,
        integration.options(),
        &ro,
        &M::contacts(),
    )
    .with_context(|| format!("{what} at V = {} m/s", run.speed))?;
    drop(busy);
    let wall = clock.elapsed().as_secs_f64();
    let attractor = classify(
        &m.model,
        &sec.returns,
        &ClassifyOptions::on_section(M::SECTION.index, M::SECTION.measure),
    );
    Ok(Recorded {
        m,
        x0,
        sec,
        wall,
        attractor,
    })
}
