//! How to run one training: seed, output folder, device, resume, limits, stop flag.

use crate::rl::networks::device::DeviceKind;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

/// How to run one training.
#[derive(Clone, Debug)]
pub struct TrainOptions {
    /// Seed of everything (envs, init, sampling, minibatches).
    pub seed: u64,
    /// Output folder (`best/`, `final/`, `periodic/`, `metrics.csv`).
    pub out: PathBuf,
    /// burn device.
    pub device: DeviceKind,
    /// Continue from `out/periodic`.
    pub resume: bool,
    /// Stop after this many updates (benchmarks); `None`: run the configured timesteps.
    pub max_updates: Option<usize>,
    /// Write checkpoints and metrics (off for benchmarks).
    pub write: bool,
    /// Set to stop after the current update (Ctrl-C): a checkpoint is written, then it returns.
    pub stop: Arc<AtomicBool>,
}
