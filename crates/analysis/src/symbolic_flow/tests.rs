//! Tests of the symbolic analysis of return maps: a synthetic Markov map with known slopes and
//! matrix, turning-point detection, bad input, and the wheelset at V = 10.125 m/s (figure 14,
//! section 6) and at the periodic V = 12 m/s.

use super::*;
use crate::section::{ContactRule, ContactWord, ReturnOptions, poincare_section, return_map};
use hunting_models::{Params, Wheelset};
use hunting_ode::{MethodKind, Options};
use slopes::turning_points;

/// The structure section 6 of the paper gives the return map (a copy of
/// `hunting_paper::claims::INTERVAL_MODEL`: the analysis crate's tests cannot depend on the
/// paper crate, which depends on this one).
const MODEL: IntervalModel = IntervalModel {
    matrix: PAPER_A,
    signs: [1, -1, -1, 1, -1],
    bounds: [0.0, 0.0, 1.0, 1.0, 1.0],
    products: [
        ("aec", &[0, 4, 2]),
        ("aed", &[0, 4, 3]),
        ("aee", &[0, 4, 4]),
        ("bd", &[1, 3]),
        ("eb", &[4, 1]),
    ],
    boundary_cycle: [4, 5, 3, 0, 5, 2],
};

/// The paper's transition matrix `A`.
const PAPER_A: [[u8; 5]; 5] = [
    [0, 0, 0, 0, 1],
    [0, 0, 0, 1, 1],
    [1, 1, 1, 0, 0],
    [1, 1, 1, 1, 1],
    [0, 0, 1, 1, 1],
];

/// A contact word that [`ContactWord::paper_interval`] labels `I(i)`.
fn word(i: u8) -> ContactWord {
    ["-.-.R", "-.L.R", "-.L.-", "R.L.-", "R.-.-"][i as usize - 1]
        .parse()
        .unwrap()
}

/// The piecewise-linear Markov map with boundaries 1..6 (I_i = [i, i + 1]) whose boundary
/// points form the cycle the paper describes: f(b0) = b4, f(b1) = b5 (I1 onto I5, slope 1),
/// f(b2) = b3 (I2 onto I4 u I5, slope -2), f(b3) = b0 (I3 onto I1 u I2 u I3, slope -3), f(b4) =
/// b5 (I4 onto I, slope 5), f(b5) = b2 (I5 onto I3 u I4 u I5, slope -3). Its transition matrix is
/// the paper's A by construction.
fn markov(x: f64) -> (u8, f64) {
    let b = |k: f64| 1.0 + k;
    if x < b(1.0) {
        (1, b(4.0) + (x - b(0.0)))
    } else if x < b(2.0) {
        (2, b(5.0) - 2.0 * (x - b(1.0)))
    } else if x < b(3.0) {
        (3, b(3.0) - 3.0 * (x - b(2.0)))
    } else if x < b(4.0) {
        (4, b(0.0) + 5.0 * (x - b(3.0)))
    } else {
        (5, b(5.0) - 3.0 * (x - b(4.0)))
    }
}

fn markov_pairs(n: usize) -> Vec<ReturnPair> {
    let mut x = 1.0 + std::f64::consts::FRAC_1_SQRT_2;
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let (i, y) = markov(x);
        out.push(ReturnPair {
            n: k,
            t_n: 2.0 * k as f64,
            x_n: x,
            x_next: y,
            contacts: word(i),
        });
        // Keep the orbit off the round-off collapse of a piecewise-linear map on binary
        // floating point: a tiny irrational shift, far below the slope resolution.
        x = (y + 1e-12 * ((k as f64) * 0.618_034).fract()).clamp(1.0, 6.0);
    }
    out
}

#[test]
fn markov_map_gives_the_paper_matrix_and_slopes() {
    let r = analyse(
        &markov_pairs(6000),
        &FlowSymbolicOptions::default(),
        &MODEL,
        20,
    )
    .unwrap();
    assert_eq!(r.labelled, 6000);
    assert!(r.partition.ordered, "{:?}", r.partition);
    let want = [1.0, -2.0, -3.0, 5.0, -3.0];
    for (s, w) in r.slopes.iter().zip(want) {
        assert!((s.slope - w).abs() < 1e-6, "I{}: {}", s.interval, s.slope);
        assert!(s.sign_ok && s.local_sign_ok);
        assert!(s.turning_points.is_empty(), "{:?}", s.turning_points);
        assert!((s.local_min.0 - w).abs() < 1e-6 && (s.local_max.0 - w).abs() < 1e-6);
    }
    for (c, w) in r.constants.iter().zip([1.0, 2.0, 3.0, 5.0, 3.0]) {
        assert!((c.value - w).abs() < 1e-6 && c.holds, "{c:?}");
    }
    let p: Vec<(String, f64)> = r
        .products
        .iter()
        .map(|q| (q.name.clone(), q.value))
        .collect();
    for ((name, v), w) in p.iter().zip([9.0, 15.0, 9.0, 10.0, 6.0]) {
        assert!((v - w).abs() < 1e-5, "{name} = {v}");
    }
    assert!(r.conditions_hold());
    let t = &r.transitions;
    assert_eq!(t.observed, PAPER_A, "{:?}", t.counts);
    assert!(
        t.observed_equals_paper && t.covering_equals_paper,
        "{:?}",
        t.coverage
    );
    // The Lyapunov exponent of the map is the mean of log|slope| over its invariant measure:
    // between log 1 and log 5, and the mean return time is 2.
    let e = &r.expansion;
    assert!(e.lyapunov_per_return > 0.5 && e.lyapunov_per_return < 5f64.ln());
    assert_eq!(e.mean_return_time, 2.0);
    assert_eq!(e.contracting_i1 + e.contracting_i2, 0);
    let s = r.symbolic.as_ref().unwrap();
    assert!((s.entropy - 1.087_070_1).abs() < 1e-7);
}

/// The observed matrix counts intersections, the paper's covering: enlarging f(I1) a little
/// into I4 adds exactly the transition I1 -> I4 to the observed matrix, not to the covering one.
#[test]
fn overlap_is_a_transition_but_not_a_covering() {
    let mut pairs = markov_pairs(6000);
    for p in &mut pairs {
        if p.x_n < 1.05 && p.contacts == word(1) {
            // f(I1) now starts 0.05 below b4 = 5: a strip of I4 is reached.
            p.x_next -= 1.05 - p.x_n;
        }
    }
    // Relabel the points whose next x1 now lies in I4 (the orbit continues from the old value,
    // which is fine for counting: only labels of consecutive pairs enter).
    let mut next_in_i4 = Vec::new();
    for k in 0..pairs.len() - 1 {
        if pairs[k].contacts == word(1) && pairs[k].x_next < 5.0 {
            next_in_i4.push(k + 1);
        }
    }
    for &k in &next_in_i4 {
        pairs[k].x_n = pairs[k - 1].x_next;
        pairs[k].contacts = word(4);
    }
    let r = analyse(&pairs, &FlowSymbolicOptions::default(), &MODEL, 10).unwrap();
    let t = &r.transitions;
    assert!(t.covering_equals_paper, "{:?}", t.covering_differences);
    assert_eq!(
        t.observed_differences.len(),
        1,
        "{:?}",
        t.observed_differences
    );
    let d = &t.observed_differences[0];
    assert_eq!((d.from, d.to, d.paper, d.computed), (1, 4, 0, 1));
    assert_eq!(d.count, t.counts[0][3]);
    assert!(d.count as usize <= next_in_i4.len() && d.count >= 3);
    assert!(d.coverage > 0.0 && d.coverage < 0.1, "{}", d.coverage);
    assert!(d.explanation.contains("into I4"), "{}", d.explanation);
}

#[test]
fn turning_point_next_to_an_end_is_found() {
    // Decreasing on [0, 1] except for a maximum at u = 0.01 (slope 0.2 at the left end).
    let f = |u: f64| 0.2 * u - 10.0 * u * u;
    let pts: Vec<(f64, f64)> = (0..=4000)
        .map(|k| k as f64 / 4000.0)
        .map(|u| (u, f(u)))
        .collect();
    let t = turning_points(&pts, -1, 1e-12, 10.0);
    assert_eq!(t.len(), 1, "{t:?}");
    assert!(t[0].left_end);
    assert!((t[0].distance - 0.01).abs() < 1e-3, "{t:?}");
    assert!((t[0].overshoot - 0.001).abs() < 1e-5, "{t:?}");
    // Monotone: nothing.
    let g: Vec<(f64, f64)> = pts.iter().map(|p| (p.0, -p.0 - p.0 * p.0)).collect();
    assert!(turning_points(&g, -1, 1e-12, 10.0).is_empty());
    // Below the noise threshold: nothing.
    assert!(turning_points(&pts, -1, 1e-3, 10.0).is_empty());
}

#[test]
fn fewer_than_five_intervals_is_a_clear_error() {
    let pairs: Vec<ReturnPair> = markov_pairs(600)
        .into_iter()
        .filter(|p| p.contacts != word(2))
        .enumerate()
        .map(|(k, mut p)| {
            p.n = k;
            p
        })
        .collect();
    let e = analyse(&pairs, &FlowSymbolicOptions::default(), &MODEL, 10).unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("fewer than five intervals"), "{msg}");
    assert!(msg.contains("never I2"), "{msg}");
    match e {
        FlowSymbolicError::MissingIntervals { counts, .. } => assert_eq!(counts[1], 0),
        other => panic!("{other:?}"),
    }
    let few = analyse(
        &markov_pairs(5),
        &FlowSymbolicOptions::default(),
        &MODEL,
        10,
    )
    .unwrap_err();
    assert!(matches!(
        few,
        FlowSymbolicError::TooFewPairs { pairs: 5, .. }
    ));
    let bad = FlowSymbolicOptions {
        min_bin_points: 2,
        ..FlowSymbolicOptions::default()
    };
    assert!(matches!(
        analyse(&markov_pairs(100), &bad, &MODEL, 10),
        Err(FlowSymbolicError::InvalidOptions(
            OptionFault::MinBinPoints(2)
        ))
    ));
}

fn wheelset_pairs(v: f64, transient: f64, points: usize) -> Vec<ReturnPair> {
    let ws = Wheelset::new(Params {
        v,
        ..Params::default()
    })
    .unwrap();
    let sec = poincare_section(
        &ws,
        [0.001, 0.0, 0.0, 0.0],
        MethodKind::Verner65,
        Options::with_tol(1e-9, 1e-12),
        &ReturnOptions::paper(transient, points + 1),
        &ContactRule::flanges(),
    )
    .unwrap();
    return_map(&sec, 0)
}

/// Section 6 at V = 10.125 m/s from 20000 computed returns: the five intervals of figure 14 are
/// all observed, disjoint and ordered with the I3|I4 border at the flange clearance delta; each
/// has the slope sign the paper requires. The observed transitions are the paper's A plus
/// exactly I1 -> I4 and I5 -> I2: the image of I1 starts a little left of the I4|I5 border and
/// the image of I5 ends a little left of the I2|I3 border (the boundary points are not an exact
/// cycle), so these strips are reached, while the covering relations of A hold (the covering
/// matrix equals A). Measured with 20000 pairs after 1000 s: I1 -> I4 seen 109 times, I5 -> I2
/// 136 times, every covering entry of A at 99.9 % or more (docs/symbolic-10.125.md, an earlier
/// build: 119 and 126). The coverings are judged on the sampled image hulls: with 3000 pairs
/// after 500 s (I2 then holds about 190 points) f(I2) covered 96 % of I4 in one run and 100 %
/// in another whose roundings differed, too few points for a test that must not hang on them.
#[test]
fn v10_125_partition_slopes_and_matrix() {
    let pairs = wheelset_pairs(10.125, 1000.0, 20000);
    let r = analyse(&pairs, &FlowSymbolicOptions::default(), &MODEL, 20).unwrap();
    eprintln!("{:?}", r.transitions);
    assert_eq!(r.labelled, r.pairs, "{:?}", r.unlabelled_words);
    let p = &r.partition;
    assert!(p.ordered, "{p:?}");
    let delta = Params::default().delta;
    assert!(p.intervals[2].hi < delta && delta < p.intervals[3].lo);
    for s in &r.slopes {
        assert!(s.sign_ok, "I{}: slope {}", s.interval, s.slope);
        assert!(s.slope_stderr < 0.1 * s.slope.abs());
    }
    let t = &r.transitions;
    let diffs: Vec<(u8, u8, u8, u8)> = t
        .observed_differences
        .iter()
        .map(|d| (d.from, d.to, d.paper, d.computed))
        .collect();
    assert_eq!(diffs, vec![(1, 4, 0, 1), (5, 2, 0, 1)], "{:?}", t.counts);
    for d in &t.observed_differences {
        // A strip: f(I_i) reaches a few per cent into I_j.
        assert!(d.coverage > 0.0 && d.coverage < 0.2, "{d:?}");
        assert!(d.count >= 3 * t.min_count, "{d:?}");
    }
    assert!(t.covering_equals_paper, "{:?}", t.covering_differences);
    // The image of I1 starts left of the I4|I5 border, that of I5 ends left of the I2|I3 one.
    assert!(p.intervals[0].image_lo < p.intervals[3].hi);
    assert!(p.intervals[4].image_lo < p.intervals[1].hi);
    // c and e: the slopes on I3 and I5 exceed 1 in modulus everywhere.
    assert!(
        r.constants[2].holds && r.constants[4].holds,
        "{:?}",
        r.constants
    );
    let s = r.symbolic.as_ref().unwrap();
    assert!(s.entropy > 1.087_070_1, "{}", s.entropy);
}

/// V = 12 m/s: a symmetric periodic orbit (figure 5) with the contacts R.L.R in every period:
/// one interval only, and the analysis says so.
#[test]
fn v12_periodic_has_fewer_than_five_intervals() {
    let pairs = wheelset_pairs(12.0, 300.0, 100);
    let e = analyse(&pairs, &FlowSymbolicOptions::default(), &MODEL, 20).unwrap_err();
    assert!(
        matches!(
            e,
            FlowSymbolicError::MissingIntervals {
                counts: [0, 0, 0, 100, 0],
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("fewer than five intervals"));
    // The summary is rendered from the typed data: the intervals seen and missing.
    assert!(
        e.to_string().contains(
            "100 of 100 pairs show 1 of the five (I4 (100 points)), never I1, I2, I3, I5; \
             0 pairs unlabelled; contact words seen: "
        ),
        "{e}"
    );
}
