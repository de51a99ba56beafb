//! Placement of point labels so that no two overlap, none leaves the plot, and none covers
//! the drawn lines where it can be helped.
//!
//! A greedy placer (in the spirit of Imhof's rules, "Positioning names on maps", The American
//! Cartographer 2 (1975) 128-144: a name must not cover the map's other content, and stays
//! as near its point as it can): labels are taken in order; each tries positions on rings of
//! growing distance d_k = g + k (g + h/2) (k = 0 .. `MAX_RINGS` - 1, first gap g, label
//! height h) around its point, in the order upper right, upper left, lower right, lower
//! left, above, below, right, left. A position is admissible when its box lies inside the
//! plotting rectangle and overlaps no box already taken: earlier labels, fixed obstacles
//! (the legend, reference-line labels) and the markers of all points. An admissible
//! position is free when its box covers no drawn line (the segments of the branch
//! polylines, reference lines and earlier leader lines, each widened by `pad`).
//!
//! Of the free positions a label takes the one of least score k + `CROSSING` c, where c
//! counts the lines its leader line crosses (beyond the marker it starts from: the pixels
//! along it within `pad` of a drawn segment, over the 2 pad + 1 of one crossing at right
//! angles, so that a leader running along a line counts as many crossings) plus
//! `LABEL_CROSSING` for each label or fixed box it crosses: the nearest ring, unless a little farther
//! out the leader line crosses fewer lines. When no position is free, it takes the
//! admissible one covering the least length of line. A label on a ring k > 0 gets a leader
//! line to its point. A label with no admissible position is left out (reported to the
//! caller as a warning; its point stays marked), never drawn on top of another.
//!
//! Greedy placement depends on the order: the placer runs in three orders (as given, most
//! crowded points first, reversed) and keeps the best result (fewest labels left out, then
//! fewest on a line, then the least total score).
//!
//! The ink a box covers is the total length of the segments inside it, each clipped to the
//! box by the Liang-Barsky algorithm (the `clip` module); the segments are bucketed in a
//! square grid (`CELL` px) so that a box meets only the segments near it.

use std::collections::HashMap;

use super::clip::clip_segment;

/// A box in device pixels: left, top, right, bottom (right and bottom exclusive).
pub type Rect = (i32, i32, i32, i32);

/// A straight line segment in device pixels, from one end to the other.
pub type Segment = ((i32, i32), (i32, i32));

/// The number of rings tried around a point before a label is left out.
const MAX_RINGS: i32 = 14;

/// The side of a cell of the segment grid, in pixels.
const CELL: i32 = 24;

/// How many rings farther out a free position may lie to save its leader line one crossing
/// of a drawn line.
const CROSSING: i32 = 3;

/// How many crossings of drawn lines one crossing of a label (or a fixed box) by a leader
/// line counts as.
const LABEL_CROSSING: usize = 10;

/// What labels must keep clear of: fixed `boxes` (never covered), and drawn `lines`, each
/// `pad` px wide on either side of its centre line (covered only where no place is free).
#[derive(Debug, Clone, Copy, Default)]
pub struct Avoid<'a> {
    /// Boxes no label may overlap: the legend, reference-line labels.
    pub boxes: &'a [Rect],
    /// The drawn line segments.
    pub lines: &'a [Segment],
    /// Half the stroke width of the lines, in pixels.
    pub pad: i32,
}

/// Whether two boxes overlap (touching edges do not overlap).
pub fn overlaps(a: Rect, b: Rect) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

fn inside(r: Rect, area: Rect) -> bool {
    r.0 >= area.0 && r.1 >= area.1 && r.2 <= area.2 && r.3 <= area.3
}

/// A device pixel as a point.
fn f(q: (i32, i32)) -> (f64, f64) {
    (f64::from(q.0), f64::from(q.1))
}

/// The distance from point `q` to the segment c-d.
fn distance(q: (f64, f64), (c, d): ((f64, f64), (f64, f64))) -> f64 {
    let (dx, dy) = (d.0 - c.0, d.1 - c.1);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((q.0 - c.0) * dx + (q.1 - c.1) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (q.0 - c.0 - t * dx).hypot(q.1 - c.1 - t * dy)
}

/// The part of segment `s` inside box `r` widened by `pad`: the parameter interval, or `None`.
fn clip_to(s: Segment, r: Rect, pad: f64) -> Option<(f64, f64)> {
    let xs = (r.0 as f64 - pad, (r.2 - 1) as f64 + pad);
    let ys = (r.1 as f64 - pad, (r.3 - 1) as f64 + pad);
    clip_segment(f(s.0), f(s.1), xs, ys)
}

/// The drawn segments, bucketed by the grid cells their (widened) bounding boxes meet.
#[derive(Clone)]
struct Ink {
    segs: Vec<Segment>,
    cells: HashMap<(i32, i32), Vec<usize>>,
    pad: i32,
}

/// The grid cells a box meets.
fn cells_of(r: Rect) -> impl Iterator<Item = (i32, i32)> {
    let (i0, i1) = (r.0.div_euclid(CELL), r.2.div_euclid(CELL));
    let (j0, j1) = (r.1.div_euclid(CELL), r.3.div_euclid(CELL));
    (i0..=i1).flat_map(move |i| (j0..=j1).map(move |j| (i, j)))
}

impl Ink {
    fn new(lines: &[Segment], pad: i32) -> Self {
        let mut ink = Ink {
            segs: Vec::with_capacity(lines.len()),
            cells: HashMap::new(),
            pad: pad.max(0),
        };
        for &s in lines {
            ink.add(s);
        }
        ink
    }

    fn add(&mut self, s: Segment) {
        let k = self.segs.len();
        self.segs.push(s);
        let p = self.pad + 1;
        let bb = (
            s.0.0.min(s.1.0) - p,
            s.0.1.min(s.1.1) - p,
            s.0.0.max(s.1.0) + p,
            s.0.1.max(s.1.1) + p,
        );
        for c in cells_of(bb) {
            self.cells.entry(c).or_default().push(k);
        }
    }

    /// How many lines the leader line `s` crosses, in crossings: the pixels along it
    /// (beyond its first `skip`, the marker it starts from) within `pad` of a drawn
    /// segment, divided by the 2 pad + 1 that a line crossed at right angles takes, rounded
    /// up; a leader running along a line counts as many crossings.
    fn crossings(&self, s: Segment, skip: i32) -> usize {
        let (a, b) = (f(s.0), f(s.1));
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let pad = f64::from(self.pad);
        let mut on = 0usize;
        let mut l = f64::from(skip);
        while l <= len {
            let t = l / len;
            let q = (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
            let (x, y) = (q.0.round() as i32, q.1.round() as i32);
            let near = self.near((x, y, x + 1, y + 1));
            if near.into_iter().any(|k| {
                let (c, d) = self.segs[k];
                distance(q, (f(c), f(d))) <= pad
            }) {
                on += 1;
            }
            l += 1.0;
        }
        on.div_ceil(2 * self.pad.max(0) as usize + 1)
    }

    /// The segments whose cells meet box `r`, each once.
    fn near(&self, r: Rect) -> Vec<usize> {
        let mut ids: Vec<usize> = cells_of(r)
            .filter_map(|c| self.cells.get(&c))
            .flatten()
            .copied()
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// The length of line (pixels) inside box `r`.
    fn covered(&self, r: Rect) -> f64 {
        self.near(r)
            .into_iter()
            .map(|k| {
                let (a, b) = self.segs[k];
                let len = f64::from(b.0 - a.0).hypot(f64::from(b.1 - a.1)).max(1.0);
                clip_to((a, b), r, f64::from(self.pad)).map_or(0.0, |(t0, t1)| (t1 - t0) * len)
            })
            .sum()
    }
}

/// The box of a label of size `(w, h)` whose corner or edge nearest its point lies at
/// distance `d` from `p` in direction `dir` (components -1, 0 or 1).
fn candidate(p: (i32, i32), (w, h): (i32, i32), d: i32, dir: (i32, i32)) -> Rect {
    let x0 = match dir.0 {
        1 => p.0 + d,
        -1 => p.0 - d - w,
        _ => p.0 - w / 2,
    };
    let y0 = match dir.1 {
        1 => p.1 + d,
        -1 => p.1 - d - h,
        _ => p.1 - h / 2,
    };
    (x0, y0, x0 + w, y0 + h)
}

/// The boxes taken so far: markers (never covered) and labels and fixed boxes (never
/// covered, nor crossed by a leader line).
struct Taken {
    markers: Vec<Rect>,
    boxes: Vec<Rect>,
}

/// The place of one label of size `size` at point `p`, whose marker has half-width `marker`
/// (see the module notes): of the admissible positions covering no line, the one of least
/// [`score`]; when every admissible position covers some line, the one covering the least.
fn best_place(
    p: (i32, i32),
    size: (i32, i32),
    (area, gap, marker): (Rect, i32, i32),
    taken: &Taken,
    ink: &Ink,
) -> Option<(Rect, bool, Cost)> {
    const DIRS: [(i32, i32); 8] = [
        (1, -1),
        (-1, -1),
        (1, 1),
        (-1, 1),
        (0, -1),
        (0, 1),
        (1, 0),
        (-1, 0),
    ];
    let mut free: Option<(i32, Rect, bool)> = None;
    let mut inked: Option<(f64, Rect, bool)> = None;
    for ring in 0..MAX_RINGS {
        if free.is_some_and(|f| f.0 <= ring) {
            break;
        }
        let d = gap + ring * (gap + size.1 / 2);
        for dir in DIRS {
            let r = candidate(p, size, d, dir);
            let leader = ring > 0;
            let lead = (p, nearest_on_box(r, p));
            let admissible = inside(r, area)
                && !taken.markers.iter().any(|&t| overlaps(r, t))
                && !taken.boxes.iter().any(|&t| overlaps(r, t));
            if !admissible {
                continue;
            }
            let c = ink.covered(r);
            if c == 0.0 {
                let crossed = if leader {
                    let labels = taken.boxes.iter();
                    let through = labels.filter(|&&t| clip_to(lead, t, 0.0).is_some());
                    ink.crossings(lead, marker) + LABEL_CROSSING * through.count()
                } else {
                    0
                };
                let sc = score(ring, crossed);
                if free.is_none_or(|f| sc < f.0) {
                    free = Some((sc, r, leader));
                }
            } else if inked.is_none_or(|b| c < b.0) {
                inked = Some((c, r, leader));
            }
        }
    }
    free.map(|f| (f.1, f.2, Cost::Free(f.0)))
        .or(inked.map(|b| (b.1, b.2, Cost::Ink(b.0))))
}

/// The score of a free position on ring `ring` whose leader line crosses `crossed` lines
/// (in crossings, see [`Ink::crossings`]): each crossing counts as `CROSSING` rings farther
/// out.
fn score(ring: i32, crossed: usize) -> i32 {
    ring.saturating_add(CROSSING.saturating_mul(crossed.min(1 << 20) as i32))
}

/// Places labels of the given sizes `(w, h)` next to their points `anchors` (device pixels)
/// inside `area`, keeping clear of `avoid` and of markers of half-width `marker` around every
/// anchor; `gap` is the distance of the first ring. Returns for each label its box and
/// whether it needs a leader line, or `None` when it found no admissible place.
///
/// The greedy placer runs in three orders (as given, most crowded points first, reversed)
/// and keeps the result that leaves out the fewest labels, then covers lines with the
/// fewest, then has the least total cost.
pub fn place_labels(
    anchors: &[(i32, i32)],
    sizes: &[(i32, i32)],
    area: Rect,
    avoid: Avoid,
    marker: i32,
    gap: i32,
) -> Vec<Option<(Rect, bool)>> {
    let markers: Vec<Rect> = anchors
        .iter()
        .map(|p| {
            (
                p.0 - marker,
                p.1 - marker,
                p.0 + marker + 1,
                p.1 + marker + 1,
            )
        })
        .collect();
    let ink = Ink::new(avoid.lines, avoid.pad);
    let given: Vec<usize> = (0..anchors.len()).collect();
    let reach = 4 * sizes.iter().map(|s| s.1).max().unwrap_or(0);
    let crowd = |i: usize| {
        let p = anchors[i];
        anchors
            .iter()
            .filter(|q| (q.0 - p.0).abs().max((q.1 - p.1).abs()) <= reach)
            .count()
    };
    let mut crowded = given.clone();
    crowded.sort_by_key(|&i| std::cmp::Reverse(crowd(i)));
    let reversed: Vec<usize> = given.iter().rev().copied().collect();
    let run = |order: &[usize]| {
        let mut taken = Taken {
            markers: markers.clone(),
            boxes: avoid.boxes.to_vec(),
        };
        let mut ink = ink.clone();
        let mut out = vec![None; anchors.len()];
        let mut quality = Quality::default();
        for &i in order {
            let (p, size) = (anchors[i], sizes[i]);
            let found = best_place(p, size, (area, gap.max(1), marker), &taken, &ink);
            quality.add(found.map(|f| f.2));
            if let Some((r, leader, _)) = found {
                taken.boxes.push(r);
                if leader {
                    ink.add((p, nearest_on_box(r, p)));
                }
                out[i] = Some((r, leader));
            }
        }
        (quality, out)
    };
    [given, crowded, reversed]
        .iter()
        .map(|o| run(o))
        .min_by(|a, b| a.0.cmp(&b.0))
        .map(|b| b.1)
        .unwrap_or_default()
}

/// What a placement costs, compared in this order: labels left out, labels covering a line,
/// the total score of the free ones, the total length of line covered.
#[derive(Debug, Default, Clone, Copy, PartialEq)]
struct Quality {
    dropped: usize,
    inked: usize,
    score: i64,
    ink: f64,
}

impl Quality {
    fn add(&mut self, cost: Option<Cost>) {
        match cost {
            None => self.dropped += 1,
            Some(Cost::Free(s)) => self.score += i64::from(s),
            Some(Cost::Ink(c)) => {
                self.inked += 1;
                self.ink += c;
            }
        }
    }

    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        (self.dropped, self.inked, self.score)
            .cmp(&(o.dropped, o.inked, o.score))
            .then(self.ink.total_cmp(&o.ink))
    }
}

/// The cost of one label's place: the [`score`] of a free place, or the length of line a
/// place covers.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Cost {
    Free(i32),
    Ink(f64),
}

/// The point of box `r` nearest to `p`: where a leader line from `p` ends.
pub fn nearest_on_box(r: Rect, p: (i32, i32)) -> (i32, i32) {
    (p.0.clamp(r.0, r.2 - 1), p.1.clamp(r.1, r.3 - 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Boxes, asserted not to overlap each other, the markers or `fixed`, and to lie inside
    /// `area`.
    fn check_boxes(
        placed: &[Option<(Rect, bool)>],
        anchors: &[(i32, i32)],
        area: Rect,
        fixed: &[Rect],
    ) -> Vec<Rect> {
        let boxes: Vec<Rect> = placed.iter().flatten().map(|p| p.0).collect();
        for (i, a) in boxes.iter().enumerate() {
            assert!(inside(*a, area), "{a:?} leaves {area:?}");
            for f in fixed {
                assert!(!overlaps(*a, *f), "{a:?} covers the fixed box {f:?}");
            }
            for b in &boxes[i + 1..] {
                assert!(!overlaps(*a, *b), "{a:?} overlaps {b:?}");
            }
            for p in anchors {
                let m = (p.0 - 4, p.1 - 4, p.0 + 5, p.1 + 5);
                assert!(!overlaps(*a, m), "{a:?} covers the marker at {p:?}");
            }
        }
        boxes
    }

    #[test]
    fn clustered_labels_never_overlap_and_stay_inside() {
        // 26 special points in a tight cluster near the top edge, as the follow diagram's
        // period doubling and saddle-node points, plus some near the corners.
        let area = (100, 50, 1100, 700);
        let mut anchors: Vec<(i32, i32)> = (0..20).map(|i| (600 + 3 * i, 55 + (i % 4))).collect();
        anchors.extend([
            (101, 51),
            (1099, 699),
            (1099, 51),
            (101, 699),
            (600, 400),
            (602, 401),
        ]);
        let sizes: Vec<(i32, i32)> = (0..anchors.len())
            .map(|i| (20 + 7 * (i as i32 % 5), 18))
            .collect();
        let legend = (800, 60, 1090, 200);
        let avoid = Avoid {
            boxes: &[legend],
            ..Avoid::default()
        };
        let placed = place_labels(&anchors, &sizes, area, avoid, 4, 7);
        let boxes = check_boxes(&placed, &anchors, area, &[legend]);
        assert!(boxes.len() >= 24, "only {} of 26 placed", boxes.len());
        // The size of each box is the size asked for.
        for (p, s) in placed.iter().zip(&sizes) {
            if let Some((r, _)) = p {
                assert_eq!((r.2 - r.0, r.3 - r.1), *s);
            }
        }
    }

    /// A crowded synthetic diagram in pixels: five curves fanning out from a corner, as the
    /// branches of the follow diagram between 10 and 20 m/s, with 24 special points on them.
    fn crowded() -> (Vec<Segment>, Vec<(i32, i32)>) {
        let curve = |k: i32, x: i32| (x, 600 - (x - 100) * (2 + k) / 6 - 8 * k);
        let mut lines = Vec::new();
        for k in 0..5 {
            let pts: Vec<(i32, i32)> = (0..=60).map(|i| curve(k, 100 + 10 * i)).collect();
            lines.extend(pts.windows(2).map(|w| (w[0], w[1])));
        }
        let anchors = (0..24).map(|i| curve(i % 5, 140 + 17 * i)).collect();
        (lines, anchors)
    }

    #[test]
    fn labels_keep_off_the_drawn_lines() {
        let area = (50, 20, 1150, 700);
        let (lines, anchors) = crowded();
        let sizes = vec![(34, 24); anchors.len()];
        let avoid = Avoid {
            lines: &lines,
            pad: 1,
            ..Avoid::default()
        };
        let placed = place_labels(&anchors, &sizes, area, avoid, 4, 6);
        let boxes = check_boxes(&placed, &anchors, area, &[]);
        assert_eq!(boxes.len(), anchors.len(), "a label was left out");
        let ink = Ink::new(&lines, 1);
        for b in &boxes {
            assert_eq!(ink.covered(*b), 0.0, "{b:?} covers a line");
        }
        // No leader line crosses a label.
        for (p, spot) in anchors.iter().zip(&placed) {
            let (r, leader) = spot.unwrap();
            if leader {
                let s = (*p, nearest_on_box(r, *p));
                assert!(
                    boxes
                        .iter()
                        .all(|b| *b == r || clip_to(s, *b, 0.0).is_none())
                );
            }
        }
        // Blind to the lines, the placer puts labels on them: the check above can fail.
        let blind = place_labels(&anchors, &sizes, area, Avoid::default(), 4, 6);
        let covering = blind
            .iter()
            .flatten()
            .filter(|p| ink.covered(p.0) > 0.0)
            .count();
        assert!(covering >= 5, "only {covering} labels on lines");
    }

    #[test]
    fn a_label_with_no_free_place_covers_the_least_line() {
        // Horizontal lines every 8 px in the right half of the area, every 16 px in its left
        // half: every box meets a line; the label goes left, where it meets just one.
        let area = (0, 0, 200, 200);
        let mut lines: Vec<Segment> = (0..25).map(|k| ((100, 8 * k), (199, 8 * k))).collect();
        lines.extend((0..13).map(|k| ((0, 16 * k + 4), (99, 16 * k + 4))));
        let avoid = Avoid {
            lines: &lines,
            pad: 1,
            ..Avoid::default()
        };
        let placed = place_labels(&[(100, 100)], &[(30, 18)], area, avoid, 4, 6);
        let (r, _) = placed[0].expect("a place covering some line");
        assert!(r.2 <= 100, "{r:?} is not in the sparse half");
        let ink = Ink::new(&lines, 1);
        let c = ink.covered(r);
        assert!(c > 0.0 && c <= 31.0, "{r:?} covers {c} px");
    }

    #[test]
    fn the_ink_in_a_box_is_the_length_of_line_inside() {
        let ink = Ink::new(
            &[((0, 10), (100, 10)), ((50, 0), (50, 100)), ((0, 0), (0, 1))],
            0,
        );
        // The box [20, 29] x [5, 14] holds 9 px of the horizontal line, none of the others.
        assert!((ink.covered((20, 5, 30, 15)) - 9.0).abs() < 1e-9);
        assert!((ink.covered((45, 5, 55, 15)) - 18.0).abs() < 1e-9);
        assert_eq!(ink.covered((60, 20, 90, 90)), 0.0);
    }

    #[test]
    fn a_lone_label_sits_at_its_point_without_a_leader() {
        let placed = place_labels(
            &[(500, 400)],
            &[(30, 18)],
            (0, 0, 1000, 800),
            Avoid::default(),
            4,
            7,
        );
        let (r, leader) = placed[0].unwrap();
        assert_eq!(r, (507, 375, 537, 393));
        assert!(!leader);
        assert_eq!(nearest_on_box(r, (500, 400)), (507, 392));
    }

    #[test]
    fn a_label_with_no_room_is_left_out() {
        let placed = place_labels(
            &[(10, 10)],
            &[(300, 18)],
            (0, 0, 100, 100),
            Avoid::default(),
            4,
            7,
        );
        assert!(placed[0].is_none());
    }
}
