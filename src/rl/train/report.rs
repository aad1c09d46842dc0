//! What a training reports: the progress callback's view, the per-update `metrics.csv` row,
//! the trainer's state in `periodic/`, and the summary a finished run returns.

use serde::{Deserialize, Serialize};

/// What the progress callback sees after every VecEnv step batch.
#[derive(Clone, Debug, Default)]
pub struct Progress {
    /// Transitions so far.
    pub timesteps: u64,
    /// Transitions planned.
    pub total: u64,
    /// Rolling safe success of training episodes (last `best_window`).
    pub safe_success: f64,
    /// Rolling mean episode return (r_env).
    pub ep_return: f64,
    /// β3 now.
    pub beta3: f64,
    /// Updates done.
    pub updates: usize,
    /// The metrics of the update that just finished.
    pub last_update: Option<UpdateRecord>,
}

/// Per-update record written to `metrics.csv`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct UpdateRecord {
    /// Update index (1-based).
    pub update: usize,
    /// Transitions so far.
    pub timesteps: u64,
    /// End-to-end env-steps/s of this update.
    pub fps: f64,
    /// Rollout seconds.
    pub rollout_s: f64,
    /// Update seconds.
    pub update_s: f64,
    /// `losses/policy`.
    pub policy_loss: f64,
    /// `losses/value`.
    pub value_loss: f64,
    /// `losses/entropy`.
    pub entropy: f64,
    /// `losses/approx_kl`.
    pub approx_kl: f64,
    /// `losses/clip_fraction`.
    pub clip_fraction: f64,
    /// `losses/explained_variance`.
    pub explained_variance: f64,
    /// β3 at the end of the rollout.
    pub beta3: f64,
    /// Rolling safe success.
    pub safe_success: f64,
    /// Rolling success.
    pub success: f64,
    /// Rolling collisions per episode.
    pub collisions: f64,
    /// Rolling episode length.
    pub episode_length: f64,
    /// Rolling episode return (r_env).
    pub episode_return: f64,
    /// Best rolling safe success so far.
    pub best_safe_success: f64,
}

/// A finished training episode, for the rolling statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Goal reached without contact.
    pub safe: bool,
    /// Goal reached.
    pub success: bool,
    /// Σ C_t.
    pub collisions: u32,
    /// Steps.
    pub length: u32,
    /// Σ r_env.
    pub ret: f64,
}

/// Counters saved with the periodic checkpoint.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrainerState {
    /// Updates done.
    pub updates: usize,
    /// Transitions so far.
    pub timesteps: u64,
    /// Best rolling safe success.
    pub best_score: f64,
    /// Timesteps at which `best/` was last written (0: never). Default for files written
    /// before it was kept.
    #[serde(default)]
    pub best_at: u64,
    /// Timesteps at the last best check.
    pub last_check: u64,
    /// The rolling window.
    pub recent: Vec<EpisodeSummary>,
    /// Every env mid-episode.
    pub envs: Vec<crate::env::EnvSnapshot>,
    /// Σ r_env of each env's running episode.
    pub ep_returns: Vec<f64>,
    /// Whether each env's current observation starts an episode.
    pub episode_starts: Vec<bool>,
}

/// What a finished run reports.
#[derive(Clone, Debug, Default)]
pub struct TrainSummary {
    /// Transitions trained.
    pub timesteps: u64,
    /// Updates.
    pub updates: usize,
    /// Seconds in rollouts.
    pub rollout_s: f64,
    /// Seconds in updates.
    pub update_s: f64,
    /// Seconds of the rollouts spent stepping the envs (the rest: the policy, sampling,
    /// normalisation and bookkeeping).
    pub env_s: f64,
    /// Best rolling safe success.
    pub best_score: f64,
    /// Timesteps at which `best/` was last written.
    pub best_at: u64,
    /// Stopped by the stop flag.
    pub interrupted: bool,
    /// Observation values the network read (115 + lidar rays).
    pub obs_dim: usize,
}
