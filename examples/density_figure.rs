//! Draws `safe_success_by_density.{png,svg}` from a `density_bins.csv` (columns `agent`, `bin`,
//! `lo`, `safe_success_rate`, `safe_success_rate_std`, as `assets/results/real_crowds/summarise.py`
//! writes it): safe success % per local-density bin, one line per agent.
//!
//! `cargo run --release --example density_figure -- assets/results/real_crowds`

use std::collections::BTreeMap;
use std::path::Path;
use throng::eval::charts::{BinnedFigure, BinnedLine, write_binned_figure};

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .ok_or_else(|| anyhow::anyhow!("usage: density_figure DIR (holding density_bins.csv)"))?;
    let dir = Path::new(&dir);
    let mut reader = csv::Reader::from_path(dir.join("density_bins.csv"))?;
    let headers = reader.headers()?.clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| anyhow::anyhow!("density_bins.csv has no column {name}"))
    };
    let (agent, bin, lo, rate, std) = (
        col("agent")?,
        col("bin")?,
        col("lo")?,
        col("safe_success_rate")?,
        col("safe_success_rate_std")?,
    );
    // bins ordered by their lower edge (f64 bits order positive floats correctly)
    let mut bins: BTreeMap<u64, String> = BTreeMap::new();
    let mut rows = Vec::new();
    for r in reader.records() {
        let r = r?;
        let edge: f64 = r[lo].parse()?;
        bins.insert(edge.to_bits(), r[bin].to_string());
        rows.push((
            r[agent].to_string(),
            edge.to_bits(),
            100.0 * r[rate].parse::<f64>()?,
            100.0 * r[std].parse::<f64>()?,
        ));
    }
    let index: BTreeMap<u64, usize> = bins.keys().enumerate().map(|(i, k)| (*k, i)).collect();
    let mut lines: Vec<BinnedLine> = Vec::new();
    for (a, edge, m, s) in rows {
        let i = match lines.iter().position(|(n, _)| *n == a) {
            Some(i) => i,
            None => {
                lines.push((a, Vec::new()));
                lines.len() - 1
            }
        };
        lines[i].1.push((index[&edge], m, s));
    }
    let fig = BinnedFigure {
        title: "Real crowds (UCY replays): safe success vs the task's density".into(),
        x_desc:
            "task density: recorded crowd within 1 of the start–goal segment, per m² (scene units)"
                .into(),
        y_desc: "safe success %".into(),
        bins: bins.into_values().collect(),
        lines,
    };
    write_binned_figure(dir, "safe_success_by_density", &fig)?;
    Ok(())
}
