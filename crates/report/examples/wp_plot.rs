//! Draws a work-precision diagram (log10 error against log10 CPU time, one line per method)
//! from the CSVs of `bench/work_precision.sh` (columns `method,rtol,cpu_ms,error,...`; lines
//! starting with `#` are comments). Points with a zero or non-finite error are left out.
//!
//! ```text
//! cargo run --release -p hunting-report --example wp_plot -- OUT.png "TITLE" "ERROR LABEL" A.csv [B.csv ...]
//! ```

use std::collections::BTreeMap;

use hunting_report::plot::{Colour, Curve, Legend, LinePlot, Marker, line_xy};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 4 {
        return Err("usage: wp_plot OUT.png TITLE ERROR_LABEL A.csv [B.csv ...]".into());
    }
    hunting_report::register_font()?;
    let mut lines: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    for file in &args[3..] {
        let text = std::fs::read_to_string(file)?;
        for row in text.lines().filter(|l| !l.starts_with('#')).skip(1) {
            let f: Vec<&str> = row.split(',').collect();
            let (Some(m), Some(cpu), Some(err)) = (f.first(), f.get(2), f.get(3)) else {
                continue;
            };
            let (cpu, err): (f64, f64) = (cpu.parse()?, err.parse()?);
            if !order.iter().any(|o| o == m) {
                order.push(m.to_string());
            }
            if err > 0.0 && err.is_finite() && cpu > 0.0 {
                lines
                    .entry(m.to_string())
                    .or_default()
                    .push((cpu.log10(), err.log10()));
            }
        }
    }
    // One colour per method in every figure (peers dashed).
    let known = [
        "dop853",
        "verner65",
        "stiff",
        "auto",
        "de-dop853",
        "de-dopri5",
        "de-rkv656e",
        "os-dop853",
        "os-dopri5",
    ];
    let curves = order
        .iter()
        .enumerate()
        .filter_map(|(i, m)| {
            let pts = lines.get(m)?.clone();
            let k = known.iter().position(|n| n == m).unwrap_or(i);
            Some(Curve {
                colour: Colour::Palette(k),
                dashed: k >= 4,
                marker: Some(Marker::Dot(4)),
                ..Curve::new(m.clone(), pts)
            })
        })
        .collect();
    line_xy(
        &args[0],
        &LinePlot {
            title: args[1].clone(),
            x_label: "log10 CPU time [ms]".into(),
            y_label: args[2].clone(),
            curves,
            legend: Legend::UpperRight,
            ..LinePlot::default()
        },
    )?;
    Ok(())
}
