//! Learning: the actor-critic networks (burn modules for checkpoints and evaluation, and their
//! forward and backward passes written out by hand for training), checkpoints (throng's folder
//! format and the authors' Stable-Baselines3 files), and PPO training.
//!
//! The folders, bottom to top; each uses only those above it in this list:
//! 1. `ops`: CPU kernels, the Gaussian head, orthogonal init, Adam;
//! 2. `loss`: PPO's loss terms, targets, shards and their gradient interface;
//! 3. `networks`: the MLP, SARL, DS-RNN and LSTM, the [`Network`] enum, the flat layout;
//! 4. `config` (run configurations) and `checkpoint` (folders, SB3 import);
//! 5. `ppo`: rollouts, learners and the feed-forward and recurrent updates;
//! 6. `train`: the training loop, its options, reports and envs.
//!
//! `tests/layering.rs` holds this order.

pub mod checkpoint;
pub mod config;
#[cfg(test)]
mod grad_check;
pub mod loss;
pub mod networks;
pub mod ops;
pub mod ppo;
pub mod train;

pub use checkpoint::{Checkpoint, CheckpointError, CheckpointMeta, import_sb3};
pub use networks::{ActorCritic, Architecture, DeviceKind, Network};
