//! Draws `operating_range.{png,svg}` from an `operating_range_curve.csv` (columns `agent`, `n`,
//! `safe_success_mean`, `safe_success_std`, in %, as `assets/results/navigator/summarise.py`
//! writes it): safe success against the crowd size, one line per agent with its ±std band.
//!
//! `cargo run --release --example operating_range_figure -- assets/results/navigator`

use std::path::Path;
use throng::eval::charts::{XyFigure, write_xy_figure};

fn main() -> anyhow::Result<()> {
    let dir = std::env::args().nth(1).ok_or_else(|| {
        anyhow::anyhow!("usage: operating_range_figure DIR (holding operating_range_curve.csv)")
    })?;
    let dir = Path::new(&dir);
    let mut reader = csv::Reader::from_path(dir.join("operating_range_curve.csv"))?;
    let headers = reader.headers()?.clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow::anyhow!("operating_range_curve.csv has no column {name}"))
    };
    let (agent, n, mean, std) = (
        col("agent")?,
        col("n")?,
        col("safe_success_mean")?,
        col("safe_success_std")?,
    );
    let mut fig = XyFigure {
        title: "Operating range under holonomic_1p75 (the paper's random scenario)".into(),
        x_desc: "pedestrians N".into(),
        y_desc: "safe success % (mean ± std over runs)".into(),
        lines: Vec::new(),
    };
    for r in reader.records() {
        let r = r?;
        let point = (r[n].parse()?, r[mean].parse()?, r[std].parse()?);
        match fig.lines.iter_mut().find(|(name, _)| *name == r[agent]) {
            Some((_, points)) => points.push(point),
            None => fig.lines.push((r[agent].to_string(), vec![point])),
        }
    }
    for (_, points) in &mut fig.lines {
        points.sort_by(|a: &(f64, f64, f64), b| a.0.total_cmp(&b.0));
    }
    write_xy_figure(dir, "operating_range", &fig)?;
    Ok(())
}
