//! Section 7 of the symbolic-dynamics report: the differences from the paper explained in
//! sentences generated from the computed numbers (the matrix: covering against meeting; the
//! slopes and their turning points at the grazing borders, where the map changes by a term of
//! order `u^(3/2)`; the expansion conditions against the expansion along the orbit; the
//! entropy bounds `log rho(covering) <= h_top <= log rho(observed)`).

use std::fmt::Write as _;

use hunting_analysis::symbolic_flow::{FlowSymbolics, SlopeFit};

use super::markdown::e;

/// What changes at the border `I_k | I_{k+1}` (k = 1..4): the contact that appears or
/// disappears there, so that the motion grazes a flange at the border.
const BORDER_GRAZING: [&str; 4] = [
    "the motion grazes the left flange (x1 = -delta) at the minimum between the returns",
    "the next maximum grazes the right flange (x1_{n+1} = delta)",
    "the first maximum grazes the right flange (x1_n = delta)",
    "the motion grazes the left flange at the minimum between the returns",
];

pub(super) fn explain_matrix(r: &FlowSymbolics) -> String {
    let mut s = String::new();
    let t = &r.transitions;
    if t.observed_equals_paper && t.covering_equals_paper {
        return "**Matrix.** The observed and the covering matrices both equal the paper's A."
            .into();
    }
    let _ = write!(
        s,
        "**Matrix.** The paper's A_ij = 1 means that f(I_i) *covers* I_j; a transition observed along \
         an orbit only shows that f(I_i) *meets* I_j. The two agree when f maps boundary points \
         onto boundary points (section 2 above). The covering matrix {} the paper's.",
        if t.covering_equals_paper {
            "equals"
        } else {
            "differs from"
        }
    );
    for d in &t.observed_differences {
        let (from, to, count, cover) = (d.from, d.to, d.count, 100.0 * d.coverage);
        let _ = if d.paper == 0 {
            write!(
                s,
                " The transition I{from} -> I{to} is seen {count} times although A excludes it: \
                 the image of I{from} overlaps {cover:.1} % of I{to} without covering it."
            )
        } else {
            write!(
                s,
                " The transition I{from} -> I{to} of A is seen only {count} times (f(I{from}) \
                 covers {cover:.1} % of I{to})."
            )
        };
    }
    let narrowest = r
        .partition
        .intervals
        .iter()
        .map(|iv| iv.width())
        .fold(f64::INFINITY, f64::min);
    let misses: Vec<String> = r
        .boundary_images
        .iter()
        .filter(|b| b.miss.abs() > r.options.cover_tolerance * narrowest)
        .map(|b| {
            format!(
                "f(b{}) misses b{} by {:+.3} µm",
                b.k,
                b.target,
                b.miss * 1e6
            )
        })
        .collect();
    if !misses.is_empty() {
        let _ = write!(
            s,
            " The boundary points are not an exact cycle: {} (more than {} % of the narrowest \
             interval); the partition by contact words is therefore not a Markov partition of the \
             computed map, and the paper's A is its covering part.",
            misses.join(", "),
            100.0 * r.options.cover_tolerance
        );
    }
    s
}

fn border_of(sl: &SlopeFit, left_end: bool) -> Option<usize> {
    // Border index k (1..=4) of I_k | I_{k+1} at this end of interval `sl.interval`.
    let i = sl.interval as usize;
    if left_end {
        (i >= 2).then(|| i - 1)
    } else {
        (i <= 4).then_some(i)
    }
}

/// The names `I1 .. I5` of the intervals whose slope fit satisfies `pred`, in order.
fn intervals_where(r: &FlowSymbolics, pred: impl Fn(&SlopeFit) -> bool) -> Vec<String> {
    r.slopes
        .iter()
        .filter(|x| pred(x))
        .map(|x| format!("I{}", x.interval))
        .collect()
}

pub(super) fn explain_slopes(r: &FlowSymbolics) -> String {
    let mut s = String::new();
    let wrong = intervals_where(r, |x| !x.sign_ok);
    let _ = write!(
        s,
        "**Slopes.** {}",
        if wrong.is_empty() {
            "Every interval's least-squares slope has the sign the paper requires.".to_string()
        } else {
            format!(
                "The least-squares slope has the wrong sign on {}.",
                wrong.join(", ")
            )
        }
    );
    let below_one = intervals_where(r, |x| x.bins.iter().any(|b| b.slope.abs() < 1.0));
    let _ = write!(
        s,
        " The paper: |f'| < 1 only on I1 and I2; computed, the intervals with a bin of |f'| < 1: {}.",
        if below_one.is_empty() {
            "none".to_string()
        } else {
            below_one.join(", ")
        }
    );
    let mut widest = 0.0f64;
    for sl in &r.slopes {
        for tp in &sl.turning_points {
            widest = widest.max(tp.distance);
            let why = border_of(sl, tp.left_end)
                .map(|k| format!(" (at this border {})", BORDER_GRAZING[k - 1]))
                .unwrap_or_default();
            let _ = write!(
                s,
                " On I{} the map is not monotone: its image extreme lies {:.1} nm inside the {} end{} \
                 and overshoots the image of that end by {:.2e} m.",
                sl.interval,
                tp.distance * 1e9,
                if tp.left_end { "left" } else { "right" },
                why,
                tp.overshoot
            );
        }
    }
    let strict: Vec<String> = r
        .constants
        .iter()
        .filter(|c| c.turning_point)
        .map(|c| format!("{} < {}", c.bound, c.name))
        .collect();
    if !strict.is_empty() {
        let _ = write!(
            s,
            " A grazing contact changes the return map by a term of order u^(3/2) in the distance u \
             from the border (contact time ~ u^(1/2) times penetration ~ u; a flange force that is \
             continuous with a jump in its derivative, eq. (8)), so f' is continuous across the border \
             and changes like u^(1/2) on the side with the contact; with the stiff flange this turns the \
             sign of f' close to the border. The paper's map has these points at the borders, as \
             kinks. Strictly, the bound(s) {} then fail, within {:.0} nm of a border (far below the \
             resolution of figure 14); the constants in section 4 are the bounds away from these \
             points, at the bin width.",
            strict.join(", "),
            (widest * 1e9).ceil()
        );
    }
    s
}

pub(super) fn explain_products(r: &FlowSymbolics) -> String {
    let mut s = String::new();
    let failing: Vec<&str> = r
        .products
        .iter()
        .filter(|q| !q.holds)
        .map(|q| q.name.as_str())
        .collect();
    if failing.is_empty() {
        return "**Expansion.** All five product conditions hold with the computed constants."
            .into();
    }
    let c = &r.constants;
    let _ = write!(
        s,
        "**Expansion.** The condition(s) {} fail with the computed constants. They use the worst \
         slope on each interval independently: a = {:.4} at x1 = {}, c = {:.4} at x1 = {}, \
         d = {:.4} at x1 = {}, e = {:.4} at x1 = {}. An orbit does not meet these worst cases in \
         sequence: along the computed orbit |(f^3)'| from I1 is at least {:.4} and |(f^2)'| from I2 \
         at least {:.4}, {}.",
        failing.join(", "),
        c[0].value,
        e(c[0].at),
        c[2].value,
        e(c[2].at),
        c[3].value,
        e(c[3].at),
        c[4].value,
        e(c[4].at),
        r.expansion.min_i1.0,
        r.expansion.min_i2.0,
        if r.expansion.contracting_i1 + r.expansion.contracting_i2 == 0 {
            "so the expansion the paper's argument needs holds on the observed orbit (away from the \
             turning points, where no finite product is bounded away from 0)"
        } else {
            "and some orbit pieces do contract"
        }
    );
    // Where a's worst case goes.
    let a_bin = r.slopes[0]
        .bins
        .iter()
        .min_by(|p, q| p.slope.total_cmp(&q.slope));
    if let Some(b) = a_bin {
        let iv = &r.partition.intervals;
        if let Some(j) = (0..5).find(|&j| b.y >= iv[j].lo && b.y <= iv[j].hi) {
            let _ = write!(
                s,
                " For instance the worst slope of I1 (a, at x1 = {}) maps to x1 = {} in I{}, where \
                 the local slope is {:+.3}, not the worst e = {:.3} of I5.",
                e(b.x),
                e(b.y),
                j + 1,
                r.slopes[j].local_slope(b.y),
                c[4].value
            );
        }
    }
    s
}

pub(super) fn explain_entropy(r: &FlowSymbolics) -> Option<String> {
    let o = r.symbolic.as_ref()?;
    let t = &r.transitions;
    let cover = hunting_analysis::symbolic::TransitionMatrix::new(
        t.covering.iter().map(|row| row.to_vec()).collect(),
    )
    .map(|m| m.entropy());
    Some(format!(
        "**Entropy.** Every itinerary of the computed map is admissible for the observed matrix (up \
         to transitions rarer than the threshold or not sampled), and every itinerary admissible for \
         the covering matrix is the itinerary of some point (nested closed intervals, by covering \
         and continuity; the covering is judged on the sampled hulls with a {} % tolerance), so \
         log rho(covering) <= h_top(f) <= log rho(observed): {} <= h_top <= {:.7}. \
         The Lyapunov exponent of the map, {:.4} per return, is the metric entropy of its natural \
         measure if that measure is absolutely continuous (Pesin's formula), and cannot exceed \
         h_top: it is {}.",
        100.0 * r.options.cover_tolerance,
        match cover {
            Ok(h) => format!("{h:.7}"),
            Err(_) => "(no entropy: the covering matrix has a zero row)".into(),
        },
        o.entropy,
        r.expansion.lyapunov_per_return,
        match cover {
            Ok(h) if r.expansion.lyapunov_per_return <= h => "below both bounds",
            _ if r.expansion.lyapunov_per_return <= o.entropy => "below the upper bound",
            _ => "above the upper bound, which points at a sampling or labelling problem",
        }
    ))
}
