//! The training loop (SB3 `PPO.learn` with the authors' wrappers, SPEC §10.3): rollouts on a
//! [`VecEnv`](crate::env::VecEnv) with running observation normalisation, the truncation
//! bootstrap, GAE, PPO updates, the best-checkpoint rule of SPEC §10.5, periodic and final
//! checkpoints, and `metrics.csv`. This file holds the MLP and attention policies' rollout and
//! update; the rest, shared with LSTM-RL, is in `trainer_core`.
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

use super::DeviceKind;
use super::error::CheckpointError;
use super::network::Architecture;
use super::ppo::{Ppo, UpdateStats};
use super::rollout::Rollout;
use super::rollout_net::RolloutNet;
use super::run_config::RunConfig;
use super::sb3_init::initial_network_for;
use super::trainer_core::{Origin, Rollouts, TrainerCore, set_up};
use crate::env::{EnvConfig, EnvError, MixScenario, training_mix};
use crate::obs::OBS_DIM;
use crate::sim::rng::RngMode;
use burn::tensor::Device;
use rand::rngs::Xoshiro256PlusPlus;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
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

/// Why training stopped early or could not start.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The env configuration is invalid.
    #[error("training env: {cause}")]
    Env {
        /// Why.
        cause: EnvError,
    },
    /// A checkpoint could not be written or read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// A file could not be written.
    #[error("{}: {cause}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        cause: std::io::Error,
    },
    /// `--resume` without a periodic checkpoint.
    #[error("nothing to resume in {}: no periodic/ checkpoint; run without --resume first", .path.display())]
    NothingToResume {
        /// The output folder.
        path: PathBuf,
    },
    /// The optimiser state could not be saved or loaded.
    #[error("optimizer state {}: {reason}", .path.display())]
    Optimizer {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Bad settings.
    #[error("{0}")]
    Config(String),
}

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

/// `115 observation values` or `147 observation values (115 + 32 lidar rays)`, for messages.
pub(crate) fn describe_width(dim: usize) -> String {
    match dim.checked_sub(OBS_DIM) {
        Some(0) | None => format!("{dim} observation values"),
        Some(rays) => format!("{dim} observation values (115 + {rays} lidar rays)"),
    }
}

pub(crate) fn mix(seed: u64, salt: u64) -> u64 {
    // splitmix64 of (seed, salt): independent streams per purpose and update.
    let mut z = seed ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> TrainError + '_ {
    move |cause| TrainError::Io {
        path: path.to_path_buf(),
        cause,
    }
}

/// The training envs of a run configuration: scenario per env index, density range, slots.
/// A scenario file's env keeps the file's own crowd counts (drawn per episode from its
/// `count` ranges), slots, `max_steps`, pedestrian model and lidar; `n_slots` and the
/// `min_active..=max_active` randomisation apply to the built-in scenarios only.
///
/// # Errors
/// A bad scenario mix, scenario file or density range, envs whose observations differ in
/// length, or a lidar for a network that reads the paper's 115 values only (all but the MLP).
pub fn training_env_configs(cfg: &RunConfig) -> Result<Vec<EnvConfig>, TrainError> {
    let t = &cfg.train;
    let rng: RngMode = t.rng.parse().map_err(TrainError::Config)?;
    let scenarios =
        training_mix(&t.scenario_mix, cfg.ppo.n_envs).map_err(|cause| TrainError::Env { cause })?;
    let configs: Vec<EnvConfig> = scenarios
        .into_iter()
        .map(|sc| match sc {
            MixScenario::Builtin(sc) => EnvConfig {
                n_slots: t.n_slots,
                // NOTE: an empty crowd has nothing to randomise.
                density: (t.max_active > 0).then_some((t.min_active, t.max_active)),
                reward: cfg.reward.clone(),
                rng,
                ..EnvConfig::training(sc)
            },
            MixScenario::File(f) => EnvConfig {
                reward: cfg.reward.clone(),
                rng,
                ..EnvConfig::from_file(f)
            },
        })
        .collect();
    for c in &configs {
        c.validate().map_err(|cause| TrainError::Env { cause })?;
    }
    let dims: Vec<(usize, &str)> = configs
        .iter()
        .map(|c| (c.obs.obs_dim(), c.scenario_name()))
        .collect();
    if let Some((dim, name)) = dims.iter().find(|(d, _)| *d != dims[0].0) {
        return Err(TrainError::Config(format!(
            "train.scenario_mix: scenario {name} gives {dim} observation values but {} gives {}; every scenario of a mix needs the same [observation] lidar",
            dims[0].1, dims[0].0
        )));
    }
    // the same rays at another range read at another scale: a checkpoint records one range
    let ranges: Vec<Option<f32>> = configs
        .iter()
        .map(|c| c.obs.lidar.map(|l| l.range))
        .collect();
    if let Some(i) = ranges.iter().position(|r| *r != ranges[0]) {
        let m = |r: Option<f32>| r.map_or_else(|| "no".to_string(), |r| format!("a {r} m"));
        return Err(TrainError::Config(format!(
            "train.scenario_mix: scenario {} has {} lidar but {} has {} lidar; every scenario of a mix needs the same [observation] lidar (rays and range)",
            configs[i].scenario_name(),
            m(ranges[i]),
            dims[0].1,
            m(ranges[0])
        )));
    }
    // LIMITATION: SARL and DS-RNN split the 115 values into fixed slots and scalars
    if dims[0].0 != OBS_DIM && !cfg.ppo.network.reads_any_width() {
        return Err(TrainError::Config(format!(
            "train.scenario_mix: scenario {} gives {} but [ppo] network = \"{}\" reads the paper's {OBS_DIM} only; train it with network = \"mlp\" or \"lstm\", or remove [observation] lidar from the file",
            dims[0].1,
            describe_width(dims[0].0),
            network_key(cfg.ppo.network)
        )));
    }
    Ok(configs)
}

/// The `[ppo] network` key of an architecture.
pub(crate) fn network_key(arch: Architecture) -> String {
    serde_json::to_value(arch)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| arch.name().to_string())
}

/// The MLP and attention policies' half of the loop: the rollout of SB3
/// `PPO.collect_rollouts` and the update of [`Ppo`].
struct FeedForward {
    ppo: Ppo,
    device: Device,
    rollout: Rollout,
}

/// Trains PPO as configured; see the module docs for the loop.
///
/// # Errors
/// Invalid configuration, nothing to resume, or unwritable outputs.
pub fn train(
    cfg: &RunConfig,
    opts: &TrainOptions,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<TrainSummary, TrainError> {
    let p = &cfg.ppo;
    if [
        p.n_envs,
        p.n_steps,
        p.batch_size,
        p.n_epochs,
        p.update_shards,
    ]
    .contains(&0)
    {
        return Err(TrainError::Config(
            "[ppo] n_envs, n_steps, batch_size, n_epochs and update_shards must be at least 1"
                .into(),
        ));
    }
    if p.network == Architecture::Lstm {
        return super::recurrent_train::train_recurrent(cfg, opts, on_progress);
    }
    let (core, ppo) = set_up(cfg, opts, |origin, device| {
        let model = match origin {
            Origin::Resumed(net) => *net,
            Origin::Fresh { mut rng, obs_dim } => {
                initial_network_for(p.network, obs_dim, p, &mut rng, device)
                    .map_err(CheckpointError::from)?
            }
        };
        Ok(Ppo::new(&model, p.clone(), device))
    })?;
    let mut t = FeedForward {
        ppo,
        device: opts.device.device(),
        rollout: Rollout {
            n_envs: p.n_envs,
            obs_dim: core.obs_dim(),
            ..Default::default()
        },
    };
    core.run(&mut t, on_progress)
}

impl Rollouts for FeedForward {
    type Learner = Ppo;

    fn learner(&self) -> &Ppo {
        &self.ppo
    }

    fn collect(
        &mut self,
        core: &mut TrainerCore<'_>,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Result<(Vec<f32>, Vec<f32>), TrainError> {
        let cfg = core.cfg;
        let p = &cfg.ppo;
        // NOTE: for the MLP the rollout's network is the learner's own fused forward pass
        // (the same function the update differentiates); checkpoints get a burn copy.
        let (layout, params) = (self.ppo.layout(), &self.ppo.params);
        let mut net = RolloutNet::new(layout, params, p.learner, &self.device);
        let mut tv_net = RolloutNet::new(layout, params, p.learner, &self.device);
        self.rollout.clear();
        for _ in 0..p.n_steps {
            let out = net.forward(&core.stepper.obs_n);
            core.rollout_step(out, rng, &mut self.rollout, &self.ppo, |_, term| {
                tv_net.forward(term).1.to_vec()
            })?;
        }
        let last_values = net.forward(&core.stepper.obs_n).1.to_vec();
        Ok(core.gae(&self.rollout, &last_values))
    }

    fn update(
        &mut self,
        advantages: &[f32],
        returns: &[f32],
        rng: &mut Xoshiro256PlusPlus,
    ) -> UpdateStats {
        self.ppo.update(&self.rollout, advantages, returns, rng)
    }

    fn rollout(&self) -> &Rollout {
        &self.rollout
    }
}
