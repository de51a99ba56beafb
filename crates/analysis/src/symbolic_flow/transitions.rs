//! The transition matrices of the return map (the parent module's docs): the counts of
//! consecutive labelled pairs, the observed matrix (count at least `min_count`), the covering
//! matrix from the hull fractions `|f(I_i) n I_j| / |I_j|`, and each difference from the
//! model's matrix `A` explained in a sentence from the counts and hulls.

use super::{Difference, FlowSymbolicOptions, Partition, Transitions};
use crate::section::ReturnPair;

/// The matrices from the labelled pairs, against the model's `paper` matrix.
pub(super) fn transitions(
    pairs: &[ReturnPair],
    labels: &[Option<u8>],
    part: &Partition,
    opts: &FlowSymbolicOptions,
    paper: &[[u8; 5]; 5],
) -> Transitions {
    let mut counts = [[0u64; 5]; 5];
    for k in 0..pairs.len().saturating_sub(1) {
        if pairs[k + 1].n != pairs[k].n + 1 {
            continue;
        }
        if let (Some(i), Some(j)) = (labels[k], labels[k + 1]) {
            counts[i as usize - 1][j as usize - 1] += 1;
        }
    }
    let total = counts.iter().flatten().sum();
    let observed: [[u8; 5]; 5] =
        std::array::from_fn(|i| std::array::from_fn(|j| u8::from(counts[i][j] >= opts.min_count)));
    let iv = &part.intervals;
    let coverage: [[f64; 5]; 5] = std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let w = iv[j].width();
            let ov = iv[i].image_hi.min(iv[j].hi) - iv[i].image_lo.max(iv[j].lo);
            if w > 0.0 {
                (ov / w).clamp(0.0, 1.0)
            } else if iv[j].lo >= iv[i].image_lo && iv[j].hi <= iv[i].image_hi {
                1.0
            } else {
                0.0
            }
        })
    });
    let covering: [[u8; 5]; 5] = std::array::from_fn(|i| {
        std::array::from_fn(|j| u8::from(coverage[i][j] >= 1.0 - opts.cover_tolerance))
    });
    let diffs = |m: &[[u8; 5]; 5]| -> Vec<Difference> {
        let mut out = Vec::new();
        for i in 0..5 {
            for j in 0..5 {
                if m[i][j] != paper[i][j] {
                    out.push(Difference {
                        from: i as u8 + 1,
                        to: j as u8 + 1,
                        paper: paper[i][j],
                        computed: m[i][j],
                        count: counts[i][j],
                        coverage: coverage[i][j],
                        explanation: explain(i, j, &counts, &coverage, part, opts, paper),
                    });
                }
            }
        }
        out
    };
    let observed_differences = diffs(&observed);
    let covering_differences = diffs(&covering);
    let mut rare = Vec::new();
    for (i, row) in counts.iter().enumerate() {
        for (j, &c) in row.iter().enumerate() {
            if c > 0 && c < opts.min_count {
                rare.push((i as u8 + 1, j as u8 + 1, c));
            }
        }
    }
    Transitions {
        counts,
        total,
        min_count: opts.min_count,
        observed,
        coverage,
        covering,
        paper: *paper,
        observed_equals_paper: observed_differences.is_empty(),
        observed_differences,
        covering_equals_paper: covering_differences.is_empty(),
        covering_differences,
        rare,
    }
}

/// A sentence on the transition `I(i+1) -> I(j+1)` from the counts and hulls.
fn explain(
    i: usize,
    j: usize,
    counts: &[[u64; 5]; 5],
    coverage: &[[f64; 5]; 5],
    part: &Partition,
    opts: &FlowSymbolicOptions,
    paper: &[[u8; 5]; 5],
) -> String {
    let (a, b) = (&part.intervals[i], &part.intervals[j]);
    let c = counts[i][j];
    let cov = coverage[i][j];
    let total_i: u64 = counts[i].iter().sum();
    let hull = format!(
        "f(I{}) = [{:.7e}, {:.7e}], I{} = [{:.7e}, {:.7e}]",
        i + 1,
        a.image_lo,
        a.image_hi,
        j + 1,
        b.lo,
        b.hi
    );
    if paper[i][j] == 0 {
        let reach = if a.image_lo > b.lo && a.image_lo < b.hi {
            format!(
                "its lower end reaches {:.3e} m into I{} from the right",
                b.hi - a.image_lo,
                j + 1
            )
        } else if a.image_hi > b.lo && a.image_hi < b.hi {
            format!(
                "its upper end reaches {:.3e} m into I{} from the left",
                a.image_hi - b.lo,
                j + 1
            )
        } else if cov > 0.0 {
            format!("it overlaps I{}", j + 1)
        } else {
            "the hulls do not overlap".into()
        };
        format!(
            "seen {c} times ({:.2} % of the transitions from I{}); {hull}: {reach} and covers {:.1} % of it. \
             The paper's A_ij = 1 means f(I_i) covers I_j; a partial overlap makes a transition possible \
             that A excludes (the boundary points are not an exact periodic orbit of f).",
            100.0 * c as f64 / total_i.max(1) as f64,
            i + 1,
            100.0 * cov,
        )
    } else {
        format!(
            "seen {c} times (threshold {}); {hull}: f(I{}) covers {:.1} % of I{}",
            opts.min_count,
            i + 1,
            100.0 * cov,
            j + 1
        )
    }
}
