//! Seeds pooled into table cells: mean and sample std (ddof = 1) of each metric over the seeds,
//! for throng's rows and the paper's alike, and the report's disagreement rule.

use super::agents::{Agent, Condition};
use super::paper::PaperRow;
use super::run::Row;
use crate::eval::CellMetrics;
use crate::eval::tables::mean_std;

/// The metrics of the authors' CSVs (SPEC §12.2), by their column names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    /// Goal reached.
    Success,
    /// Goal reached without contact.
    SafeSuccess,
    /// Contact-steps × pedestrians per episode.
    Collisions,
    /// Steps per episode.
    Length,
    /// Mean |a_t − a_{t−1}|.
    Jerk,
    /// Mean per-episode minimum centre distance.
    MinDist,
    /// Fraction of frozen steps.
    Freezing,
}

impl Metric {
    /// In the CSV's column order.
    pub const ALL: [Self; 7] = [
        Self::Success,
        Self::SafeSuccess,
        Self::Collisions,
        Self::Length,
        Self::Jerk,
        Self::MinDist,
        Self::Freezing,
    ];

    /// The authors' column name.
    pub fn column(self) -> &'static str {
        match self {
            Self::Success => "success_rate",
            Self::SafeSuccess => "safe_success_rate",
            Self::Collisions => "collision_per_episode",
            Self::Length => "avg_episode_length",
            Self::Jerk => "avg_jerk",
            Self::MinDist => "avg_min_dist",
            Self::Freezing => "freezing_rate",
        }
    }

    /// The value in a row.
    pub fn of(self, m: &CellMetrics) -> f64 {
        match self {
            Self::Success => m.success_rate,
            Self::SafeSuccess => m.safe_success_rate,
            Self::Collisions => m.collision_per_episode,
            Self::Length => m.avg_episode_length,
            Self::Jerk => m.avg_jerk,
            Self::MinDist => m.avg_min_dist,
            Self::Freezing => m.freezing_rate,
        }
    }

    /// A row from its values in [`Metric::ALL`]'s order.
    pub fn cell(v: [f64; 7], num_episodes: usize) -> CellMetrics {
        CellMetrics {
            success_rate: v[0],
            safe_success_rate: v[1],
            collision_per_episode: v[2],
            avg_episode_length: v[3],
            avg_jerk: v[4],
            avg_min_dist: v[5],
            freezing_rate: v[6],
            num_episodes,
        }
    }

    /// Shown as a percentage in the report (rates are fractions in the CSVs).
    pub fn percent(self) -> bool {
        matches!(self, Self::Success | Self::SafeSuccess | Self::Freezing)
    }
}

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
