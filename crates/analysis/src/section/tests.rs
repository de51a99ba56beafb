//! Tests of the section, the contact words and the attractor classification on the wheelset
//! of Knudsen, Feldberg & True (1992) at the speeds the paper describes.

use super::*;
use crate::attractor::{Attractor, ClassifyOptions, classify};
use hunting_models::{Params, Wheelset};
use nalgebra::{DMatrix, DVector};

const X0: [f64; 4] = [0.001, 0.0, 0.0, 0.0];

fn wheelset(v: f64) -> Wheelset {
    Wheelset::new(Params {
        v,
        ..Params::default()
    })
    .unwrap()
}

fn section(v: f64, transient: f64, maxima: usize) -> PoincareSection<4> {
    let ro = ReturnOptions {
        minima: true,
        ..ReturnOptions::paper(transient, maxima)
    };
    poincare_section(
        &wheelset(v),
        X0,
        MethodKind::Verner65,
        Options::with_tol(1e-9, 1e-12),
        &ro,
        &ContactRule::flanges(),
    )
    .unwrap()
}

#[test]
fn contact_words_print_and_parse() {
    for s in [
        "-.-.-", "R.L.R", "-.L.R", "R.-.-", "R.=.R", "L.RLRL.-", "-.LR+3.R",
    ] {
        let w: ContactWord = s.parse().unwrap();
        assert_eq!(w.to_string(), s);
    }
    for bad in ["", "R.L", "R..R", "1.-.-", "-.=.R", "R.L.R.L", "RR.-.-"] {
        assert!(bad.parse::<ContactWord>().is_err(), "{bad}");
    }
    // Entries: the end contact of R.-.R was entered between the returns, that of R.=.R not.
    let a: ContactWord = "R.-.R".parse().unwrap();
    let b: ContactWord = "R.=.R".parse().unwrap();
    assert_eq!((a.entries_of(b'R'), b.entries_of(b'R')), (1, 0));
    let c: ContactWord = "-.LRL.R".parse().unwrap();
    assert_eq!(
        (c.entries_of(b'L'), c.entries_of(b'R'), c.entries()),
        (2, 2, 4)
    );
}

#[test]
fn word_builder_separates_the_end_contact() {
    let mut b = WordBuilder::new();
    b.begin(Some(b'R'));
    b.enter(b'L');
    b.enter(b'R');
    assert_eq!(b.finish(Some(b'R')).to_string(), "R.L.R");
    b.begin(Some(b'R'));
    assert_eq!(b.finish(Some(b'R')).to_string(), "R.=.R");
    b.begin(None);
    b.enter(b'L');
    assert_eq!(b.finish(None).to_string(), "-.L.-");
    b.begin(None);
    for _ in 0..WORD_CAPACITY + 2 {
        b.enter(b'L');
    }
    let w = b.finish(Some(b'L'));
    assert_eq!(
        (w.middle().len(), w.dropped(), w.entries()),
        (WORD_CAPACITY, 1, WORD_CAPACITY + 2)
    );
}

#[test]
fn paper_intervals_follow_the_text_under_figure_14() {
    let label = |s: &str| s.parse::<ContactWord>().unwrap().paper_interval(b'R', b'L');
    assert_eq!(label("-.-.R"), Some(1));
    assert_eq!(label("-.-.-"), Some(1));
    assert_eq!(label("-.L.R"), Some(2));
    assert_eq!(label("-.L.-"), Some(3));
    assert_eq!(label("R.L.R"), Some(4));
    assert_eq!(label("R.L.-"), Some(4));
    assert_eq!(label("R.-.R"), Some(5));
    assert_eq!(label("R.-.-"), Some(5));
    assert_eq!(label("R.LL.-"), None);
    assert_eq!(label("-.R.-"), None);
    assert_eq!(label("L.-.-"), None);
}

#[test]
fn options_are_checked() {
    let ro = ReturnOptions::paper(-1.0, 10);
    assert!(
        ro.validate(4)
            .unwrap_err()
            .to_string()
            .contains("transient")
    );
    let ro = ReturnOptions::paper(10.0, 0);
    assert!(ro.validate(4).is_err());
    let ro = ReturnOptions {
        index: 4,
        ..ReturnOptions::paper(10.0, 10)
    };
    assert!(ro.validate(4).is_err());
}

/// Figure 10 and section 5: at V = 25 m/s a symmetric periodic oscillation "bangs between the
/// rails with two consecutive flange contacts at each rail", with two (positive) maxima per
/// period (figure 9).
#[test]
fn v25_symmetric_periodic_with_two_contacts_at_each_rail() {
    let ws = wheelset(25.0);
    let sec = section(25.0, 400.0, 30);
    let at = classify(&ws, &sec.returns, &ClassifyOptions::default());
    let Attractor::Periodic {
        returns_per_period: p,
        symmetric,
        period,
        ..
    } = at
    else {
        panic!("V = 25: {at:?}");
    };
    assert!(symmetric, "{at:?}");
    assert!(period > 0.5 && period < 2.0, "{at:?}");
    let maxima: Vec<&Return<4>> = sec.of(Extremum::Maximum).collect();
    let one_period = &maxima[maxima.len() - p..];
    let positive = one_period.iter().filter(|r| r.x[0] > 0.0).count();
    assert_eq!(positive, 2, "positive maxima per period");
    let r: usize = one_period.iter().map(|q| q.contacts.entries_of(b'R')).sum();
    let l: usize = one_period.iter().map(|q| q.contacts.entries_of(b'L')).sum();
    assert_eq!(
        (r, l),
        (2, 2),
        "flange contacts per period at the right and left rails"
    );
}

/// Section 5 and figure 5: at V = 12 m/s the stable attractor is the symmetric oscillation.
#[test]
fn v12_periodic_and_symmetric() {
    let ws = wheelset(12.0);
    let sec = section(12.0, 400.0, 30);
    let at = classify(&ws, &sec.returns, &ClassifyOptions::default());
    assert!(
        matches!(
            at,
            Attractor::Periodic {
                symmetric: true,
                ..
            }
        ),
        "V = 12: {at:?}"
    );
}

/// Section 6: at V = 10.125 m/s the motion is chaotic (figure 14).
#[test]
fn v10_125_not_periodic() {
    let ws = wheelset(10.125);
    let sec = section(10.125, 500.0, 200);
    let at = classify(&ws, &sec.returns, &ClassifyOptions::default());
    assert_eq!(at.name(), "not-periodic", "V = 10.125: {at:?}");
}

/// Figure 14: the first return map at V = 10.125 m/s is close to a curve whose x1_n axis is
/// cut into five intervals by the contact sequences, in the order I1 < I2 < I3 < I4 < I5, and
/// the paper's transition matrix A describes the transitions between them. (Observed with 3000
/// pairs: 1.2 % of the transitions, I1 -> I4 and I5 -> I2, lie outside A, at the borders of
/// the intervals; this test allows 3 %.)
#[test]
fn v10_125_return_map_has_the_five_ordered_intervals() {
    let sec = section(10.125, 500.0, 800);
    let pairs = return_map(&sec, 0);
    let mut ranges = [(f64::INFINITY, f64::NEG_INFINITY); 5];
    let mut unlabelled = 0;
    for p in &pairs {
        match p.contacts.paper_interval(b'R', b'L') {
            Some(i) => {
                let r = &mut ranges[i as usize - 1];
                r.0 = r.0.min(p.x_n);
                r.1 = r.1.max(p.x_n);
            }
            None => unlabelled += 1,
        }
    }
    assert_eq!(unlabelled, 0, "pairs without an interval");
    for (i, r) in ranges.iter().enumerate() {
        assert!(r.0 <= r.1, "interval I{} is empty", i + 1);
    }
    for i in 0..4 {
        assert!(
            ranges[i].1 < ranges[i + 1].0,
            "I{} = {:?} does not lie left of I{} = {:?}",
            i + 1,
            ranges[i],
            i + 2,
            ranges[i + 1]
        );
    }
    let delta = Params::default().delta;
    assert!(
        ranges[2].1 < delta && ranges[3].0 > delta,
        "I3 | delta | I4"
    );
    const A: [[u64; 5]; 5] = [
        [0, 0, 0, 0, 1],
        [0, 0, 0, 1, 1],
        [1, 1, 1, 0, 0],
        [1, 1, 1, 1, 1],
        [0, 0, 1, 1, 1],
    ];
    let t = interval_transitions(&pairs, b'R', b'L');
    let total: u64 = t.iter().flatten().sum();
    let inside: u64 = (0..5)
        .flat_map(|i| (0..5).map(move |j| (i, j)))
        .filter(|&(i, j)| A[i][j] == 1)
        .map(|(i, j)| t[i][j])
        .sum();
    assert!(total > 700);
    assert!(
        inside as f64 >= 0.97 * total as f64,
        "transitions outside A: {} of {total}: {t:?}",
        total - inside
    );
    // Every transition A allows is seen.
    for i in 0..5 {
        for j in 0..5 {
            if A[i][j] == 1 {
                assert!(t[i][j] > 0, "I{} -> I{} never seen: {t:?}", i + 1, j + 2);
            }
        }
    }
}

/// Least-squares residual of a continuous piecewise-quadratic fit of `y(x)` with a hinge at
/// `h`: `y = a + b u + c u^2 + [u > 0] (d u + e u^2)`, `u = x - h`; returns (rss, left slope,
/// right slope) at the hinge.
fn hinge_fit(x: &[f64], y: &[f64], h: f64) -> (f64, f64, f64) {
    let n = x.len();
    let a = DMatrix::from_fn(n, 5, |i, j| {
        let u = x[i] - h;
        let on = if u > 0.0 { 1.0 } else { 0.0 };
        [1.0, u, u * u, on * u, on * u * u][j]
    });
    let b = DVector::from_column_slice(y);
    let c = a.clone().svd(true, true).solve(&b, 1e-14).unwrap();
    let r = &a * &c - &b;
    (r.norm_squared(), c[1], c[1] + c[3])
}

/// Figures 11 and 12: "the kink in the attractor at the lateral deviation 0.0091 m". The upper
/// part of the section at V = 37 m/s is a set of curves x3(x1); across x1 = delta the slope of
/// the curve jumps. Test: fit a continuous piecewise-quadratic curve with a hinge at h to the
/// points with x1 in [delta - 1 mm, delta + 0.6 mm], scan h over delta +- 0.3 mm: the best
/// hinge lies within 0.03 mm of delta, and the slopes on the two sides differ in sign and by
/// far more than their size on the left (measured: -0.24 and 7.4 rad/m).
#[test]
fn v37_section_has_a_kink_at_the_flange() {
    let delta = Params::default().delta;
    let sec = section(37.0, 300.0, 1500);
    let (x, y): (Vec<f64>, Vec<f64>) = sec
        .of(Extremum::Maximum)
        .filter(|r| r.x[0] > delta - 1e-3 && r.x[0] < delta + 6e-4)
        .map(|r| (r.x[0], r.x[2]))
        .unzip();
    assert!(x.len() > 100, "only {} points near the flange", x.len());
    assert!(x.iter().filter(|&&v| v < delta).count() > 10);
    let mut best = (f64::INFINITY, 0.0, 0.0, 0.0);
    for k in -30..=30 {
        let h = delta + k as f64 * 1e-5;
        let (rss, sl, sr) = hinge_fit(&x, &y, h);
        if rss < best.0 {
            best = (rss, h, sl, sr);
        }
    }
    let (_, h, sl, sr) = best;
    assert!(
        (h - delta).abs() <= 3e-5,
        "best hinge at {h}, delta = {delta}"
    );
    assert!(sl < 0.0 && sr > 0.0, "slopes {sl}, {sr}");
    assert!(sr - sl > 10.0 * sl.abs(), "slopes {sl}, {sr}");
}

/// The section is screened only over the last `max_gap` seconds of the transient (module
/// docs, "Cost"): the recorded returns, with the contact words that reach back into the
/// transient, are those of a run that screens from the start (V = 25: contacts at every
/// return). A window without a return of each kind is reported (`None`), and the public
/// functions then redo the run screened from t = 0.
#[test]
fn screening_window_does_not_change_the_returns() {
    let ws = wheelset(25.0);
    let opts = Options::with_tol(1e-7, 1e-12);
    let rule = ContactRule::flanges();
    let ro = |gap: f64| ReturnOptions {
        minima: true,
        max_gap: gap,
        ..ReturnOptions::paper(100.0, 12)
    };
    let run =
        |gap: f64| poincare_section(&ws, X0, MethodKind::Verner65, opts, &ro(gap), &rule).unwrap();
    let everywhere = run(500.0);
    assert_eq!(everywhere.run.stop, ReturnStop::Complete);
    assert!(everywhere.returns.iter().all(|r| r.contacts.entries() > 0));
    for gap in [0.5, 0.8, 2.0, 20.0] {
        let s = run(gap);
        assert_eq!(s.returns, everywhere.returns, "max_gap {gap} s");
        assert_eq!(s.run.final_state, everywhere.run.final_state);
    }
    let mut n = 0;
    let mut count = |_: &Return<4>| n += 1;
    let ro_long = ro(500.0);
    let collect = Collect::new(&ws, &ro_long, &rule, &mut count, 100.0 - 1e-3);
    let short = run_once(collect, X0, MethodKind::Verner65, opts);
    assert!(matches!(short, Ok(None)), "{short:?}");
    assert_eq!(n, 0, "nothing is passed on before the redo");
}
