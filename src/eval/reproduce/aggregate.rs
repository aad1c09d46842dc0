//! Seeds pooled into table cells: mean and sample std (ddof = 1) of each metric over the seeds,
//! for throng's rows and the paper's alike, and the report's disagreement rule.

use super::metric::Metric;
use super::paper::PaperRow;
use super::paper_agents::{Agent, Condition};
use super::run::Row;
use crate::eval::tables::mean_std;

/// Mean and sample std over seeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stat {
    /// Mean.
    pub mean: f64,
    /// Sample std (0 for one seed).
    pub std: f64,
    /// Seeds pooled.
    pub n: usize,
}

fn stat_of(xs: &[f64]) -> Option<Stat> {
    if xs.is_empty() {
        return None;
    }
    let (mean, std) = mean_std(xs);
    Some(Stat {
        mean,
        std,
        n: xs.len(),
    })
}

/// throng's cell: `metric` over the seeds of (agent, condition, density).
pub fn ours(rows: &[Row], a: Agent, c: Condition, n: usize, metric: Metric) -> Option<Stat> {
    let xs: Vec<f64> = rows
        .iter()
        .filter(|r| r.agent == a && r.condition == c && r.cell.density == n)
        .map(|r| metric.of(&r.cell.metrics))
        .collect();
    stat_of(&xs)
}

/// The paper's cell over the same `seeds`, so a run on fewer seeds compares like with like.
pub fn papers(
    rows: &[PaperRow],
    a: Agent,
    c: Condition,
    n: usize,
    seeds: &[u64],
    metric: Metric,
) -> Option<Stat> {
    let xs: Vec<f64> = rows
        .iter()
        .filter(|r| r.agent == a && r.condition == c && r.density == n && seeds.contains(&r.seed))
        .map(|r| metric.of(&r.metrics))
        .collect();
    stat_of(&xs)
}

/// The report's mark: |Δ| beyond twice the larger of the two seed stds. One seed has no
/// spread to compare against, so a single-seed cell is never marked (its Δ is still shown).
pub fn disagrees(ours: Stat, paper: Stat) -> bool {
    ours.n >= 2
        && paper.n >= 2
        && (ours.mean - paper.mean).abs() > 2.0 * ours.std.max(paper.std) + 1e-12
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_mark_uses_the_larger_std() {
        let s = |mean, std| Stat { mean, std, n: 5 };
        assert!(!disagrees(s(0.90, 0.01), s(0.95, 0.03)));
        assert!(disagrees(s(0.90, 0.01), s(0.97, 0.03)));
        assert!(!disagrees(s(1.0, 0.0), s(1.0, 0.0)));
        assert!(disagrees(s(1.0, 0.0), s(0.998, 0.0)));
        let one = |mean| Stat {
            mean,
            std: 0.0,
            n: 1,
        };
        assert!(
            !disagrees(one(0.5), one(0.9)),
            "one seed: no spread, no mark"
        );
    }
}
