//! `REPORT.md`: every table of docs/reference-mode.md §14 with each cell as throng beside the paper, Δ, and a mark
//! where throng and the authors disagree by more than their seed spread.

use super::aggregate::{Stat, disagrees, ours, papers};
use super::claims::claims_markdown;
use super::intervals::intervals_markdown;
use super::metric::Metric;
use super::paper::{PaperRow, paper_rows};
use super::paper_agents::{Agent, Condition, Table};
use super::run::{Row, densities};
use std::fmt::Write;

/// One table of the report (docs/reference-mode.md §14's numbering).
pub struct ReportTable {
    /// "T1" …
    pub id: &'static str,
    /// What it shows.
    pub title: &'static str,
    /// Which of the authors' CSVs.
    pub table: Table,
    /// The observation condition.
    pub condition: Condition,
    /// The metric.
    pub metric: Metric,
}

const fn t(
    id: &'static str,
    title: &'static str,
    table: Table,
    condition: Condition,
    metric: Metric,
) -> ReportTable {
    ReportTable {
        id,
        title,
        table,
        condition,
        metric,
    }
}

/// docs/reference-mode.md §14's tables, in order.
pub const TABLES: [ReportTable; 14] = [
    t(
        "T1",
        "safe success %",
        Table::Main,
        Condition::KcapSort,
        Metric::SafeSuccess,
    ),
    t(
        "T2",
        "success % (goal reached)",
        Table::Main,
        Condition::KcapSort,
        Metric::Success,
    ),
    t(
        "T3",
        "collisions per episode (contact-steps summed over pedestrians)",
        Table::Main,
        Condition::KcapSort,
        Metric::Collisions,
    ),
    t(
        "T4",
        "freezing rate % of steps",
        Table::Main,
        Condition::KcapSort,
        Metric::Freezing,
    ),
    t(
        "T5",
        "average episode length (steps)",
        Table::Main,
        Condition::KcapSort,
        Metric::Length,
    ),
    t(
        "T6",
        "average jerk (mean |a_t − a_{t−1}| over the 5 action dims)",
        Table::Main,
        Condition::KcapSort,
        Metric::Jerk,
    ),
    t(
        "T7",
        "average per-episode minimum centre distance to any pedestrian (m)",
        Table::Main,
        Condition::KcapSort,
        Metric::MinDist,
    ),
    t(
        "T8",
        "reward ablation — safe success %",
        Table::RewardAblation,
        Condition::KcapSort,
        Metric::SafeSuccess,
    ),
    t(
        "T8b",
        "reward ablation — success %",
        Table::RewardAblation,
        Condition::KcapSort,
        Metric::Success,
    ),
    t(
        "T8c",
        "reward ablation — collisions per episode",
        Table::RewardAblation,
        Condition::KcapSort,
        Metric::Collisions,
    ),
    t(
        "T9",
        "observation ablation — safe success %, Kcap+Sort",
        Table::KcapAblation,
        Condition::KcapSort,
        Metric::SafeSuccess,
    ),
    t(
        "T9",
        "observation ablation — safe success %, NoKcap+Sort",
        Table::KcapAblation,
        Condition::NoKcapSort,
        Metric::SafeSuccess,
    ),
    t(
        "T9",
        "observation ablation — safe success %, Kcap+NoSort",
        Table::KcapAblation,
        Condition::KcapNoSort,
        Metric::SafeSuccess,
    ),
    t(
        "T9",
        "observation ablation — safe success %, NoKcap+NoSort",
        Table::KcapAblation,
        Condition::NoKcapNoSort,
        Metric::SafeSuccess,
    ),
];

/// Decimals a metric is shown with (as in docs/reference-mode.md §14).
fn decimals(m: Metric) -> usize {
    match m {
        Metric::Success | Metric::SafeSuccess | Metric::Length => 1,
        Metric::Collisions | Metric::Freezing => 2,
        Metric::Jerk | Metric::MinDist => 3,
    }
}

fn scale(m: Metric) -> f64 {
    if m.percent() { 100.0 } else { 1.0 }
}

fn fmt_stat(s: Option<Stat>, m: Metric) -> String {
    let d = decimals(m);
    let k = scale(m);
    s.map_or_else(
        || "–".to_string(),
        |s| format!("{:.d$} ± {:.d$}", s.mean * k, s.std * k),
    )
}

/// One model set's results, as the report shows them.
pub struct Section<'a> {
    /// Heading, e.g. "throng-trained models (assets/policies)".
    pub heading: String,
    /// Its evaluated cells.
    pub rows: &'a [Row],
    /// Agents left out, with why.
    pub absent: &'a [(Agent, String)],
}

/// A cell outside the authors' spread.
#[derive(Clone, Debug, PartialEq)]
pub struct Outlier {
    /// Table id and title.
    pub table: String,
    /// The agent.
    pub agent: Agent,
    /// Pedestrians.
    pub density: usize,
    /// throng's cell.
    pub ours: Stat,
    /// The paper's.
    pub paper: Stat,
    /// The metric.
    pub metric: Metric,
}

/// Every marked cell of `rows` (the same rule as the tables' ⚠).
pub fn outliers(rows: &[Row], seeds: &[u64]) -> Vec<Outlier> {
    let mut out = Vec::new();
    let densities = densities(rows);
    for rt in &TABLES {
        let paper = paper_rows(rt.table);
        for &a in rt.table.agents() {
            for &n in &densities {
                if let (Some(o), Some(p)) = (
                    ours(rows, a, rt.condition, n, rt.metric),
                    papers(&paper, a, rt.condition, n, seeds, rt.metric),
                ) && disagrees(o, p)
                {
                    out.push(Outlier {
                        table: format!("{} {}", rt.id, rt.title),
                        agent: a,
                        density: n,
                        ours: o,
                        paper: p,
                        metric: rt.metric,
                    });
                }
            }
        }
    }
    out
}

/// One table: per agent, throng's row, the paper's and Δ (⚠ where [`disagrees`]).
pub fn table_markdown(rt: &ReportTable, rows: &[Row], paper: &[PaperRow], seeds: &[u64]) -> String {
    let densities = densities(rows);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "**{}. {}** (`{}`; mean ± sample std over seeds)\n",
        rt.id,
        rt.title,
        rt.table.file_name()
    );
    let _ = write!(s, "| agent | |");
    for n in &densities {
        let _ = write!(s, " N={n} |");
    }
    let _ = write!(s, "\n|---|---|");
    for _ in &densities {
        let _ = write!(s, "---|");
    }
    s.push('\n');
    let d = decimals(rt.metric);
    let k = scale(rt.metric);
    for &a in rt.table.agents() {
        if !rows.iter().any(|r| r.agent == a) {
            continue;
        }
        let cells: Vec<(Option<Stat>, Option<Stat>)> = densities
            .iter()
            .map(|&n| {
                (
                    ours(rows, a, rt.condition, n, rt.metric),
                    papers(paper, a, rt.condition, n, seeds, rt.metric),
                )
            })
            .collect();
        let _ = write!(s, "| {} | throng |", a.paper_name());
        for (o, _) in &cells {
            let _ = write!(s, " {} |", fmt_stat(*o, rt.metric));
        }
        let _ = write!(s, "\n| | paper |");
        for (_, p) in &cells {
            let _ = write!(s, " {} |", fmt_stat(*p, rt.metric));
        }
        let _ = write!(s, "\n| | Δ |");
        for (o, p) in &cells {
            let text = match (o, p) {
                (Some(o), Some(p)) => {
                    let delta = format!("{:+.d$}", (o.mean - p.mean) * k);
                    if disagrees(*o, *p) {
                        format!("**{delta}** ⚠")
                    } else {
                        delta
                    }
                }
                _ => "–".into(),
            };
            let _ = write!(s, " {text} |");
        }
        s.push('\n');
    }
    s
}

/// The report: `header` (commit, command, wall time, protocol), the figures, each section's
/// tables, and the list of marked cells.
pub fn report_markdown(
    header: &str,
    figures: &[(&str, &str)],
    sections: &[Section<'_>],
    seeds: &[u64],
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# throng reproduce: the paper's evaluation (docs/reference-mode.md §14)\n"
    );
    s.push_str(header);
    s.push_str(
        "\nEach cell: throng (mean ± sample std over seeds), the paper's over the same seeds, and \
         Δ = throng − paper; **⚠** marks |Δ| > 2 × the larger of the two stds (cells of a single \
         seed have no spread and are never marked). Rates in %.\n",
    );
    if !figures.is_empty() {
        let _ = writeln!(s, "\n## Figures\n");
        for (file, caption) in figures {
            let _ = writeln!(s, "![{caption}]({file})\n");
        }
    }
    for sec in sections {
        let _ = writeln!(s, "\n## {}\n", sec.heading);
        for (a, why) in sec.absent {
            let _ = writeln!(s, "- {} not evaluated: {why}.", a.paper_name());
        }
        if !sec.absent.is_empty() {
            s.push('\n');
        }
        for rt in &TABLES {
            if !rt
                .table
                .agents()
                .iter()
                .any(|a| sec.rows.iter().any(|r| r.agent == *a))
            {
                continue;
            }
            let paper = paper_rows(rt.table);
            s.push_str(&table_markdown(rt, sec.rows, &paper, seeds));
            s.push('\n');
        }
        let marked = outliers(sec.rows, seeds);
        let _ = writeln!(
            s,
            "### Cells outside the authors' spread ({})\n",
            marked.len()
        );
        for o in &marked {
            let k = scale(o.metric);
            let d = decimals(o.metric);
            let _ = writeln!(
                s,
                "- {} — {} N={}: throng {} vs paper {} (Δ {:+.d$})",
                o.table,
                o.agent.paper_name(),
                o.density,
                fmt_stat(Some(o.ours), o.metric),
                fmt_stat(Some(o.paper), o.metric),
                (o.ours.mean - o.paper.mean) * k
            );
        }
    }
    // NOTE: the first section is throng's models, the next the authors' checkpoints (`--authors`).
    let sources: Vec<(&str, &[Row])> = sections
        .iter()
        .enumerate()
        .map(|(i, sec)| {
            let name = if i == 0 {
                "throng's models"
            } else {
                "the authors' checkpoints, throng's eval"
            };
            (name, sec.rows)
        })
        .collect();
    for (name, rows) in &sources {
        s.push_str(&intervals_markdown(name, rows));
    }
    s.push_str(&claims_markdown(&sources, seeds));
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::sweep::CellResult;

    /// The paper's own rows as if throng had measured them.
    fn as_rows(paper: &[PaperRow]) -> Vec<Row> {
        paper
            .iter()
            .map(|p| Row {
                agent: p.agent,
                condition: p.condition,
                cell: CellResult {
                    agent: p.agent.paper_name().into(),
                    density: p.density,
                    seed: p.seed,
                    episodes: Vec::new(),
                    metrics: p.metrics.clone(),
                },
            })
            .collect()
    }

    #[test]
    fn the_papers_rows_agree_with_themselves_and_a_shifted_cell_is_marked() {
        let seeds = crate::eval::sweep::PAPER_SEEDS;
        let mut rows = as_rows(&paper_rows(Table::Main));
        assert!(outliers(&rows, &seeds).is_empty());
        let md = table_markdown(&TABLES[0], &rows, &paper_rows(Table::Main), &seeds);
        assert!(md.contains("| PSS_Social | throng | 96.2 ± 2.2 |"), "{md}");
        assert!(md.contains("| | Δ | +0.0 |"), "{md}");
        // SARL at N = 19 is 16.6 ± 7.2: 40 points more on every seed is beyond 2 × 7.2
        for r in rows
            .iter_mut()
            .filter(|r| r.agent == Agent::Sarl && r.cell.density == 19)
        {
            r.cell.metrics.safe_success_rate += 0.4;
        }
        let o = outliers(&rows, &seeds);
        // T1 and T9's Kcap+Sort (the same cells)
        assert_eq!(o.len(), 2, "{o:?}");
        assert!(o.iter().all(|o| (o.agent, o.density) == (Agent::Sarl, 19)));
        let md = table_markdown(&TABLES[0], &rows, &paper_rows(Table::Main), &seeds);
        assert!(md.contains("**+40.0** ⚠"), "{md}");
    }
}
