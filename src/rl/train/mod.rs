//! The training loop (SB3 `PPO.learn` with the authors' wrappers, docs/reference-mode.md §10.3): rollouts on a
//! [`VecEnv`](crate::env::VecEnv) with running observation normalisation, the truncation
//! bootstrap, GAE, PPO updates, the best-checkpoint rule of docs/reference-mode.md §10.5, periodic and final
//! checkpoints, and `metrics.csv`. The MLP and attention policies' rollout and
//! update are in `feed_forward`, LSTM-RL's in `recurrent`; what both share is in `trainer` and `book`.
//!
//! One VecEnv step, in the reference order:
//! 1. normalise the current observations (already done when they arrived) and sample a ~ π;
//! 2. clip a to [−1, 1] and step every env (SFM → MPE → clamp → r_env → observation);
//! 3. the env computes r_pss; the VecEnv adds β3·r_pss and the extra collision penalty;
//! 4. the normaliser is updated with the new raw observations, then normalises them (and the
//!    terminal observations of finished episodes);
//! 5. truncated episodes bootstrap `r += γ·V(terminal_obs)`; the best rule may save.
//!
//! With a lidar (scenario files with `[observation] lidar`, the MLP only) every row the
//! normaliser, the rollout and the network see is the 115 values followed by the rays.

mod bookkeeping;
mod dispatch;
mod envs;
mod error;
mod feed_forward;
mod metrics_log;
mod options;
mod recurrent;
mod report;
mod trainer;

pub use dispatch::train;
pub use envs::training_env_configs;
pub use error::TrainError;
pub use options::TrainOptions;
pub use report::{EpisodeSummary, Progress, TrainSummary, TrainerState, UpdateRecord};
