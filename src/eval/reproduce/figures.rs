//! The report's figures, as PNG and SVG: safe success vs density for every agent (throng solid,
//! the paper dashed), the 4-panel success / collisions / freezing / length figure, stacked
//! outcomes, and the K-cap ablation bars.

use super::aggregate::{ours, papers};
use super::metric::Metric;
use super::paper::{PaperRow, paper_rows};
use super::paper_agents::{Agent, Condition, Table};
use super::run::{Row, densities};
use crate::eval::charts::{PALETTE, Series, both_formats, legend_strip, line_panel, register_font};
use crate::eval::error::EvalError;
use crate::eval::output_files::write_atomic;
use crate::eval::plots::draw_outcomes;
use crate::eval::statistics::{BOOTSTRAP_SEED, Interval, Scores, interval};
use crate::eval::sweep::CellResult;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// What the figures are drawn from.
pub struct FigureData<'a> {
    /// throng's cells.
    pub rows: &'a [Row],
    /// The seeds the paper's cells are pooled over.
    pub seeds: &'a [u64],
}

fn main_agents(rows: &[Row]) -> Vec<Agent> {
    Table::Main
        .agents()
        .iter()
        .copied()
        .filter(|a| rows.iter().any(|r| r.agent == *a))
        .collect()
}

/// throng's and the paper's series of `metric` for the main table's agents.
fn series(d: &FigureData<'_>, metric: Metric) -> (Series, Series) {
    let paper: Vec<PaperRow> = paper_rows(Table::Main);
    let k = if metric.percent() { 100.0 } else { 1.0 };
    let dens = densities(d.rows);
    let mut ours_s = Series::new();
    let mut paper_s = Series::new();
    for a in main_agents(d.rows) {
        let c = Condition::KcapSort;
        let pts = |get: &dyn Fn(usize) -> Option<super::aggregate::Stat>| {
            dens.iter()
                .filter_map(|&n| get(n).map(|s| (n as f64, s.mean * k, s.std * k)))
                .collect::<Vec<_>>()
        };
        ours_s.push((
            a.paper_name().to_string(),
            pts(&|n| ours(d.rows, a, c, n, metric)),
        ));
        let p = pts(&|n| papers(&paper, a, c, n, d.seeds, metric));
        if !p.is_empty() {
            paper_s.push((a.paper_name().to_string(), p));
        }
    }
    (ours_s, paper_s)
}

/// What the lines and bands of the line figures are, beside their legend.
const NOTE: &str = "solid: throng ±std over seeds · dashed: the paper · grey: training range";

fn draw_safe_success<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (o, p) = series(d, Metric::SafeSuccess);
    let area = legend_strip(&root, &o, NOTE)?;
    line_panel(
        &area,
        &o,
        &p,
        "Safe success vs density",
        "safe success %",
        Some(105.0),
    )?;
    root.present()
}

fn draw_four_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let area = legend_strip(&root, &series(d, Metric::Success).0, NOTE)?;
    let panels = area.split_evenly((2, 2));
    let specs = [
        (
            Metric::Success,
            "Success (goal reached)",
            "% of episodes",
            Some(105.0),
        ),
        (
            Metric::Collisions,
            "Collisions per episode",
            "contact-steps × pedestrians",
            None,
        ),
        (Metric::Freezing, "Freezing rate", "% of steps", None),
        (Metric::Length, "Episode length", "steps", None),
    ];
    for (area, (m, title, y, top)) in panels.iter().zip(specs) {
        let (o, p) = series(d, m);
        line_panel(area, &o, &p, title, y, top)?;
    }
    root.present()
}

fn draw_outcome_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    cells: &[CellResult],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    draw_outcomes(root, cells)
}

/// Mean safe success over the densities beyond the training range (N > 16, where K-cap and
/// sorting matter), per agent × condition: throng's and the paper's.
/// Per agent: throng's and the paper's value per condition (`None`: not measured).
type KcapBars = Vec<(Agent, [Option<f64>; 4], [Option<f64>; 4])>;

fn kcap_bars(d: &FigureData<'_>) -> KcapBars {
    let paper = paper_rows(Table::KcapAblation);
    let dens: Vec<usize> = densities(d.rows).into_iter().filter(|&n| n > 16).collect();
    let avg = |f: &dyn Fn(usize) -> Option<f64>| {
        let xs: Vec<f64> = dens.iter().filter_map(|&n| f(n)).collect();
        (!xs.is_empty() && xs.len() == dens.len()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
    };
    Table::KcapAblation
        .agents()
        .iter()
        .copied()
        .filter(|a| d.rows.iter().any(|r| r.agent == *a))
        .map(|a| {
            let o = Condition::ALL.map(|c| {
                avg(&|n| ours(d.rows, a, c, n, Metric::SafeSuccess).map(|s| s.mean * 100.0))
            });
            let p = Condition::ALL.map(|c| {
                avg(&|n| {
                    papers(&paper, a, c, n, d.seeds, Metric::SafeSuccess).map(|s| s.mean * 100.0)
                })
            });
            (a, o, p)
        })
        .collect()
}

fn draw_kcap<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let bars = kcap_bars(d);
    let groups = bars.len().max(1) as f64;
    let (plot, legend) = root.split_horizontally(root.dim_in_pixel().0.saturating_sub(240));
    let mut chart = ChartBuilder::on(&plot)
        .caption(
            "Observation ablation: safe success at N > 16 (bars: throng, ticks: paper)",
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(0.0..groups, 0.0..100.0)?;
    let names: Vec<String> = bars.iter().map(|b| b.0.paper_name().to_string()).collect();
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(bars.len() * 2 + 1)
        .x_label_formatter(&move |x| {
            let k = x.floor() as usize;
            if (x - k as f64 - 0.5).abs() < 0.26 && k < names.len() {
                names[k].clone()
            } else {
                String::new()
            }
        })
        .y_desc("safe success % (mean over N > 16)")
        .label_style(("sans-serif", 15))
        .draw()?;
    let w = 0.8 / 4.0;
    for (g, (_, o, p)) in bars.iter().enumerate() {
        for k in 0..4 {
            let x0 = g as f64 + 0.1 + k as f64 * w;
            if let Some(v) = o[k] {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x0 + 0.01, 0.0), (x0 + w - 0.01, v)],
                    PALETTE[k].filled(),
                )))?;
            }
            if let Some(v) = p[k] {
                chart.draw_series(std::iter::once(PathElement::new(
                    vec![(x0, v), (x0 + w, v)],
                    BLACK.stroke_width(3),
                )))?;
            }
        }
    }
    for (k, c) in Condition::ALL.iter().enumerate() {
        let y = 60 + 30 * k as i32;
        legend.draw(&Rectangle::new(
            [(10, y), (30, y + 16)],
            PALETTE[k].filled(),
        ))?;
        legend.draw(&Text::new(c.name(), (38, y), ("sans-serif", 16)))?;
    }
    let y = 60 + 30 * 4;
    legend.draw(&PathElement::new(
        vec![(10, y + 8), (30, y + 8)],
        BLACK.stroke_width(3),
    ))?;
    legend.draw(&Text::new("paper", (38, y), ("sans-serif", 16)))?;
    root.present()
}

/// Thresholds τ of the performance profile, safe success %.
const PROFILE_TAUS: std::ops::RangeInclusive<u32> = 0..=50;
/// Resamples per τ of the profile's bands (fewer than the report's tables: 51 intervals a line).
const PROFILE_RESAMPLES: usize = 2_000;

/// One agent's performance profile: per τ (%), the fraction of its runs (seed × density, the
/// paper's observation) whose safe success exceeds τ, with its 95 % stratified-bootstrap band
/// (rliable's run-score distribution; docs/evaluation.md).
type Profile = (String, Vec<(f64, Interval)>);

fn profiles(d: &FigureData<'_>) -> Vec<Profile> {
    let dens = densities(d.rows);
    Agent::ALL
        .into_iter()
        .filter(|a| {
            d.rows
                .iter()
                .any(|r| r.agent == *a && r.condition == Condition::KcapSort)
        })
        .map(|a| {
            let scores = Scores {
                tasks: dens
                    .iter()
                    .map(|&n| {
                        d.rows
                            .iter()
                            .filter(|r| {
                                r.agent == a
                                    && r.condition == Condition::KcapSort
                                    && r.cell.density == n
                            })
                            .map(|r| 100.0 * r.cell.metrics.safe_success_rate)
                            .collect::<Vec<f64>>()
                    })
                    .filter(|t| !t.is_empty())
                    .collect(),
            };
            let pts = PROFILE_TAUS
                .map(|k| {
                    let tau = 2.0 * f64::from(k);
                    let above = move |s: &Scores| {
                        let all: Vec<f64> = s.all().collect();
                        all.iter().filter(|&&x| x > tau).count() as f64 / all.len() as f64
                    };
                    (
                        tau,
                        interval(&scores, above, PROFILE_RESAMPLES, BOOTSTRAP_SEED),
                    )
                })
                .collect();
            (a.paper_name().to_string(), pts)
        })
        .collect()
}

fn draw_profiles<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    d: &FigureData<'_>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let prof = profiles(d);
    let names: Series = prof.iter().map(|(n, _)| (n.clone(), Vec::new())).collect();
    let area = legend_strip(
        &root,
        &names,
        "line: fraction of runs (seeds × densities) above τ · band: 95 % bootstrap interval",
    )?;
    let mut chart = ChartBuilder::on(&area)
        .caption(
            "Performance profiles: safe success over all densities",
            ("sans-serif", 22),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..100.0, 0.0..1.02)?;
    chart
        .configure_mesh()
        .x_desc("τ: safe success %")
        .y_desc("fraction of runs with score > τ")
        .label_style(("sans-serif", 15))
        .draw()?;
    for (i, (_, pts)) in prof.iter().enumerate() {
        let c = PALETTE[i % PALETTE.len()];
        let band: Vec<(f64, f64)> = pts
            .iter()
            .map(|(x, iv)| (*x, iv.high))
            .chain(pts.iter().rev().map(|(x, iv)| (*x, iv.low)))
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(band, c.mix(0.18).filled())))?;
        chart.draw_series(LineSeries::new(
            pts.iter().map(|(x, iv)| (*x, iv.estimate)),
            c.stroke_width(2),
        ))?;
    }
    root.present()
}

/// The figure files [`write_figures`] writes, with captions (PNG; an SVG beside each).
pub fn figure_list(d: &FigureData<'_>) -> Vec<(&'static str, &'static str)> {
    let mut v = vec![
        ("figures/safe_success.png", "Safe success vs density"),
        (
            "figures/metrics.png",
            "Success, collisions, freezing and episode length vs density",
        ),
        (
            "figures/outcomes.png",
            "Episode outcomes per agent and density",
        ),
        (
            "figures/performance_profiles.png",
            "Performance profiles of safe success with 95 % bootstrap bands",
        ),
    ];
    if !kcap_bars(d).is_empty() {
        v.push((
            "figures/kcap_ablation.png",
            "Observation ablation (K-cap × sort)",
        ));
    }
    v
}

/// Writes the figures into `dir/figures/`.
///
/// # Errors
/// A file cannot be written or drawn.
pub fn write_figures(dir: &Path, d: &FigureData<'_>) -> Result<(), EvalError> {
    register_font();
    let dir = dir.join("figures");
    std::fs::create_dir_all(&dir).map_err(|cause| EvalError::Output {
        path: dir.clone(),
        cause,
    })?;
    both_formats!(dir, "safe_success", (1000, 640), draw_safe_success, d);
    both_formats!(dir, "metrics", (1400, 1000), draw_four_panels, d);
    both_formats!(dir, "performance_profiles", (1000, 640), draw_profiles, d);
    let mut kept: Vec<&Row> = d
        .rows
        .iter()
        .filter(|r| r.condition == Condition::KcapSort)
        .collect();
    kept.sort_by_key(|r| (r.agent, r.cell.density));
    let cells: Vec<CellResult> = kept.into_iter().map(|r| r.cell.clone()).collect();
    let n_agents = Agent::ALL
        .iter()
        .filter(|a| d.rows.iter().any(|r| r.agent == **a))
        .count();
    let panel_rows = n_agents.div_ceil(3).max(1) as u32;
    both_formats!(
        dir,
        "outcomes",
        (1200, 70 + 300 * panel_rows),
        draw_outcome_panels,
        &cells[..]
    );
    if !kcap_bars(d).is_empty() {
        both_formats!(dir, "kcap_ablation", (1100, 560), draw_kcap, d);
    }
    Ok(())
}
