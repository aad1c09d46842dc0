//! CSV outputs: `per_seed.csv` in the authors' column schema and `episodes.csv`.

use super::error::EvalError;
use super::output_files::{csv_err, flush_csv, py_float, write_atomic};
use super::sweep::CellResult;
use std::path::Path;

/// The authors' columns (`results_random.csv`), in order.
pub const PER_SEED_COLUMNS: [&str; 12] = [
    "agent",
    "density",
    "scenario",
    "seed",
    "success_rate",
    "safe_success_rate",
    "collision_per_episode",
    "avg_episode_length",
    "avg_jerk",
    "avg_min_dist",
    "freezing_rate",
    "num_episodes",
];

/// Writes one row per (agent, density, seed), the authors' schema and float format.
pub fn write_per_seed(path: &Path, cells: &[CellResult], scenario: &str) -> Result<(), EvalError> {
    write_atomic(path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(csv_err(path))?;
        w.write_record(PER_SEED_COLUMNS).map_err(csv_err(path))?;
        for c in cells {
            let m = &c.metrics;
            w.write_record([
                c.agent.clone(),
                c.density.to_string(),
                scenario.to_string(),
                c.seed.to_string(),
                py_float(m.success_rate),
                py_float(m.safe_success_rate),
                py_float(m.collision_per_episode),
                py_float(m.avg_episode_length),
                py_float(m.avg_jerk),
                py_float(m.avg_min_dist),
                py_float(m.freezing_rate),
                m.num_episodes.to_string(),
            ])
            .map_err(csv_err(path))?;
        }
        flush_csv(&mut w, path)
    })
}

/// The counterfactual columns of `episodes.csv`, last, present only when some episode has them
/// (`--counterfactual` on a crowd that reacts).
pub const IMPACT_COLUMNS: [&str; 3] = ["ped_extra_path", "ped_delay", "social_work"];

/// Writes one row per episode: outcome and the standard social-navigation metrics, then the
/// [`IMPACT_COLUMNS`] when any episode measured them.
pub fn write_episodes(path: &Path, cells: &[CellResult]) -> Result<(), EvalError> {
    let opt = |x: Option<f64>| x.map(py_float).unwrap_or_default();
    let impact = cells
        .iter()
        .flat_map(|c| &c.episodes)
        .any(|e| e.social.impact.is_some());
    write_atomic(path, |tmp| {
        let mut w = csv::Writer::from_path(tmp).map_err(csv_err(path))?;
        let head = [
            "agent",
            "density",
            "seed",
            "episode",
            "outcome",
            "steps",
            "collisions",
            "min_dist",
            "freezing_steps",
            "path_length",
            "path_efficiency",
            "time_to_goal",
            "time_in_personal_space",
            "min_clearance",
            "avg_speed",
            "obstacle_collisions",
            "min_obstacle_clearance",
            "spl",
            "path_length_ratio",
            "goal_traversal_ratio",
            "min_surface_dist",
            "min_ttc",
            "intimate_share",
            "personal_share",
            "social_share",
            "robot_on_ped_collisions",
            "ped_on_robot_collisions",
            "speed_mean",
            "speed_max",
            "accel_mean",
            "accel_max",
            "jerk_mean",
            "jerk_max",
            "path_irregularity",
            "heading_change",
            "task_density",
            "local_density",
        ]
        .into_iter()
        .chain(IMPACT_COLUMNS.iter().copied().filter(|_| impact));
        w.write_record(head).map_err(csv_err(path))?;
        for c in cells {
            for e in &c.episodes {
                let fixed = [
                    c.agent.clone(),
                    c.density.to_string(),
                    c.seed.to_string(),
                    e.episode.to_string(),
                    e.outcome.name().to_string(),
                    e.steps.to_string(),
                    e.collisions.to_string(),
                    py_float(e.min_dist as f64),
                    e.freezing_steps.to_string(),
                    py_float(e.path_length),
                    opt(e.path_efficiency()),
                    opt(e.time_to_goal()),
                    py_float(e.time_in_personal_space()),
                    py_float(e.min_clearance()),
                    py_float(e.avg_speed()),
                    e.obstacle_collisions.to_string(),
                    py_float(e.min_obstacle_clearance as f64),
                    py_float(e.social.spl),
                    opt(e.social.path_length_ratio),
                    opt(e.social.goal_traversal_ratio),
                    py_float(e.social.min_surface_dist),
                    opt(e.social.min_ttc),
                    py_float(e.social.intimate_share),
                    py_float(e.social.personal_share),
                    py_float(e.social.social_share),
                    e.social.robot_on_ped_collisions.to_string(),
                    e.social.ped_on_robot_collisions.to_string(),
                    opt(e.social.speed.mean()),
                    opt(e.social.speed.max()),
                    opt(e.social.acceleration.mean()),
                    opt(e.social.acceleration.max()),
                    opt(e.social.jerk.mean()),
                    opt(e.social.jerk.max()),
                    opt(e.social.path_irregularity),
                    py_float(e.social.heading_change),
                    py_float(e.task_density),
                    py_float(e.local_density),
                ];
                let i = e.social.impact;
                let impacts = [
                    opt(i.map(|i| i.extra_path)),
                    opt(i.map(|i| i.delay)),
                    opt(i.map(|i| i.social_work)),
                ];
                let row = fixed
                    .into_iter()
                    .chain(impacts.into_iter().filter(|_| impact));
                w.write_record(row).map_err(csv_err(path))?;
            }
        }
        flush_csv(&mut w, path)
    })
}
