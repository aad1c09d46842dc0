//! The seven metrics of the authors' CSVs: their column names and order, how each reads off a
//! row of [`CellMetrics`], and how the report shows it.

use crate::eval::metrics::CellMetrics;

/// The metrics of the authors' CSVs (docs/reference-mode.md §12.2), by their column names.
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
