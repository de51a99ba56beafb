//! Placement of point labels so that no two overlap and none leaves the plot.
//!
//! A greedy placer (in the spirit of Imhof's rules, "Positioning names on maps", The American
//! Cartographer 2 (1975) 128-144): labels are taken in order; each tries positions on rings
//! of growing distance around its point, in the order upper right, upper left, lower right,
//! lower left, above, below, right, left, and takes the first whose box (a) lies inside the
//! plotting rectangle and (b) overlaps no box already taken: earlier labels, fixed
//! obstacles (the legend, reference-line labels) and the markers of all points. A label moved
//! beyond the first ring gets a leader line to its point. A label with no free position
//! within `MAX_RINGS` rings is left out (reported to the caller as a warning), never drawn
//! on top of another.

/// A box in device pixels: left, top, right, bottom (right and bottom exclusive).
pub type Rect = (i32, i32, i32, i32);

/// The number of rings tried around a point before a label is left out.
const MAX_RINGS: i32 = 14;

/// Whether two boxes overlap (touching edges do not overlap).
pub fn overlaps(a: Rect, b: Rect) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

fn inside(r: Rect, area: Rect) -> bool {
    r.0 >= area.0 && r.1 >= area.1 && r.2 <= area.2 && r.3 <= area.3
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

/// Places labels of the given sizes `(w, h)` next to their points `anchors` (device pixels)
/// inside `area`, avoiding `obstacles` and markers of half-width `marker` around every
/// anchor; `gap` is the distance of the first ring. Returns for each label its box and
/// whether it needs a leader line, or `None` when it found no free place.
pub fn place_labels(
    anchors: &[(i32, i32)],
    sizes: &[(i32, i32)],
    area: Rect,
    obstacles: &[Rect],
    marker: i32,
    gap: i32,
) -> Vec<Option<(Rect, bool)>> {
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
    let mut taken: Vec<Rect> = obstacles.to_vec();
    taken.extend(anchors.iter().map(|p| {
        (
            p.0 - marker,
            p.1 - marker,
            p.0 + marker + 1,
            p.1 + marker + 1,
        )
    }));
    let gap = gap.max(1);
    let mut out = Vec::with_capacity(anchors.len());
    for (&p, &size) in anchors.iter().zip(sizes) {
        let found = (0..MAX_RINGS).find_map(|ring| {
            let d = gap + ring * (gap + size.1 / 2);
            DIRS.iter()
                .map(|&dir| candidate(p, size, d, dir))
                .find(|&r| inside(r, area) && !taken.iter().any(|&t| overlaps(r, t)))
                .map(|r| (r, ring > 0))
        });
        if let Some((r, _)) = found {
            taken.push(r);
        }
        out.push(found);
    }
    out
}

/// The point of box `r` nearest to `p`: where a leader line from `p` ends.
pub fn nearest_on_box(r: Rect, p: (i32, i32)) -> (i32, i32) {
    (p.0.clamp(r.0, r.2 - 1), p.1.clamp(r.1, r.3 - 1))
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let placed = place_labels(&anchors, &sizes, area, &[legend], 4, 7);
        let boxes: Vec<Rect> = placed.iter().flatten().map(|p| p.0).collect();
        assert!(boxes.len() >= 24, "only {} of 26 placed", boxes.len());
        for (i, a) in boxes.iter().enumerate() {
            assert!(inside(*a, area), "{a:?} leaves {area:?}");
            assert!(!overlaps(*a, legend), "{a:?} covers the legend");
            for b in &boxes[i + 1..] {
                assert!(!overlaps(*a, *b), "{a:?} overlaps {b:?}");
            }
            for p in &anchors {
                let m = (p.0 - 4, p.1 - 4, p.0 + 5, p.1 + 5);
                assert!(!overlaps(*a, m), "{a:?} covers the marker at {p:?}");
            }
        }
        // The size of each box is the size asked for.
        for (p, s) in placed.iter().zip(&sizes) {
            if let Some((r, _)) = p {
                assert_eq!((r.2 - r.0, r.3 - r.1), *s);
            }
        }
    }

    #[test]
    fn a_lone_label_sits_at_its_point_without_a_leader() {
        let placed = place_labels(&[(500, 400)], &[(30, 18)], (0, 0, 1000, 800), &[], 4, 7);
        let (r, leader) = placed[0].unwrap();
        assert_eq!(r, (507, 375, 537, 393));
        assert!(!leader);
        assert_eq!(nearest_on_box(r, (500, 400)), (507, 392));
    }

    #[test]
    fn a_label_with_no_room_is_left_out() {
        let placed = place_labels(&[(10, 10)], &[(300, 18)], (0, 0, 100, 100), &[], 4, 7);
        assert!(placed[0].is_none());
    }
}
