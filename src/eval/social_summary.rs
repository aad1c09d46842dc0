//! Per-cell aggregates of the social-navigation metrics (docs/evaluation.md, "Per-seed
//! aggregates"): for every (policy, density, seed) cell, the mean over its episodes of each
//! social column of `episodes.csv`, written as `social.csv` and tabulated in `summary.md`.

use super::error::EvalError;
use super::metrics::EpisodeRecord;
use super::output_files::{csv_err, flush_csv, py_float, write_atomic};
use super::sweep::CellResult;
use std::path::Path;

/// One per-episode social-navigation value: its `episodes.csv` column, the heading it gets in
/// `summary.md`, how to read it off an episode (`None`: undefined for that episode) and how to
/// print it there.
pub struct SocialColumn {
    /// The column's name in `episodes.csv` and `social.csv`.
    pub name: &'static str,
    /// The heading of its table in `summary.md`.
    pub title: &'static str,
    /// The episode's value.
    pub get: fn(&EpisodeRecord) -> Option<f64>,
    /// Factor applied in `summary.md` (100 for a share printed in %).
    pub scale: f64,
    /// Decimals in `summary.md`.
    pub decimals: usize,
}

/// The social-navigation columns aggregated per cell, in `episodes.csv`'s order (with the
/// efficiency column `time_to_goal` among them; the last three only with `--counterfactual`).
pub const SOCIAL_COLUMNS: [SocialColumn; 22] = [
    SocialColumn {
        name: "spl",
        title: "SPL (success weighted by path length)",
        get: |e| Some(e.social.spl),
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "path_length_ratio",
        title: "Path length ratio p/ℓ",
        get: |e| e.social.path_length_ratio,
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "time_to_goal",
        title: "Time to goal (s, successes)",
        get: EpisodeRecord::time_to_goal,
        scale: 1.0,
        decimals: 2,
    },
    SocialColumn {
        name: "goal_traversal_ratio",
        title: "Goal-traversal ratio",
        get: |e| e.social.goal_traversal_ratio,
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "min_surface_dist",
        title: "Minimum surface distance to a pedestrian (m)",
        get: |e| Some(e.social.min_surface_dist),
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "min_ttc",
        title: "Minimum time-to-collision (s, episodes on a collision course)",
        get: |e| e.social.min_ttc,
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "intimate_share",
        title: "Intimate-space intrusion % of steps",
        get: |e| Some(e.social.intimate_share),
        scale: 100.0,
        decimals: 2,
    },
    SocialColumn {
        name: "personal_share",
        title: "Personal-space intrusion % of steps",
        get: |e| Some(e.social.personal_share),
        scale: 100.0,
        decimals: 2,
    },
    SocialColumn {
        name: "social_share",
        title: "Social-space intrusion % of steps",
        get: |e| Some(e.social.social_share),
        scale: 100.0,
        decimals: 2,
    },
    SocialColumn {
        name: "robot_on_ped_collisions",
        title: "Robot-on-pedestrian contacts per episode",
        get: |e| Some(e.social.robot_on_ped_collisions as f64),
        scale: 1.0,
        decimals: 2,
    },
    SocialColumn {
        name: "ped_on_robot_collisions",
        title: "Pedestrian-on-robot contacts per episode",
        get: |e| Some(e.social.ped_on_robot_collisions as f64),
        scale: 1.0,
        decimals: 2,
    },
    SocialColumn {
        name: "speed_mean",
        title: "Mean speed (m/s)",
        get: |e| e.social.speed.mean(),
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "speed_max",
        title: "Maximum speed (m/s)",
        get: |e| e.social.speed.max(),
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "accel_mean",
        title: "Mean acceleration (m/s²)",
        get: |e| e.social.acceleration.mean(),
        scale: 1.0,
        decimals: 2,
    },
    SocialColumn {
        name: "accel_max",
        title: "Maximum acceleration (m/s²)",
        get: |e| e.social.acceleration.max(),
        scale: 1.0,
        decimals: 2,
    },
    SocialColumn {
        name: "jerk_mean",
        title: "Mean jerk (m/s³)",
        get: |e| e.social.jerk.mean(),
        scale: 1.0,
        decimals: 1,
    },
    SocialColumn {
        name: "jerk_max",
        title: "Maximum jerk (m/s³)",
        get: |e| e.social.jerk.max(),
        scale: 1.0,
        decimals: 1,
    },
    SocialColumn {
        name: "path_irregularity",
        title: "Path irregularity (rad/m)",
        get: |e| e.social.path_irregularity,
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "heading_change",
        title: "Cumulative heading change (rad)",
        get: |e| Some(e.social.heading_change),
        scale: 1.0,
        decimals: 2,
    },
    SocialColumn {
        name: "ped_extra_path",
        title: "Pedestrians' extra path against the run without the robot (m)",
        get: |e| e.social.impact.map(|i| i.extra_path),
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "ped_delay",
        title: "Pedestrians' delay against the run without the robot (s)",
        get: |e| e.social.impact.map(|i| i.delay),
        scale: 1.0,
        decimals: 3,
    },
    SocialColumn {
        name: "social_work",
        title: "Social work of the robot (N·s, HuNavSim)",
        get: |e| e.social.impact.map(|i| i.social_work),
        scale: 1.0,
        decimals: 3,
    },
];

/// A cell's aggregate of one column: the mean over the episodes where it is defined and finite,
/// ```text
/// x̄ = (1/|E'|) Σ_{e ∈ E'} x_e,   E' = { e : x_e defined and finite }
/// ```
/// so `min_ttc` averages the episodes that were on a collision course, `time_to_goal` the
/// successes, and `min_surface_dist` the episodes with a pedestrian. `None` when `E'` is empty.
pub fn episode_mean(
    episodes: &[EpisodeRecord],
    get: fn(&EpisodeRecord) -> Option<f64>,
) -> Option<f64> {
    let xs: Vec<f64> = episodes
        .iter()
        .filter_map(get)
        .filter(|x| x.is_finite())
        .collect();
    (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64)
}

/// Writes `social.csv`: one row per (agent, density, seed) in `per_seed.csv`'s order, with
/// the number of episodes and [`episode_mean`] of every [`SOCIAL_COLUMNS`] entry (an empty
/// cell where no episode defines it).
///
/// # Errors
/// The file cannot be written.
pub fn write_social(path: &Path, cells: &[CellResult], scenario: &str) -> Result<(), EvalError> {
    write_atomic(path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(csv_err(path))?;
        let head = ["agent", "density", "scenario", "seed", "num_episodes"]
            .into_iter()
            .chain(SOCIAL_COLUMNS.iter().map(|c| c.name));
        w.write_record(head).map_err(csv_err(path))?;
        for c in cells {
            let fixed = [
                c.agent.clone(),
                c.density.to_string(),
                scenario.to_string(),
                c.seed.to_string(),
                c.episodes.len().to_string(),
            ];
            let means = SOCIAL_COLUMNS.iter().map(|col| {
                episode_mean(&c.episodes, col.get)
                    .map(py_float)
                    .unwrap_or_default()
            });
            w.write_record(fixed.into_iter().chain(means))
                .map_err(csv_err(path))?;
        }
        flush_csv(&mut w, path)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::Outcome;
    use crate::eval::metrics::CellMetrics;
    use crate::eval::social_metrics::SocialMetrics;

    fn ep(
        outcome: Outcome,
        steps: u32,
        ttc: Option<f64>,
        surface: f64,
        intimate: f64,
    ) -> EpisodeRecord {
        EpisodeRecord {
            episode: 0,
            outcome,
            steps,
            collisions: 0,
            jerk_sum: 0.0,
            jerk_pairs: 0,
            min_dist: 0.4,
            freezing_steps: 0,
            turning_steps: 0,
            path_length: 2.0,
            straight_line: 1.0,
            personal_space_steps: 0,
            obstacle_collisions: 0,
            min_obstacle_clearance: f32::INFINITY,
            social: SocialMetrics {
                min_ttc: ttc,
                min_surface_dist: surface,
                intimate_share: intimate,
                ..SocialMetrics::default()
            },
            local_density: 0.0,
            task_density: 0.0,
        }
    }

    fn column(name: &str) -> &'static SocialColumn {
        SOCIAL_COLUMNS.iter().find(|c| c.name == name).unwrap()
    }

    #[test]
    fn means_skip_undefined_and_infinite_values() {
        let eps = [
            ep(Outcome::SafeSuccess, 120, Some(0.5), 0.1, 0.25),
            ep(Outcome::Timeout, 300, None, f64::INFINITY, 0.0),
            ep(Outcome::SuccessWithCollision, 200, Some(1.5), -0.05, 0.5),
        ];
        // TTC over the two episodes on a collision course: (0.5 + 1.5)/2
        assert_eq!(episode_mean(&eps, column("min_ttc").get), Some(1.0));
        // time to goal over the two successes: (12 + 20)/2 s
        assert_eq!(episode_mean(&eps, column("time_to_goal").get), Some(16.0));
        // the episode without pedestrians (inf) is left out: (0.1 − 0.05)/2
        let d = episode_mean(&eps, column("min_surface_dist").get).unwrap();
        assert!((d - 0.025).abs() < 1e-15);
        // a share is defined in every episode: (0.25 + 0 + 0.5)/3
        assert_eq!(episode_mean(&eps, column("intimate_share").get), Some(0.25));
        assert_eq!(episode_mean(&eps[1..2], column("min_ttc").get), None);
        assert_eq!(episode_mean(&[], column("spl").get), None);
    }

    #[test]
    fn social_csv_has_one_row_per_cell_with_the_means() {
        let dir = std::env::temp_dir().join(format!("throng-social-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("social.csv");
        let eps = vec![
            ep(Outcome::SafeSuccess, 120, Some(0.5), 0.1, 0.25),
            ep(Outcome::Timeout, 300, None, 0.3, 0.0),
        ];
        let cell = |seed: u64, episodes: Vec<EpisodeRecord>| CellResult {
            agent: "ORCA".into(),
            density: 11,
            seed,
            metrics: CellMetrics::from_episodes(&episodes),
            episodes,
        };
        let cells = [cell(9, eps.clone()), cell(10, eps[1..].to_vec())];
        write_social(&path, &cells, "random").unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let lines: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0].len(), 5 + SOCIAL_COLUMNS.len());
        let at = |row: usize, name: &str| {
            let k = lines[0].iter().position(|h| *h == name).unwrap();
            lines[row][k]
        };
        assert_eq!(at(1, "seed"), "9");
        assert_eq!(at(1, "num_episodes"), "2");
        assert_eq!(at(1, "min_ttc"), "0.5");
        assert_eq!(at(1, "time_to_goal"), "12.0");
        assert_eq!(at(1, "min_surface_dist"), "0.2");
        assert_eq!(at(1, "intimate_share"), "0.125");
        // seed 10: one timeout, never on a collision course
        assert_eq!(at(2, "min_ttc"), "");
        assert_eq!(at(2, "time_to_goal"), "");
        assert_eq!(at(2, "scenario"), "random");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
