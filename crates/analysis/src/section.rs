//! Poincare sections, first-return maps and the flange contacts between returns.
//!
//! # The section
//! Knudsen, Feldberg & True (1992), section 4: "the Poincare sections are defined by x2 = 0 and
//! x1 assuming its maximum value". With `x2 = dx1/dt` (eq. (11)), a crossing of the hyperplane
//! `x2 = 0` from `x2 > 0` to `x2 < 0` is a local maximum of `x1` (the *upper part* of the
//! section in figures 11 and 12), a crossing from `x2 < 0` to `x2 > 0` a local minimum (the
//! *lower part*). In general the section is `x[index] = value`, and [`Extremum::Maximum`]
//! names the falling crossings, [`Extremum::Minimum`] the rising ones. The amplitude plots of
//! the paper (figures 3, 4, 7-9, 13) show `x1` at the maxima after the transient; the first
//! return map (figure 14) plots `x1` at return `n + 1` against `x1` at return `n`.
//!
//! Crossings are located by the integrator on the method's dense output (Brent's method to
//! `1e-13` in time, see [`hunting_ode::integrator`]), so a return's state carries the error of
//! the dense output, of the order of the local tolerance.
//!
//! # Cost
//! A non-terminal event does not change the steps the integrator takes, so the section is
//! screened only where its returns are needed: over the last [`ReturnOptions::max_gap`]
//! seconds of the transient (where the first recorded returns find the returns before them,
//! which start their contact words) and during the recording. Over the rest of the transient
//! only the switching surfaces are screened, which saves the section screen and search on
//! about two thirds of the steps of a 1000 s transient with 300 returns. Should the window
//! hold no return of either kind before the first recorded one, the run is redone with the
//! section screened from the start, so the output is exactly that of a run that screens
//! everywhere.
//!
//! # Flange contacts between returns
//! The flange force (eq. (8)) acts while `|x1| > delta`. The model declares the flange
//! positions as switching surfaces (surface 0: `x1 = +delta`, surface 1: `x1 = -delta` for the
//! wheelset) and the integrator reports every crossing. A [`ContactRule`] says which crossing
//! *enters* a contact and gives it a letter: for the wheelset, `R` for the rail on the side of
//! positive `x1` (entered when `x1 - delta` rises through 0) and `L` for the other (entered when
//! `x1 + delta` falls through 0).
//!
//! For each pair of consecutive returns of the same kind (maximum to maximum) a
//! [`ContactWord`] records the contacts touched between them, in three parts written
//! `start.middle.end`: the contact in progress at the first return (the wheel is beyond the
//! flange position at that maximum), the contacts entered and left strictly between the
//! returns, in time order, and the contact in progress at the second return; `-` stands for an
//! empty part, and a middle part `=` says that one contact lasted from return to return.
//! `-.L.R` reads "no contact at the first maximum, a contact at the left rail on the way, in
//! contact with the right rail at the next maximum".
//!
//! The five intervals `I1..I5` of figure 14 (text under figure 14) are defined by exactly
//! these three facts for a motion between two maxima on the positive side, with at most one
//! contact at the opposite rail in between (at the minimum of `x1`), see
//! [`ContactWord::paper_interval`]:
//!
//! | interval | contact at the first maximum | at the minimum | at the next maximum |
//! |---|---|---|---|
//! | I1 | no | no | (yes above 10.107 m/s, either below) |
//! | I2 | no | yes | yes |
//! | I3 | no | yes | no |
//! | I4 | yes | yes | either |
//! | I5 | yes | no | either |

use std::fmt;
use std::str::FromStr;

use hunting_ode::integrator::EventKind;
use hunting_ode::{
    Direction, EventRecord, Integrator, Method, MethodKind, Options, Section, Stats, StepOutcome,
    System,
};
use serde::Serialize;

use crate::AnalysisError;
use crate::error::InvalidInput;
use crate::flow::{Observer, Run, drive};

/// The most switching surfaces a [`ContactRule`] can describe.
pub const MAX_SURFACES: usize = 4;

/// The most contacts stored in the middle part of a [`ContactWord`]; further ones are counted.
pub const WORD_CAPACITY: usize = 12;

/// Which kind of extremum a return to the section is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Extremum {
    /// A falling crossing of the section (`x2` from positive to negative: `x1` at a maximum).
    Maximum,
    /// A rising crossing (`x2` from negative to positive: `x1` at a minimum).
    Minimum,
}

impl Extremum {
    /// `"max"` or `"min"`, as written in data files.
    pub fn name(self) -> &'static str {
        match self {
            Extremum::Maximum => "max",
            Extremum::Minimum => "min",
        }
    }

    /// Parses [`Extremum::name`].
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "max" => Some(Extremum::Maximum),
            "min" => Some(Extremum::Minimum),
            _ => None,
        }
    }

    fn slot(self) -> usize {
        match self {
            Extremum::Maximum => 0,
            Extremum::Minimum => 1,
        }
    }
}

/// One switching surface that marks a contact: the direction of the crossing that enters it
/// and the letter that names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContactSurface {
    /// Whether a rising crossing of the surface function enters the contact (the contact is
    /// the side where the surface function is positive); otherwise a falling one does.
    pub enter_rising: bool,
    /// The letter of the contact (an ASCII letter).
    pub symbol: u8,
}

/// Which switching-surface crossings of a system are contacts, and their letters
/// (surface `i` of the system is entry `i`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ContactRule {
    surfaces: [Option<ContactSurface>; MAX_SURFACES],
}

impl ContactRule {
    /// A rule for surfaces `0..surfaces.len()` of the system.
    ///
    /// # Errors
    /// More than [`MAX_SURFACES`] surfaces, or a symbol that is not an ASCII letter.
    pub fn new(surfaces: &[ContactSurface]) -> Result<Self, AnalysisError> {
        if surfaces.len() > MAX_SURFACES {
            return Err(InvalidInput::too_many(
                "contact surfaces",
                surfaces.len(),
                MAX_SURFACES,
                " in a contact rule",
            ));
        }
        let mut out = [None; MAX_SURFACES];
        for (i, s) in surfaces.iter().enumerate() {
            if !s.symbol.is_ascii_alphabetic() {
                return Err(InvalidInput::ContactSymbol {
                    surface: i,
                    symbol: s.symbol as char,
                }
                .into());
            }
            out[i] = Some(*s);
        }
        Ok(Self { surfaces: out })
    }

    /// The wheelset's flanges: surface 0 (`x1 - delta`) entered rising is `R` (the rail on the
    /// side of positive `x1`), surface 1 (`x1 + delta`) entered falling is `L`.
    pub fn flanges() -> Self {
        let mut surfaces = [None; MAX_SURFACES];
        surfaces[0] = Some(ContactSurface {
            enter_rising: true,
            symbol: b'R',
        });
        surfaces[1] = Some(ContactSurface {
            enter_rising: false,
            symbol: b'L',
        });
        Self { surfaces }
    }

    /// The letter of the contact entered by a crossing of surface `surface` in the given
    /// direction, or `None` when the crossing leaves a contact or is not a contact surface.
    pub fn entering(&self, surface: usize, rising: bool) -> Option<u8> {
        match self.surfaces.get(surface).copied().flatten() {
            Some(s) if s.enter_rising == rising => Some(s.symbol),
            _ => None,
        }
    }

    /// The contact the state `x` is in, if any (the first surface whose contact side holds).
    pub fn contact_at<S: System<N>, const N: usize>(
        &self,
        sys: &S,
        t: f64,
        x: &[f64; N],
    ) -> Option<u8> {
        let n = sys.surface_count().min(MAX_SURFACES);
        for i in 0..n {
            if let Some(s) = self.surfaces[i] {
                let g = sys.surface(i, t, x);
                if (s.enter_rising && g > 0.0) || (!s.enter_rising && g < 0.0) {
                    return Some(s.symbol);
                }
            }
        }
        None
    }
}

/// The flange contacts between two consecutive returns of the same kind (module docs).
///
/// Displayed and parsed as `start.middle.end` with `-` for an empty part, e.g. `R.L.-`; a
/// middle part `=` (`R.=.R`) says that one contact lasted from the first return to the
/// second (as opposed to `R.-.R`: left and entered again). When more than [`WORD_CAPACITY`]
/// contacts happened in between, the middle part ends in `+k` with the number `k` not
/// stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ContactWord {
    start: u8,
    end: u8,
    end_entered: bool,
    len: u8,
    dropped: u16,
    middle: [u8; WORD_CAPACITY],
}

impl Default for ContactWord {
    fn default() -> Self {
        Self::empty()
    }
}

impl ContactWord {
    /// No contact at all.
    pub const fn empty() -> Self {
        Self {
            start: 0,
            end: 0,
            end_entered: false,
            len: 0,
            dropped: 0,
            middle: [0; WORD_CAPACITY],
        }
    }

    /// The contact in progress at the first return.
    pub fn start(&self) -> Option<u8> {
        (self.start != 0).then_some(self.start)
    }

    /// The contact in progress at the second return.
    pub fn end(&self) -> Option<u8> {
        (self.end != 0).then_some(self.end)
    }

    /// The contacts entered and left between the returns (the stored ones), in time order.
    pub fn middle(&self) -> &[u8] {
        &self.middle[..self.len as usize]
    }

    /// Middle contacts beyond [`WORD_CAPACITY`] that were counted but not stored.
    pub fn dropped(&self) -> usize {
        self.dropped as usize
    }

    /// How many contacts with letter `symbol` were *entered* between the two returns (each
    /// contact is counted in exactly one word of a sequence of consecutive returns).
    pub fn entries_of(&self, symbol: u8) -> usize {
        self.middle().iter().filter(|&&c| c == symbol).count()
            + usize::from(self.end_entered && self.end == symbol)
    }

    /// All contacts entered between the two returns, including the dropped ones.
    pub fn entries(&self) -> usize {
        self.len as usize + self.dropped as usize + usize::from(self.end_entered)
    }

    /// The interval `I1..I5` of figure 14 (1..=5) for a motion between two maxima at the rail
    /// `max_rail`, with the minimum at `min_rail` (module docs); `None` when the word has
    /// another shape (a contact with `max_rail` between the maxima, more than one middle
    /// contact, letters of other rails).
    pub fn paper_interval(&self, max_rail: u8, min_rail: u8) -> Option<u8> {
        let side_ok = |c: u8| c == 0 || c == max_rail;
        if !side_ok(self.start) || !side_ok(self.end) || self.dropped > 0 {
            return None;
        }
        let at_min = match self.middle() {
            [] => false,
            [c] if *c == min_rail => true,
            _ => return None,
        };
        let (s, e) = (self.start != 0, self.end != 0);
        Some(match (s, at_min, e) {
            (false, false, _) => 1,
            (false, true, true) => 2,
            (false, true, false) => 3,
            (true, true, _) => 4,
            (true, false, _) => 5,
        })
    }
}

impl fmt::Display for ContactWord {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use fmt::Write as _;
        let letter = |c: u8| if c == 0 { '-' } else { c as char };
        f.write_char(letter(self.start))?;
        f.write_char('.')?;
        if self.end != 0 && !self.end_entered {
            // One contact lasting from the first return to the second.
            f.write_char('=')?;
        } else if self.len == 0 && self.dropped == 0 {
            f.write_char('-')?;
        }
        for &c in self.middle() {
            f.write_char(c as char)?;
        }
        if self.dropped > 0 {
            write!(f, "+{}", self.dropped)?;
        }
        f.write_char('.')?;
        f.write_char(letter(self.end))
    }
}

/// A text that is not the display form of a [`ContactWord`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("'{text}' is not a contact word (start.middle.end, e.g. R.L.-)")]
pub struct ParseContactWordError {
    /// The text.
    pub text: String,
}

impl FromStr for ContactWord {
    type Err = ParseContactWordError;

    /// Parses the display form (the inverse of `Display`).
    fn from_str(s: &str) -> Result<Self, ParseContactWordError> {
        let bad = || ParseContactWordError {
            text: s.to_string(),
        };
        let mut parts = s.split('.');
        let (a, m, b) = match (parts.next(), parts.next(), parts.next(), parts.next()) {
            (Some(a), Some(m), Some(b), None) => (a, m, b),
            _ => return Err(bad()),
        };
        let one = |p: &str| -> Result<u8, ParseContactWordError> {
            match p.as_bytes() {
                [b'-'] => Ok(0),
                [c] if c.is_ascii_alphabetic() => Ok(*c),
                _ => Err(bad()),
            }
        };
        let mut w = ContactWord::empty();
        w.start = one(a)?;
        w.end = one(b)?;
        if m.is_empty() {
            return Err(bad());
        }
        if m == "=" {
            if w.end == 0 || w.start != w.end {
                return Err(bad());
            }
            return Ok(w);
        }
        if m != "-" {
            let (letters, dropped) = match m.split_once('+') {
                Some((l, d)) => (l, d.parse::<u16>().map_err(|_| bad())?),
                None => (m, 0),
            };
            if letters.len() > WORD_CAPACITY || !letters.bytes().all(|c| c.is_ascii_alphabetic()) {
                return Err(bad());
            }
            for c in letters.bytes() {
                w.middle[w.len as usize] = c;
                w.len += 1;
            }
            w.dropped = dropped;
        }
        w.end_entered = w.end != 0;
        Ok(w)
    }
}

/// Builds the word of the interval since the last return of one kind.
#[derive(Debug, Clone, Copy)]
struct WordBuilder {
    word: ContactWord,
    started: bool,
}

impl WordBuilder {
    const fn new() -> Self {
        Self {
            word: ContactWord::empty(),
            started: false,
        }
    }

    fn begin(&mut self, contact: Option<u8>) {
        self.word = ContactWord::empty();
        self.word.start = contact.unwrap_or(0);
        self.started = true;
    }

    fn enter(&mut self, symbol: u8) {
        let w = &mut self.word;
        if (w.len as usize) < WORD_CAPACITY && w.dropped == 0 {
            w.middle[w.len as usize] = symbol;
            w.len += 1;
        } else {
            w.dropped = w.dropped.saturating_add(1);
        }
    }

    /// Closes the word at a return whose contact state is `contact`.
    fn finish(&mut self, contact: Option<u8>) -> ContactWord {
        let mut w = self.word;
        if let Some(c) = contact {
            w.end = c;
            // The contact in progress now was the last one entered, unless it lasted since
            // the first return (no entries at all).
            if w.dropped > 0 {
                w.dropped -= 1;
            } else if w.len > 0 && w.middle[w.len as usize - 1] == c {
                w.len -= 1;
                w.middle[w.len as usize] = 0;
            }
            w.end_entered = !(w.start == c && self.word.len == 0 && self.word.dropped == 0);
        }
        w
    }
}

/// One recorded return to the section.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Return<const N: usize> {
    /// Index among the recorded returns of the same kind (0 for the first after the
    /// transient).
    pub index: usize,
    /// Maximum (falling crossing) or minimum (rising crossing).
    pub extremum: Extremum,
    /// Time of the crossing (s), counted from the start of the integration.
    pub t: f64,
    /// State at the crossing.
    pub x: [f64; N],
    /// Contacts since the previous return of the same kind (also during the transient); for
    /// the very first return of a run there is no previous one and the word is empty with the
    /// end contact set.
    pub contacts: ContactWord,
}

/// What to record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReturnOptions {
    /// Component of the state that defines the section `x[index] = value` (1: the paper's
    /// `x2`).
    pub index: usize,
    /// Level of the section.
    pub value: f64,
    /// Time integrated before recording starts (s).
    pub transient: f64,
    /// Number of maxima to record; the run stops at the last one.
    pub maxima: usize,
    /// Also report the minima crossed up to the last recorded maximum.
    pub minima: bool,
    /// Give up when no crossing of the section happened for this long (s): the motion has
    /// settled on an equilibrium or drifts away.
    pub max_gap: f64,
}

impl ReturnOptions {
    /// The paper's section `x2 = 0` with the given transient and number of maxima, minima
    /// off, and a 60 s gap limit (about 37 periods of the hunting motion at the Hopf speed).
    pub fn paper(transient: f64, maxima: usize) -> Self {
        Self {
            index: 1,
            value: 0.0,
            transient,
            maxima,
            minima: false,
            max_gap: 60.0,
        }
    }

    /// Checks the options against the state dimension `n`.
    ///
    /// # Errors
    /// An index outside the state, non-finite values, a negative transient, a non-positive
    /// gap limit, zero maxima.
    pub fn validate(&self, n: usize) -> Result<(), AnalysisError> {
        if self.index >= n {
            return Err(InvalidInput::SectionComponent {
                index: self.index,
                dim: n,
            }
            .into());
        }
        if !self.value.is_finite() {
            return Err(InvalidInput::value(
                "section level",
                self.value,
                "",
                "finite",
            ));
        }
        InvalidInput::require(
            self.transient.is_finite() && self.transient >= 0.0,
            "transient",
            self.transient,
            " s",
            "finite and not negative",
        )?;
        InvalidInput::require(
            self.max_gap.is_finite() && self.max_gap > 0.0,
            "gap limit",
            self.max_gap,
            " s",
            "positive",
        )?;
        if self.maxima == 0 {
            return Err(InvalidInput::too_few("returns to record", 0, 1, ""));
        }
        Ok(())
    }
}

/// Why a [`collect_returns`] run ended.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "stop")]
pub enum ReturnStop {
    /// All requested maxima were recorded.
    Complete,
    /// No crossing of the section for [`ReturnOptions::max_gap`] seconds, ending at `t`.
    NoReturn {
        /// Time at which the run gave up (s).
        t: f64,
    },
}

/// The outcome of a [`collect_returns`] run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReturnRun<const N: usize> {
    /// Why it ended.
    pub stop: ReturnStop,
    /// The state at the last recorded maximum (or at the end, when it stopped otherwise): the
    /// state a continuation in the parameter starts from.
    pub final_state: [f64; N],
    /// Time of [`ReturnRun::final_state`] (s).
    pub t_final: f64,
    /// Maxima recorded.
    pub maxima: usize,
    /// Minima reported.
    pub minima: usize,
    /// Integration counters.
    pub stats: Stats,
}

/// Integrates `sys` from `x0` at `t = 0` with `method`, skips `ro.transient` seconds and then
/// passes every return to the section to `on_return` (maxima, and minima when asked), in time
/// order, until `ro.maxima` maxima have been recorded. Contact words use `rule`.
///
/// Nothing is allocated per return; `on_return` decides what to keep.
///
/// # Errors
/// Invalid options, a non-finite initial state, an integration failure.
pub fn collect_returns<S: System<N>, F: FnMut(&Return<N>), const N: usize>(
    sys: &S,
    x0: [f64; N],
    method: MethodKind,
    opts: Options,
    ro: &ReturnOptions,
    rule: &ContactRule,
    on_return: F,
) -> Result<ReturnRun<N>, AnalysisError> {
    ro.validate(N)?;
    let mut on_return = on_return;
    // The section is screened only over the last `max_gap` seconds of the transient (module
    // docs, "Cost"); when that window holds no return of some kind, the words of the first
    // recorded returns would lack their start, and the run is redone with the section
    // screened from t = 0.
    let screen_from = (ro.transient - ro.max_gap).max(0.0);
    for from in [screen_from, 0.0] {
        let collect = Collect::new(sys, ro, rule, &mut on_return, from);
        if let Some(run) = run_once(collect, x0, method, opts)? {
            return Ok(run);
        }
    }
    Err(AnalysisError::Internal {
        what: "section run found no start with the section screened from t = 0",
    })
}

/// One section run from `x0` at `t = 0`, observed by `collect` (its section screened from
/// `collect.screen_from` on, module docs, "Cost"); `None` when a return at or after the
/// transient finds no earlier return of some kind in the screened window while
/// `screen_from > 0` (nothing has been passed to `on_return` then).
fn run_once<S: System<N>, F: FnMut(&Return<N>), const N: usize>(
    collect: Collect<'_, S, F, N>,
    x0: [f64; N],
    method: MethodKind,
    opts: Options,
) -> Result<Option<ReturnRun<N>>, AnalysisError> {
    let section = Section {
        index: collect.ro.index,
        value: collect.ro.value,
        direction: Direction::Both,
        terminal: false,
    };
    let run = Run {
        sys: collect.sys,
        t0: 0.0,
        x0,
        opts,
        events: &section,
    };
    drive(method, run, collect)
}

/// The observer of a section run: the words between the returns, the returns passed on, and
/// when to stop.
struct Collect<'a, S, F, const N: usize> {
    sys: &'a S,
    ro: &'a ReturnOptions,
    rule: &'a ContactRule,
    on_return: &'a mut F,
    /// The section is screened from this time on.
    screen_from: f64,
    /// The words since the last maximum and the last minimum.
    builders: [WordBuilder; 2],
    /// Maxima and minima passed on.
    counts: [usize; 2],
    /// Time of the last crossing of the section.
    last_cross: f64,
    /// Time and state of the last maximum passed on.
    last_max: Option<(f64, [f64; N])>,
    /// The first recorded return found no earlier return of some kind (`run_once`).
    unstarted: bool,
    /// Whether the first recorded return has been checked for its words' starts.
    checked: bool,
    /// Why the run stopped, once it has.
    stop: Option<ReturnStop>,
}

impl<'a, S: System<N>, F: FnMut(&Return<N>), const N: usize> Collect<'a, S, F, N> {
    /// The observer of a run of `ro` with contact words by `rule`, passing the returns to
    /// `on_return`, with the section screened from `screen_from` on.
    fn new(
        sys: &'a S,
        ro: &'a ReturnOptions,
        rule: &'a ContactRule,
        on_return: &'a mut F,
        screen_from: f64,
    ) -> Self {
        Self {
            sys,
            ro,
            rule,
            on_return,
            screen_from,
            builders: [WordBuilder::new(), WordBuilder::new()],
            counts: [0; 2],
            last_cross: 0.0,
            last_max: None,
            unstarted: false,
            checked: screen_from <= 0.0,
            stop: None,
        }
    }

    /// A crossing of the section.
    fn on_section(&mut self, e: &EventRecord<N, ()>) {
        let ext = if e.rising {
            Extremum::Minimum
        } else {
            Extremum::Maximum
        };
        let k = ext.slot();
        self.last_cross = e.t;
        if self.counts[0] >= self.ro.maxima || self.unstarted {
            return;
        }
        let transient = self.ro.transient;
        if !self.checked && e.t >= transient {
            // The first return of the recording: both words need an earlier return.
            self.checked = true;
            if !(self.builders[0].started && self.builders[1].started) {
                self.unstarted = true;
                return;
            }
        }
        let contact = self.rule.contact_at(self.sys, e.t, &e.x);
        let word = if self.builders[k].started {
            self.builders[k].finish(contact)
        } else {
            let mut w = ContactWord::empty();
            w.end = contact.unwrap_or(0);
            w
        };
        self.builders[k].begin(contact);
        if e.t >= transient && (ext == Extremum::Maximum || self.ro.minima) {
            (self.on_return)(&Return {
                index: self.counts[k],
                extremum: ext,
                t: e.t,
                x: e.x,
                contacts: word,
            });
            self.counts[k] += 1;
            if ext == Extremum::Maximum {
                self.last_max = Some((e.t, e.x));
            }
        }
    }

    /// The end of the window in which the next return must come.
    fn horizon(&self) -> f64 {
        self.ro.transient.max(self.last_cross) + self.ro.max_gap
    }
}

impl<S: System<N>, F: FnMut(&Return<N>), const N: usize> Observer<N, ()> for Collect<'_, S, F, N> {
    type Output = Option<ReturnRun<N>>;

    fn target(&mut self, _t: f64) -> Result<Option<f64>, AnalysisError> {
        Ok((self.stop.is_none() && !self.unstarted).then(|| self.horizon()))
    }

    /// Before `screen_from` the section is not screened (the trajectory is the same: a
    /// non-terminal event does not change the steps).
    fn screens(&self, t: f64) -> bool {
        t >= self.screen_from
    }

    fn on_event(&mut self, e: &EventRecord<N, ()>) {
        match e.kind {
            EventKind::Surface(i) => {
                if let Some(c) = self.rule.entering(i, e.rising) {
                    self.builders[0].enter(c);
                    self.builders[1].enter(c);
                }
            }
            EventKind::User(()) => self.on_section(e),
        }
    }

    fn on_step<Sys: System<N>, M: Method<N>>(
        &mut self,
        it: &mut Integrator<Sys, M, N>,
        outcome: &StepOutcome<N, ()>,
    ) -> Result<(), AnalysisError> {
        if self.counts[0] >= self.ro.maxima {
            self.stop = Some(ReturnStop::Complete);
        } else if matches!(outcome, StepOutcome::Reached) && it.t() >= self.horizon() {
            self.stop = Some(ReturnStop::NoReturn { t: it.t() });
        }
        Ok(())
    }

    fn finish<Sys: System<N>, M: Method<N>>(
        self,
        it: &Integrator<Sys, M, N>,
    ) -> Result<Option<ReturnRun<N>>, AnalysisError> {
        // The run stops with a reason unless the first recorded return was unstarted.
        let (false, Some(stop)) = (self.unstarted, self.stop) else {
            return Ok(None);
        };
        let (t_final, final_state) = match stop {
            ReturnStop::Complete => self.last_max.unwrap_or((it.t(), *it.x())),
            ReturnStop::NoReturn { .. } => (it.t(), *it.x()),
        };
        Ok(Some(ReturnRun {
            stop,
            final_state,
            t_final,
            maxima: self.counts[0],
            minima: self.counts[1],
            stats: it.stats(),
        }))
    }
}

/// A Poincare section: the recorded returns with the run's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct PoincareSection<const N: usize> {
    /// The returns in time order (maxima and, when asked, minima interleaved).
    pub returns: Vec<Return<N>>,
    /// How the run ended.
    pub run: ReturnRun<N>,
}

impl<const N: usize> PoincareSection<N> {
    /// The returns of one kind, in time order.
    pub fn of(&self, ext: Extremum) -> impl Iterator<Item = &Return<N>> {
        self.returns.iter().filter(move |r| r.extremum == ext)
    }
}

/// Records a Poincare section: [`collect_returns`] into a vector.
///
/// # Errors
/// As [`collect_returns`].
pub fn poincare_section<S: System<N>, const N: usize>(
    sys: &S,
    x0: [f64; N],
    method: MethodKind,
    opts: Options,
    ro: &ReturnOptions,
    rule: &ContactRule,
) -> Result<PoincareSection<N>, AnalysisError> {
    // Reserved up to a bound: the count is the user's, and the returns come one integration
    // at a time (a huge count is a long run, not an allocation failure at the start).
    let expected = ro.maxima.saturating_mul(if ro.minima { 2 } else { 1 });
    let mut returns = Vec::with_capacity(expected.min(1 << 16) + 1);
    let run = collect_returns(sys, x0, method, opts, ro, rule, |r| returns.push(*r))?;
    Ok(PoincareSection { returns, run })
}

/// One point of a first return map: component `measure` of the state at maximum `n` and at
/// maximum `n + 1`, with the contacts on the way.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReturnPair {
    /// Index `n` of the first return.
    pub n: usize,
    /// Time of return `n` (s).
    pub t_n: f64,
    /// The measured component at return `n`.
    pub x_n: f64,
    /// The measured component at return `n + 1`.
    pub x_next: f64,
    /// Contacts between the two returns.
    pub contacts: ContactWord,
}

/// The first return map of component `measure` over consecutive maxima of `section`.
pub fn return_map<const N: usize>(section: &PoincareSection<N>, measure: usize) -> Vec<ReturnPair> {
    let maxima: Vec<&Return<N>> = section.of(Extremum::Maximum).collect();
    maxima
        .windows(2)
        .map(|w| ReturnPair {
            n: w[0].index,
            t_n: w[0].t,
            x_n: w[0].x[measure.min(N - 1)],
            x_next: w[1].x[measure.min(N - 1)],
            contacts: w[1].contacts,
        })
        .collect()
}

/// The 5 x 5 matrix of observed transitions between the intervals of figure 14: entry
/// `[i][j]` counts consecutive pairs whose first lies in `I(i+1)` and second in `I(j+1)`
/// (pairs without an interval label are skipped). Compare with the transition matrix `A` of
/// section 6 of the paper.
pub fn interval_transitions(pairs: &[ReturnPair], max_rail: u8, min_rail: u8) -> [[u64; 5]; 5] {
    let mut a = [[0u64; 5]; 5];
    for w in pairs.windows(2) {
        if let (Some(i), Some(j)) = (
            w[0].contacts.paper_interval(max_rail, min_rail),
            w[1].contacts.paper_interval(max_rail, min_rail),
        ) {
            a[i as usize - 1][j as usize - 1] += 1;
        }
    }
    a
}

#[cfg(test)]
mod tests;
