//! Checks of the drawn figures by their pixels: legend swatches have the colours of their
//! lines, coinciding series both show, an up and down sweep's hysteresis window is drawn in
//! one sweep's colour, split sweeps go in columns of their own, panel heights follow content, the PNG carries its resolution, and an empty explicit
//! range is reported.

use std::path::PathBuf;

use hunting_report::plot::{
    BranchLine, BranchPlot, Colour, DEFAULT_DPI, Marker, Overlap, Panels, PlotWarning, ScatterPlot,
    Series, SweepPair, branches, scatter,
};

/// A fresh folder under the system temp dir, unique to this process and test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hunting-figures-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The decoded RGB image: width, height and pixels row by row.
fn pixels(path: &PathBuf) -> (usize, usize, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let px = buf[..info.buffer_size()]
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    (info.width as usize, info.height as usize, px)
}

/// How many pixels of exactly colour `c` lie in rows `rows`.
fn count(img: &(usize, usize, Vec<[u8; 3]>), rows: std::ops::Range<usize>, c: [u8; 3]) -> usize {
    let (w, _, px) = img;
    rows.flat_map(|r| px[r * w..(r + 1) * w].iter())
        .filter(|p| **p == c)
        .count()
}

const RED: [u8; 3] = [200, 30, 30];
const GREEN: [u8; 3] = [30, 170, 30];
const BLUE: [u8; 3] = [30, 30, 200];

fn rgb(c: [u8; 3]) -> Colour {
    Colour::Rgb(c[0], c[1], c[2])
}

fn branch(label: &str, colour: [u8; 3], level: f64) -> BranchLine {
    let points: Vec<(f64, f64)> = (0..50)
        .map(|i| (10.0 + 0.1 * i as f64, level + 1e-4 * i as f64))
        .collect();
    BranchLine {
        label: label.into(),
        stable: vec![true; points.len()],
        points,
        colour: rgb(colour),
    }
}

#[test]
fn follow_legend_swatches_are_the_colours_of_their_lines() {
    let dir = scratch("swatch");
    let path = dir.join("follow.png");
    // Family "alpha": a red branch and an unnamed green one given to the family, which must
    // therefore be drawn red; family "beta": blue.
    let plot = BranchPlot {
        x_label: "speed V [m/s]".into(),
        y_label: "amplitude max x₁ [m]".into(),
        branches: vec![
            branch("alpha", RED, 0.002),
            branch("", GREEN, 0.004),
            branch("beta", BLUE, 0.006),
        ],
        families: vec!["alpha".into(), "alpha".into()],
        special: vec![(12.0, 0.0062, "PD".into())],
        ..BranchPlot::default()
    };
    branches(&path, &plot).unwrap();
    let img = pixels(&path);
    let h = img.1;
    // The legend is below the plot: the bottom 8 % of the image; the data above 80 %.
    let legend = (h * 92 / 100)..h;
    let data = 0..(h * 80 / 100);
    for c in [RED, BLUE] {
        assert!(
            count(&img, legend.clone(), c) >= 20,
            "{c:?}: no legend swatch"
        );
        assert!(count(&img, data.clone(), c) >= 100, "{c:?}: no line");
    }
    assert_eq!(
        count(&img, 0..h, GREEN),
        0,
        "a branch of family alpha is not red"
    );
    // Every family is named once, the unnamed branch adds no entry.
    let svg = dir.join("follow.svg");
    branches(&svg, &plot).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    let named = |name: &str| text.lines().filter(|l| l.trim() == name).count();
    assert_eq!(named("alpha"), 1, "alpha named once");
    assert_eq!(named("beta"), 1, "beta named once");
    assert!(!text.contains("other branches"));
}

fn sweeps(overlap: Overlap) -> ScatterPlot {
    let points: Vec<(f64, f64)> = (0..40)
        .flat_map(|i| (0..5).map(move |k| (10.0 + 0.1 * i as f64, 0.008 + 2e-4 * k as f64)))
        .collect();
    up_and_down(points, Marker::Dot(1)).with_overlap(overlap)
}

/// An amplitude diagram of two identical sweeps, up in blue drawn first, down in red.
fn up_and_down(points: Vec<(f64, f64)>, marker: Marker) -> ScatterPlot {
    ScatterPlot {
        x_label: "speed V [m/s]".into(),
        y_label: "x₁ at the maxima [m]".into(),
        series: vec![
            Series::new("maxima (up)", points.clone())
                .colour(rgb(BLUE))
                .marker(marker),
            Series::new("maxima (down)", points)
                .colour(rgb(RED))
                .marker(marker),
        ],
        ..ScatterPlot::default()
    }
}

/// A decoded image: width, height and pixels row by row.
type Image = (usize, usize, Vec<[u8; 3]>);

/// Draws `plot` as a PNG in a fresh folder `name`; returns the file, its pixels and the rows
/// above the legend (the top 85 %).
fn drawn(name: &str, plot: &ScatterPlot) -> (PathBuf, Image, std::ops::Range<usize>) {
    let path = scratch(name).join(format!("{name}.png"));
    scatter(&path, plot).unwrap();
    let img = pixels(&path);
    let data = 0..(img.1 * 85 / 100);
    (path, img, data)
}

#[test]
fn coinciding_up_and_down_sweeps_both_show() {
    let (path, img, data) = drawn("dodge", &sweeps(Overlap::Dodge));
    let (up, down) = (
        count(&img, data.clone(), BLUE),
        count(&img, data.clone(), RED),
    );
    // 200 points of each, a dot of radius 1 covers several pixels.
    assert!(up >= 200 && down >= 200, "up {up} px, down {down} px");
    // Painted over, the up sweep vanishes: the check above can fail.
    scatter(&path, &sweeps(Overlap::Overdraw)).unwrap();
    let img = pixels(&path);
    assert_eq!(count(&img, data, BLUE), 0);
}

/// A generator of uniform numbers in [0, 1) (a linear congruential generator).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A full-report sweep, as figure 7: 500 speeds from 13.5 to 14.2 m/s, `per` maxima each,
/// up and down identical, on a periodic curve (the first 200 speeds) and a chaotic band.
fn dense_sweeps(per: usize, marker: Marker) -> ScatterPlot {
    let mut uniform = uniform(12345);
    let points: Vec<(f64, f64)> = (0..500)
        .flat_map(|i| {
            let v = 13.5 + 0.7 * i as f64 / 499.0;
            let chaotic = i >= 200;
            (0..per)
                .map(|_| {
                    let y = if chaotic {
                        9.0e-3 + 2e-4 * uniform()
                    } else {
                        8.7e-3 + 6e-4 * (v - 13.5)
                    };
                    (v, y)
                })
                .collect::<Vec<_>>()
        })
        .collect();
    up_and_down(points, marker).with_panels(Panels::Single)
}

#[test]
fn dense_coinciding_sweeps_interleave_column_by_column() {
    let dir = scratch("dense");
    let path = dir.join("dense.png");
    // 300 maxima per speed in single pixels (the full report's figure 7), and 30 per speed
    // in dots of radius 1 (a sweep of fewer points).
    for (per, marker) in [(300, Marker::Pixel), (30, Marker::Dot(1))] {
        scatter(&path, &dense_sweeps(per, marker)).unwrap();
        let img = pixels(&path);
        let data = 0..(img.1 * 85 / 100);
        let (up, down) = (
            count(&img, data.clone(), BLUE),
            count(&img, data.clone(), RED),
        );
        // Interleaved, each sweep keeps a good part of its own pixels: at least a quarter of
        // the two (single pixels: about a half; dots 3 px wide on columns 2 px apart overlap).
        assert!(
            4 * up.min(down) >= up + down,
            "{marker:?}: up {up} px, down {down} px"
        );
        // The same data painted over: the up sweep is (all but) gone, so the check can fail.
        let over = dense_sweeps(per, marker).with_overlap(Overlap::Overdraw);
        scatter(&path, &over).unwrap();
        let img = pixels(&path);
        assert!(count(&img, data, BLUE) < up / 10, "{marker:?}");
    }
}

const DARK: [u8; 3] = [70, 20, 90];

/// A sweep with a hysteresis window, 100 maxima per speed on 200 speeds from 10 to 12 m/s,
/// up in blue, down in red, as one pair (both in `DARK`, a colour no anti-aliased text has): a chaotic band 8.8 to 9.2 mm that
/// each sweep samples independently from 10 to 11 m/s; from 11 to 11.5 m/s the up sweep on
/// a periodic orbit at 9.6 mm and the down sweep still on the band; from 11.5 to 12 m/s the
/// down sweep alone.
fn hysteresis(overlap: Overlap) -> ScatterPlot {
    let mut u = uniform(777);
    let (mut up, mut down) = (Vec::new(), Vec::new());
    for i in 0..200 {
        let v = 10.0 + 2.0 * i as f64 / 199.0;
        for _ in 0..100 {
            if v < 11.0 {
                up.push((v, 8.8e-3 + 4e-4 * u()));
            } else if v < 11.5 {
                up.push((v, 9.6e-3));
            }
            down.push((v, 8.8e-3 + 4e-4 * u()));
        }
    }
    let mut plot = up_and_down(Vec::new(), Marker::Pixel);
    plot.series[0].points = up;
    plot.series[1].points = down;
    ScatterPlot {
        pairs: vec![SweepPair {
            colour: rgb(DARK),
            ..SweepPair::new(0, 1, "maxima (up and down)")
        }],
        overlap,
        panels: Panels::Single,
        ..plot
    }
}

/// The first and last column holding colour `c` in rows `rows` (`None`: no such pixel).
fn columns_of(img: &Image, rows: std::ops::Range<usize>, c: [u8; 3]) -> Option<(usize, usize)> {
    let (w, _, px) = img;
    let cols: Vec<usize> = rows
        .flat_map(|r| (0..*w).filter(move |&x| px[r * w + x] == c))
        .collect();
    Some((*cols.iter().min()?, *cols.iter().max()?))
}

#[test]
fn coverage_shows_the_hysteresis_window_in_one_sweeps_colour() {
    let (path, img, data) = drawn("coverage", &hysteresis(Overlap::Coverage));
    // The band both sweeps sample, 10 to 11 m/s: "both"; the down sweep's band 11 to 12 m/s:
    // red, as wide again; the up sweep's orbit 11 to 11.5 m/s: blue, in the left half of it.
    let both = columns_of(&img, data.clone(), DARK).expect("no pixel of both sweeps");
    let down = columns_of(&img, data.clone(), RED).expect("no down-only pixel");
    let (wb, wd) = (both.1 - both.0, down.1 - both.1);
    assert!(wb * 10 > wd * 9 && wb * 10 < wd * 11, "{both:?} {down:?}");
    let (w, px) = (img.0, &img.2);
    let within = |cols: (usize, usize), c: [u8; 3]| {
        data.clone()
            .flat_map(|r| px[r * w + cols.0..=r * w + cols.1].iter())
            .filter(|p| **p == c)
            .count()
    };
    let mid = both.1 + wd / 2;
    let window = (both.1 + 3, mid - 3);
    assert!(within(window, BLUE) >= 40, "{window:?}: no up orbit");
    assert_eq!(within(window, DARK), 0, "{window:?}");
    assert!(within(window, RED) > 1000, "{window:?}: no down band");
    assert_eq!(within((mid + 3, down.1), BLUE), 0);
    // Independent samples of one band rarely share a pixel, yet the band is "both" (by
    // nearness), not speckled with the sweeps' own colours.
    let (dark, own) = (within(both, DARK), within(both, BLUE) + within(both, RED));
    assert!(
        dark > 2000 && own * 50 < dark,
        "both {dark} px, own colours {own} px"
    );
    // The up sweep's orbit at 9.6 mm lies above every pixel of the band.
    let rows_in = |cols: (usize, usize), c: [u8; 3]| -> Vec<usize> {
        data.clone()
            .filter(|&r| px[r * w + cols.0..=r * w + cols.1].contains(&c))
            .collect()
    };
    let (orbit, band) = (rows_in(window, BLUE), rows_in(both, DARK));
    assert!(orbit.last() < band.first(), "blue below the band");
    // Dodged, no pixel has the colour of both (the check above can fail).
    scatter(&path, &hysteresis(Overlap::Dodge)).unwrap();
    assert_eq!(count(&pixels(&path), data, DARK), 0);
}

#[test]
fn split_draws_each_sweep_in_its_own_column() {
    let (path, img, data) = drawn("split", &hysteresis(Overlap::Split));
    let half = img.0 / 2;
    let up = columns_of(&img, data.clone(), BLUE).expect("no up pixel");
    let down = columns_of(&img, data.clone(), RED).expect("no down pixel");
    assert!(up.1 < half && down.0 > half, "{up:?} {down:?}");
    assert_eq!(count(&img, data, DARK), 0);
    // Each column's legend names its own sweep.
    let svg = path.with_extension("svg");
    scatter(&svg, &hysteresis(Overlap::Split)).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("maxima (up)") && text.contains("maxima (down)"));
    assert!(!text.contains("up and down"));
}

/// The rows of the horizontal frame lines (over half the width black), runs of adjacent
/// rows merged: the top and bottom of each stacked panel.
fn frame_rows(img: &Image) -> Vec<usize> {
    let mut rows: Vec<usize> = (0..img.1)
        .filter(|&r| 2 * count(img, r..r + 1, [0, 0, 0]) > img.0)
        .collect();
    rows.dedup_by(|b, a| *b == *a + 1);
    rows
}

#[test]
fn a_flat_level_gets_less_height_than_a_band_with_spread() {
    // 300 speeds: the trivial solution at 0 all along, a chaotic band near 9 mm.
    let mut u = uniform(99);
    let points: Vec<(f64, f64)> = (0..300)
        .flat_map(|i| {
            let v = 10.0 + 0.01 * i as f64;
            let band: Vec<(f64, f64)> = (0..20).map(|_| (v, 8.8e-3 + 4e-4 * u())).collect();
            band.into_iter().chain(std::iter::repeat_n((v, 0.0), 20))
        })
        .collect();
    let plot = ScatterPlot {
        series: vec![Series::new("maxima", points).marker(Marker::Pixel)],
        ..up_and_down(Vec::new(), Marker::Pixel)
    };
    let rows = frame_rows(&drawn("heights", &plot).1);
    assert_eq!(rows.len(), 4, "two panels: {rows:?}");
    let (band, level) = (rows[1] - rows[0], rows[3] - rows[2]);
    // The level's share of the plotting height is the minimum, a fifth.
    let share = level as f64 / (band + level) as f64;
    assert!(
        (share - 0.2).abs() < 0.02,
        "band {band} px, level {level} px"
    );
}

#[test]
fn png_carries_its_resolution() {
    let dir = scratch("dpi");
    let path = dir.join("dpi.png");
    for dpi in [DEFAULT_DPI, 300] {
        scatter(&path, &sweeps(Overlap::Dodge).with_dpi(dpi)).unwrap();
        let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
        let reader = decoder.read_info().unwrap();
        let dims = reader.info().pixel_dims.expect("no pHYs chunk");
        let per_metre = (f64::from(dpi) / 0.0254).round() as u32;
        assert_eq!((dims.xppu, dims.yppu), (per_metre, per_metre));
        assert_eq!(dims.unit, png::Unit::Meter);
    }
}

#[test]
fn an_explicit_range_without_data_is_reported() {
    let dir = scratch("empty");
    let path = dir.join("empty.png");
    let w = scatter(&path, &sweeps(Overlap::Dodge)).unwrap();
    assert!(w.is_empty(), "{w:?}");
    let plot = sweeps(Overlap::Dodge).with_y_range(Some((0.02, 0.03)));
    let w = scatter(&path, &plot).unwrap();
    assert_eq!(
        w,
        vec![PlotWarning::EmptyRange {
            axis: "y",
            range: (0.02, 0.03)
        }]
    );
    let plot = BranchPlot {
        branches: vec![branch("alpha", RED, 0.002)],
        x_range: Some((50.0, 60.0)),
        ..BranchPlot::default()
    };
    let w = branches(&path, &plot).unwrap();
    assert!(
        matches!(w[..], [PlotWarning::EmptyRange { axis: "x", .. }]),
        "{w:?}"
    );
}

/// How many pixels of exactly colour `c` lie in columns `cols` (all rows).
fn count_cols(
    img: &(usize, usize, Vec<[u8; 3]>),
    cols: std::ops::Range<usize>,
    c: [u8; 3],
) -> usize {
    let (w, h, px) = img;
    (0..*h)
        .flat_map(|r| px[r * w + cols.start..r * w + cols.end].iter())
        .filter(|p| **p == c)
        .count()
}

#[test]
fn a_detail_panel_shows_the_cluster_beside_the_whole_map() {
    let dir = scratch("zoom");
    let path = dir.join("zoom.png");
    // A long red diagonal run and a small blue cluster at its upper end.
    let run: Vec<(f64, f64)> = (0..100).map(|i| (i as f64, i as f64 + 0.5)).collect();
    let cluster: Vec<(f64, f64)> = (0..100)
        .map(|i| (99.0 + 0.01 * i as f64, 99.0 + 0.01 * (i % 10) as f64))
        .collect();
    let plot = ScatterPlot {
        series: vec![
            Series::new("run", run).colour(rgb(RED)),
            Series::new("cluster", cluster)
                .colour(rgb(BLUE))
                .marker(Marker::Dot(1)),
        ],
        diagonal: true,
        zoom: Some(((98.9, 100.1), (98.9, 100.1))),
        ..ScatterPlot::default()
    };
    let w = scatter(&path, &plot).unwrap();
    assert!(w.is_empty(), "{w:?}");
    let img = pixels(&path);
    let half = img.0 * 56 / 100;
    // In the whole map the cluster is a few pixels; the detail panel spreads it out.
    let left = count_cols(&img, 0..half, BLUE);
    let right = count_cols(&img, half..img.0, BLUE);
    assert!(
        right > 5 * left.max(1),
        "detail {right} px against {left} px"
    );
    // The red run shows in the whole map; in the detail panel at most its last point.
    assert!(count_cols(&img, 0..half, RED) > 200);
    // Without the zoom the right part of the image holds the red run too.
    let single = dir.join("single.png");
    scatter(&single, &ScatterPlot { zoom: None, ..plot }).unwrap();
    let img = pixels(&single);
    assert!(count_cols(&img, half..img.0, RED) > 100);
    assert!(count_cols(&img, half..img.0, BLUE) < right);
}

#[test]
fn millimetres_apply_to_lengths_only() {
    let dir = scratch("units");
    let path = dir.join("units.svg");
    let plot = ScatterPlot {
        x_label: "speed V [m/s]".into(),
        y_label: "x1 [m]".into(),
        series: vec![Series::new("a", vec![(10.0, 0.005), (20.0, 0.008)])],
        ..ScatterPlot::default()
    }
    .with_units(hunting_report::plot::AxisUnits::Milli);
    scatter(&path, &plot).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.contains("x1 [mm]") && svg.contains("speed V [m/s]"));
    // The speed ticks stay in m/s (20, not 20000); the lengths are in mm (8, not 0.008).
    let texts: Vec<&str> = svg.lines().map(str::trim).collect();
    assert!(texts.contains(&"20"), "speed ticks in m/s");
    assert!(
        texts.contains(&"8.0") || texts.contains(&"8"),
        "lengths in mm"
    );
    assert!(!texts.contains(&"20000") && !texts.contains(&"0.008"));
}

#[test]
fn reference_lines_are_named_in_the_legend_below_the_data() {
    let dir = scratch("reflines");
    let path = dir.join("reflines.svg");
    let mut plot = sweeps(Overlap::Dodge);
    plot.hlines = vec![(0.0091, "δ (flange)".into())];
    scatter(&path, &plot).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = svg.lines().collect();
    let at: Vec<usize> = (1..lines.len())
        .filter(|&i| lines[i].trim() == "δ (flange)")
        .collect();
    assert_eq!(at.len(), 1, "named once");
    // The text's y attribute: in the legend rows at the bottom of the 800 px image.
    let tag = lines[at[0] - 1];
    let y: f64 = tag
        .split("y=\"")
        .nth(1)
        .unwrap()
        .split('"')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(y > 720.0, "the name sits at y = {y}, inside the data");
}

/// The positions (x, y attributes) of the SVG texts equal to `text`.
fn text_at(svg: &str, text: &str) -> Vec<(f64, f64)> {
    let lines: Vec<&str> = svg.lines().collect();
    let attr = |tag: &str, name: &str| -> f64 {
        tag.split(&format!(" {name}=\""))
            .nth(1)
            .and_then(|t| t.split('"').next())
            .and_then(|t| t.parse().ok())
            .unwrap_or(f64::NAN)
    };
    (1..lines.len())
        .filter(|&i| lines[i].trim() == text)
        .map(|i| (attr(lines[i - 1], "x"), attr(lines[i - 1], "y")))
        .collect()
}

#[test]
fn the_crowd_of_special_points_is_labelled_in_an_inset() {
    let dir = scratch("inset");
    let path = dir.join("inset.svg");
    // A branch rising from the Hopf point at 10 m/s to 9 mm and on to 10.3 mm at 50 m/s;
    // ten special points crowd between 10 and 10.7 m/s, three lie far apart.
    let mut points = vec![(10.0, 0.0), (10.0, 9.0e-3)];
    points.extend((1..=40).map(|i| (10.0 + i as f64, 9.0e-3 + 1.3e-3 * i as f64 / 40.0)));
    let line = BranchLine {
        label: "symmetric orbits".into(),
        stable: vec![true; points.len()],
        points,
        colour: rgb(BLUE),
    };
    let mut special: Vec<(f64, f64, String)> = (0..10)
        .map(|i| {
            (
                10.0 + 0.07 * i as f64,
                9.0e-3 + 2e-5 * i as f64,
                format!("A{i}"),
            )
        })
        .collect();
    special.extend([
        (20.0, 9.3e-3, "F1".to_string()),
        (35.0, 9.8e-3, "F2".to_string()),
        (50.0, 1.03e-2, "F3".to_string()),
        (10.0, 0.0, "H".to_string()),
    ]);
    let plot = BranchPlot {
        title: "crowd".into(),
        x_label: "speed V [m/s]".into(),
        y_label: "amplitude max x₁ [m]".into(),
        branches: vec![line],
        special,
        ..BranchPlot::default()
    };
    let w = branches(&path, &plot).unwrap();
    assert!(w.is_empty(), "{w:?}");
    let svg = std::fs::read_to_string(&path).unwrap();
    // The inset is the right 40 % of the upper 55 % of the 1200 x 800 image.
    let in_inset = |p: (f64, f64)| p.0 > 720.0 && p.1 < 440.0;
    for i in 0..10 {
        let at = text_at(&svg, &format!("A{i}"));
        assert_eq!(at.len(), 1, "A{i} labelled {} times", at.len());
        assert!(in_inset(at[0]), "A{i} at {:?}, outside the inset", at[0]);
    }
    for name in ["F1", "F2", "F3", "H"] {
        let at = text_at(&svg, name);
        assert_eq!(at.len(), 1, "{name} labelled {} times", at.len());
        assert!(!in_inset(at[0]), "{name} at {:?}, in the inset", at[0]);
    }
    // The main panel outlines the inset's region and names it.
    let named = text_at(&svg, "inset");
    assert_eq!(
        named.len(),
        1,
        "the inset's region named {} times",
        named.len()
    );
    assert!(named[0].0 < 720.0 && named[0].1 < 440.0, "{:?}", named[0]);
    let png = dir.join("inset.png");
    branches(&png, &plot).unwrap();
    let img = pixels(&png);
    // The outline's grey dashes (120, 120, 120), in the main panel (left 60 % of the upper
    // part).
    let outline = |img: &(usize, usize, Vec<[u8; 3]>)| dashes(img, (0..700, 60..440), OUTLINE);
    assert!(outline(&img) >= 20, "no outline: {} px", outline(&img));
    // One panel only: every label in the whole diagram, none to the right of an inset.
    let single = plot.with_zoom(hunting_report::plot::Panels::Single, None);
    branches(&path, &single).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    let inside = (0..10)
        .flat_map(|i| text_at(&svg, &format!("A{i}")))
        .filter(|p| in_inset(*p))
        .count();
    assert!(
        inside < 10,
        "without the inset the crowd's labels sit at their points"
    );
    assert!(text_at(&svg, "inset").is_empty());
    branches(&png, &single).unwrap();
    assert_eq!(outline(&pixels(&png)), 0, "an outline without an inset");
}

/// The grey of the outline of a zoomed region.
const OUTLINE: [u8; 3] = [120, 120, 120];

/// How many pixels of exactly colour `c` in the region (columns, rows) lie on horizontal or
/// vertical runs of at least 5 such pixels: lines and dashes, not the grey edges of text.
fn dashes(
    img: &(usize, usize, Vec<[u8; 3]>),
    (cols, rows): (std::ops::Range<usize>, std::ops::Range<usize>),
    c: [u8; 3],
) -> usize {
    let (w, _, px) = img;
    let at = |x: usize, y: usize| px[y * w + x] == c;
    let run = |len: &mut usize, total: &mut usize, on: bool| {
        if on {
            *len += 1;
        } else {
            if *len >= 5 {
                *total += *len;
            }
            *len = 0;
        }
    };
    let mut total = 0;
    for y in rows.clone() {
        let mut len = 0;
        for x in cols.clone() {
            run(&mut len, &mut total, at(x, y));
        }
        run(&mut len, &mut total, false);
    }
    for x in cols {
        let mut len = 0;
        for y in rows.clone() {
            run(&mut len, &mut total, at(x, y));
        }
        run(&mut len, &mut total, false);
    }
    total
}

/// A crowded follow diagram: four branches of distinct colours fanning out from (10 m/s,
/// 9 mm), as the follow diagram's between 10 and 20 m/s, one partly unstable, with 24
/// special points on them; `labelled`: the points carry labels, else none.
fn fan(labelled: bool) -> BranchPlot {
    let colours = [RED, GREEN, BLUE, [200, 120, 0]];
    let level = |k: usize, v: f64| 9.0e-3 + (0.2e-3 + 0.15e-3 * k as f64) * (v - 10.0).sqrt();
    let branches = colours
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            let points: Vec<(f64, f64)> = (0..200)
                .map(|i| {
                    let v = 10.0 + 0.1 * i as f64;
                    (v, level(k, v))
                })
                .collect();
            BranchLine {
                label: format!("family {k}"),
                stable: (0..200).map(|i| k != 1 || i < 100).collect(),
                points,
                colour: rgb(c),
            }
        })
        .collect();
    let kinds = ["G", "SB", "PD", "LP", "BP"];
    let special = (0..24)
        .map(|i| {
            let v = 10.3 + 0.2 * i as f64;
            let label = if labelled { kinds[i % 5] } else { "" };
            (v, level(i % 4, v), label.to_string())
        })
        .collect();
    BranchPlot {
        x_label: "speed V [m/s]".into(),
        y_label: "amplitude max x₁ [m]".into(),
        branches,
        special,
        ..BranchPlot::default()
    }
    .with_zoom(hunting_report::plot::Panels::Single, None)
}

#[test]
fn follow_labels_hide_no_branch_line() {
    let dir = scratch("fan");
    let (with, without) = (dir.join("with.png"), dir.join("without.png"));
    let w = branches(&with, &fan(true)).unwrap();
    assert!(w.is_empty(), "{w:?}");
    branches(&without, &fan(false)).unwrap();
    let (a, b) = (pixels(&with), pixels(&without));
    // Every branch keeps its pixels: a label's box (drawn on white) covers none of them;
    // only the thin leader lines, drawn over the branches, take a few where they cross.
    for c in [RED, GREEN, BLUE, [200, 120, 0]] {
        let (kept, all) = (count(&a, 0..a.1, c), count(&b, 0..b.1, c));
        assert!(all > 500, "{c:?}: {all} px");
        assert!(1000 * kept >= 998 * all, "{c:?}: {kept} of {all} px left");
    }
}

#[test]
fn stability_swatches_are_grey_not_a_family_colour() {
    let dir = scratch("stability");
    let path = dir.join("stability.png");
    let plot = fan(false);
    branches(&path, &plot).unwrap();
    let img = pixels(&path);
    let h = img.1;
    const GREY: [u8; 3] = [130, 130, 130];
    // Two swatches (solid and dashed) in the legend rows, no such lines in the data.
    let w = img.0;
    assert!(
        dashes(&img, (0..w, (h * 90 / 100)..h), GREY) >= 40,
        "no grey swatches"
    );
    assert_eq!(dashes(&img, (0..w, 0..(h * 85 / 100)), GREY), 0);
}

#[test]
fn coinciding_special_points_share_one_label() {
    let dir = scratch("coincide");
    let path = dir.join("coincide.svg");
    let mut plot = fan(false);
    // A grazing, a symmetry-breaking and a second grazing point 0.001 m/s apart, and a
    // period doubling far from them.
    plot.special = vec![
        (15.0, 9.4e-3, "G".into()),
        (15.001, 9.4e-3, "SB".into()),
        (15.002, 9.4e-3, "G".into()),
        (25.0, 9.6e-3, "PD".into()),
    ];
    branches(&path, &plot).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text_at(&svg, "G/SB").len(),
        1,
        "one label for the three points"
    );
    assert!(text_at(&svg, "G").is_empty() && text_at(&svg, "SB").is_empty());
    assert_eq!(text_at(&svg, "PD").len(), 1);
}
