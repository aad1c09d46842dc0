//! Why an evaluation could not run; each message names the problem and the fix.

use crate::env::EnvError;
use std::path::PathBuf;

/// A rejected or failed evaluation.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// A policy that reads the world as the single robot, asked to drive one of several.
    #[error(
        "{policy} reads the world as the single robot and cannot drive one of several; use a learned policy, orca or sfm with --robots"
    )]
    PolicyAmongRobots {
        /// The policy's name.
        policy: String,
    },
    /// `--densities` was empty.
    #[error("the density list is empty; pass e.g. --densities 11,13,15")]
    NoDensities,
    /// `--seeds` was empty.
    #[error("the seed list is empty; pass e.g. --seeds 42")]
    NoSeeds,
    /// `--episodes 0`.
    #[error("--episodes must be at least 1")]
    NoEpisodes,
    /// No policy was named.
    #[error("no policy to evaluate; pass --policy orca (or sfm)")]
    NoPolicies,
    /// A set of per-seed models asked to run on a layout seed it has no model for.
    #[error(
        "{agent} has a model for layout seeds {have} (each runs on its own seed), not for seed {seed}; pass --seeds {have} or a subset, or one seed's folder to run it on every seed"
    )]
    SeedWithoutModel {
        /// Agent name.
        agent: String,
        /// The seed without a model.
        seed: u64,
        /// The seeds it has, comma-separated.
        have: String,
    },
    /// `--crowd` with a scenario file, which names its own crowd.
    #[error(
        "--crowd applies to the built-in scenarios, but {file} is a scenario file; name the set in the file as [crowd] params instead"
    )]
    CrowdWithFile {
        /// The file's name.
        file: String,
    },
    /// More episodes asked for than a task list has rows.
    #[error(
        "{episodes} episodes asked for but the task list {} has {tasks} rows (one per episode); pass --episodes {tasks} or fewer, or leave it out",
        .path.display()
    )]
    EpisodesBeyondTasks {
        /// Episodes asked for.
        episodes: usize,
        /// Rows of the list.
        tasks: usize,
        /// The list.
        path: PathBuf,
    },
    /// An environment could not be built (e.g. a density beyond 24 slots).
    #[error("density {density}: {cause}")]
    Env {
        /// The density.
        density: usize,
        /// Why.
        cause: EnvError,
    },
    /// A learned policy meets a robot base other than the one it was trained on (its outputs
    /// would mean forces to one and speeds to the other).
    #[error(
        "policy {agent} was trained on a {policy} robot but scenario {scenario} runs a {env} one; evaluate it with --kinematics {policy} (or train a policy for the {env} base, docs/kinematics.md)"
    )]
    Kinematics {
        /// Agent name.
        agent: String,
        /// The base its checkpoint records.
        policy: crate::sim::kinematics::KinematicsKind,
        /// The sweep's base.
        env: crate::sim::kinematics::KinematicsKind,
        /// The scenario's name.
        scenario: String,
    },
    /// A learned policy meets observations written in another frame than its training's
    /// (docs/training.md "The ego frame").
    #[error(
        "policy {agent} was trained on the {policy} observation frame but this run observes in the {env} frame; evaluate it with --obs-frame {policy} (policies of different frames need separate runs)"
    )]
    ObsFrame {
        /// Agent name.
        agent: String,
        /// The frame its checkpoint records.
        policy: crate::obs::ObsFrame,
        /// The sweep's frame.
        env: crate::obs::ObsFrame,
    },
    /// A learned policy reads observations of another length than the env gives (a lidar).
    #[error(
        "policy {agent} reads {policy_dim} observation values {} but scenario {scenario} gives {env_dim} {}; {}",
        lidar_note(*.policy_dim, *.base),
        lidar_note(*.env_dim, *.base),
        obs_dim_fix(*.policy_dim, *.base)
    )]
    ObsDim {
        /// Agent name.
        agent: String,
        /// What the checkpoint reads.
        policy_dim: usize,
        /// What the env gives.
        env_dim: usize,
        /// Base-state values after the 115 in both (a non-holonomic robot's 4; the bases
        /// match, or [`EvalError::Kinematics`] would have refused it).
        base: usize,
        /// The scenario's name.
        scenario: String,
    },
    /// A lidar policy meets the same rays at another range: its inputs would be of another
    /// scale than in its training.
    #[error(
        "policy {agent} was trained with a {policy_range} m lidar but scenario {scenario} has a {env_range} m one (the same {rays} rays at another scale); evaluate it on a scenario file with [observation] lidar = {{ rays = {rays}, range = {policy_range:?} }}, as in its training, or retrain it on this lidar"
    )]
    LidarRange {
        /// Agent name.
        agent: String,
        /// The rays of both.
        rays: usize,
        /// The range its checkpoint records, m.
        policy_range: f32,
        /// The scenario's range, m.
        env_range: f32,
        /// The scenario's name.
        scenario: String,
    },
    /// The output folder cannot be written.
    #[error("cannot write to {}: {cause}; choose another --out", .path.display())]
    Output {
        /// The path.
        path: PathBuf,
        /// The I/O error (the message includes it).
        cause: std::io::Error,
    },
    /// A CSV could not be written.
    #[error("cannot write {}: {cause}", .path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The CSV error.
        cause: csv::Error,
    },
    /// A plot could not be drawn.
    #[error("cannot draw {}: {reason}", .path.display())]
    Plot {
        /// The file.
        path: PathBuf,
        /// What the plotting backend said.
        reason: String,
    },
}

/// What an observation of `dim` values holds, `base` of them a robot base's state:
/// `(no lidar)`, `(115 + 32 lidar rays)` or `(115 + 4 base-state values + 32 lidar rays)`.
fn lidar_note(dim: usize, base: usize) -> String {
    let head = if base == 0 {
        "115".to_string()
    } else {
        format!("115 + {base} base-state values")
    };
    match dim.checked_sub(crate::obs::OBS_DIM + base) {
        Some(0) | None if base == 0 => "(no lidar)".into(),
        Some(0) | None => format!("({head}, no lidar)"),
        Some(rays) => format!("({head} + {rays} lidar rays)"),
    }
}

/// What to do when a policy of `policy_dim` values meets another width.
fn obs_dim_fix(policy_dim: usize, base: usize) -> String {
    match policy_dim.checked_sub(crate::obs::OBS_DIM + base) {
        Some(0) | None => {
            "evaluate a policy trained with the same [observation] lidar, or this one on a scenario without it".into()
        }
        Some(rays) => format!(
            "evaluate it on a scenario file with [observation] lidar = {{ rays = {rays}, … }}, as in its training"
        ),
    }
}
