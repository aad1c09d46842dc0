//! Why an evaluation could not run; each message names the problem and the fix.

use crate::env::EnvError;
use std::path::PathBuf;

/// A rejected or failed evaluation.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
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
    /// An environment could not be built (e.g. a density beyond 24 slots).
    #[error("density {density}: {cause}")]
    Env {
        /// The density.
        density: usize,
        /// Why.
        cause: EnvError,
    },
    /// A learned policy reads observations of another length than the env gives (a lidar).
    #[error(
        "policy {agent} reads {policy_dim} observation values but scenario {scenario} gives {env_dim} (115 + {} lidar rays); evaluate a policy trained with the same [observation] lidar",
        .env_dim.saturating_sub(crate::obs::OBS_DIM)
    )]
    ObsDim {
        /// Agent name.
        agent: String,
        /// What the checkpoint reads.
        policy_dim: usize,
        /// What the env gives.
        env_dim: usize,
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
