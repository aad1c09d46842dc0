//! The bookkeeping both training loops keep ([`super::train`] for the MLP and attention
//! policies, [`super::recurrent_train`] for LSTM-RL): the counters and rolling window of
//! finished episodes, the best rule of SPEC §10.5, `metrics.csv` rows, progress reports and
//! the `periodic/` checkpoint. Only the rollouts differ between the loops; this is the rest.

use super::adam::AdamFileError;
use super::checkpoint::{Checkpoint, CheckpointMeta, FORMAT_VERSION, obs_layout};
use super::error::CheckpointError;
use super::metrics_log::open_metrics;
use super::policy::ACTION_DIM;
use super::ppo::UpdateStats;
use super::ppo_config::TrainConfig;
use super::rollout::{Rollout, explained_variance};
use super::run_config::RunConfig;
use super::train::{
    EpisodeSummary, Progress, TrainError, TrainOptions, TrainSummary, TrainerState, UpdateRecord,
    io,
};
use crate::env::{VecEnv, VecStep, policy_rows_into};
use crate::obs::ObsNormalizer;
use crate::reward::beta3;
use burn::tensor::Device;
use std::collections::VecDeque;
use std::fs::File;
use std::path::Path;

/// The optimiser state inside `periodic/`.
pub(crate) const OPTIMIZER_FILE: &str = "adam.bin";

/// A run's counters, its rolling window of training episodes and each env's running return.
pub(crate) struct TrainerBook {
    /// What `periodic/trainer.toml` holds.
    pub state: TrainerState,
    /// The last `best_window` finished episodes.
    pub recent: VecDeque<EpisodeSummary>,
    /// Σ r_env of each env's running episode.
    pub ep_returns: Vec<f64>,
    /// Observation values the trained network reads (115 + lidar rays), for checkpoints.
    pub obs_dim: usize,
}

impl TrainerBook {
    /// The book of a fresh run (zero returns) or of a resumed `state`, training a network that
    /// reads `obs_dim` values.
    pub fn new(state: TrainerState, resume: bool, n_envs: usize, obs_dim: usize) -> Self {
        let recent = state.recent.iter().copied().collect();
        let ep_returns = if resume {
            state.ep_returns.clone()
        } else {
            vec![0.0; n_envs]
        };
        Self {
            state,
            recent,
            ep_returns,
            obs_dim,
        }
    }

    /// Rolling means of the window: (safe success, success, collisions, length, return).
    pub fn rolling(&self) -> (f64, f64, f64, f64, f64) {
        let n = self.recent.len().max(1) as f64;
        let sum = |f: &dyn Fn(&EpisodeSummary) -> f64| self.recent.iter().map(f).sum::<f64>() / n;
        (
            sum(&|e| f64::from(u8::from(e.safe))),
            sum(&|e| f64::from(u8::from(e.success))),
            sum(&|e| e.collisions as f64),
            sum(&|e| e.length as f64),
            sum(&|e| e.ret),
        )
    }

    /// Adds `step`'s r_env to the running returns and moves finished episodes into the
    /// window (at most `window` long); `dones` gets which envs finished.
    pub fn end_episodes(&mut self, step: &VecStep, window: usize, dones: &mut [bool]) {
        for (e, done_out) in dones.iter_mut().enumerate() {
            self.ep_returns[e] += step.terms[e].extrinsic.total;
            let done = step.terminated[e] || step.truncated[e];
            *done_out = done;
            if done {
                let info = &step.infos[e];
                self.recent.push_back(EpisodeSummary {
                    safe: info.goal_reached && info.episode_collisions == 0,
                    success: info.goal_reached,
                    collisions: info.episode_collisions as u32,
                    length: info.episode_steps,
                    ret: self.ep_returns[e],
                });
                while self.recent.len() > window {
                    self.recent.pop_front();
                }
                self.ep_returns[e] = 0.0;
            }
        }
    }

    /// The counting half of the best rule (SPEC §10.5): at a due check, the mean safe
    /// success of the window; strictly better with ≥ `best_min_episodes` episodes → the
    /// new best is recorded and `best/`'s source line returned, for the caller to save.
    pub fn best_check(&mut self, t: &TrainConfig) -> Option<String> {
        if !t.best_check_due(self.state.timesteps, self.state.last_check) {
            return None;
        }
        self.state.last_check = self.state.timesteps;
        if self.recent.len() < t.best_min_episodes {
            return None;
        }
        let (score, ..) = self.rolling();
        if score > self.state.best_score {
            self.state.best_score = score;
            self.state.best_at = self.state.timesteps;
            return Some(format!(
                "throng train (best: rolling safe success {score:.3} at {} steps)",
                self.state.timesteps
            ));
        }
        None
    }

    /// The metadata of a checkpoint of this run.
    pub fn meta(
        &self,
        cfg: &RunConfig,
        opts: &TrainOptions,
        architecture: String,
        source: &str,
    ) -> CheckpointMeta {
        CheckpointMeta {
            format_version: FORMAT_VERSION,
            architecture,
            obs_layout: obs_layout(self.obs_dim),
            obs_dim: self.obs_dim,
            action_dim: ACTION_DIM,
            agent_name: cfg.name.clone(),
            seed: Some(opts.seed),
            num_timesteps: Some(self.state.timesteps),
            source: source.to_string(),
        }
    }

    /// What the progress callback sees now (no update record).
    pub fn progress(&self, cfg: &RunConfig, total: u64) -> Progress {
        let (safe, _, _, _, ret) = self.rolling();
        Progress {
            timesteps: self.state.timesteps,
            total,
            safe_success: safe,
            ep_return: ret,
            beta3: beta3(&cfg.reward.beta3, self.state.timesteps),
            updates: self.state.updates,
            last_update: None,
        }
    }

    /// The `metrics.csv` row of `update`.
    #[expect(
        clippy::too_many_arguments,
        reason = "one row gathers the update, its rollout and its timings"
    )]
    pub fn record(
        &self,
        cfg: &RunConfig,
        update: usize,
        s: &UpdateStats,
        r: &Rollout,
        ret: &[f32],
        rollout_s: f64,
        update_s: f64,
    ) -> UpdateRecord {
        let (safe, success, coll, len, epret) = self.rolling();
        UpdateRecord {
            update,
            timesteps: self.state.timesteps,
            fps: r.values.len() as f64 / (rollout_s + update_s).max(1e-9),
            rollout_s,
            update_s,
            policy_loss: s.policy_loss,
            value_loss: s.value_loss,
            entropy: s.entropy,
            approx_kl: s.approx_kl,
            clip_fraction: s.clip_fraction,
            explained_variance: explained_variance(&r.values, ret),
            beta3: beta3(&cfg.reward.beta3, self.state.timesteps),
            safe_success: safe,
            success,
            collisions: coll,
            episode_length: len,
            episode_return: epret,
            best_safe_success: self.state.best_score,
        }
    }

    /// `trainer.toml` for `periodic/`: the counters with the window, the returns and every
    /// env mid-episode.
    ///
    /// # Errors
    /// The state does not serialise.
    pub fn periodic_text(&mut self, venv: &VecEnv) -> Result<String, TrainError> {
        self.state.recent = self.recent.iter().copied().collect();
        self.state.envs = venv.save_state().0;
        self.state.ep_returns.clone_from(&self.ep_returns);
        toml::to_string(&self.state).map_err(|e| TrainError::Config(e.to_string()))
    }

    /// The run's totals from the counters.
    pub fn finish(&self, mut summary: TrainSummary) -> TrainSummary {
        summary.timesteps = self.state.timesteps;
        summary.best_score = self.state.best_score;
        summary.best_at = self.state.best_at;
        summary.obs_dim = self.obs_dim;
        summary
    }
}

/// The first observations of the run, as the policy reads them (`[E, 115 + rays]` row-major,
/// [`policy_rows_into`]): a resumed run restores its envs from the state, a fresh one resets
/// them and feeds the normaliser; with each env's episode-start flag.
pub(crate) fn first_observations(
    book: &mut TrainerBook,
    venv: &mut VecEnv,
    normalizer: &mut ObsNormalizer,
    resume: bool,
    n_envs: usize,
) -> (Vec<f32>, Vec<bool>) {
    let starts = if resume {
        let envs = std::mem::take(&mut book.state.envs);
        venv.restore_state(&envs, book.state.timesteps);
        book.state.episode_starts.clone()
    } else {
        venv.reset();
        venv.set_total_steps(book.state.timesteps);
        vec![true; n_envs]
    };
    let mut raw = Vec::new();
    policy_rows_into(venv.observations(), venv.lidar(), &mut raw);
    if !resume {
        normalizer.update(&rows(&raw, venv.obs_dim()));
    }
    (raw, starts)
}

/// The rows of a row-major `[·, dim]` buffer, for the normaliser.
pub(crate) fn rows(flat: &[f32], dim: usize) -> Vec<&[f32]> {
    flat.chunks_exact(dim).collect()
}

/// `out/metrics.csv` when the run writes, continued after the resumed update.
///
/// # Errors
/// The file cannot be opened.
pub(crate) fn open_run_metrics(
    opts: &TrainOptions,
    state: &TrainerState,
) -> Result<Option<csv::Writer<File>>, TrainError> {
    if !opts.write {
        return Ok(None);
    }
    let path = opts.out.join("metrics.csv");
    let resume_after = opts.resume.then_some(state.updates);
    Ok(Some(open_metrics(&path, resume_after).map_err(io(&path))?))
}

/// Appends `rec` to `metrics.csv` (if open) and flushes it, so a kill loses no finished row.
///
/// # Errors
/// The row cannot be written.
pub(crate) fn write_metrics_row(
    metrics: Option<&mut csv::Writer<File>>,
    path: &Path,
    rec: &UpdateRecord,
) -> Result<(), TrainError> {
    if let Some(w) = metrics {
        w.serialize(rec).map_err(|e| TrainError::Io {
            path: path.to_path_buf(),
            cause: std::io::Error::other(e),
        })?;
        w.flush().map_err(io(path))?;
    }
    Ok(())
}

/// `periodic/` of a resumed run: its checkpoint and counters.
///
/// # Errors
/// No periodic checkpoint, or an unreadable one.
pub(crate) fn load_periodic(
    opts: &TrainOptions,
    device: &Device,
) -> Result<(Checkpoint, TrainerState), TrainError> {
    let periodic = opts.out.join("periodic");
    if !periodic.join("checkpoint.toml").exists() {
        return Err(TrainError::NothingToResume {
            path: opts.out.clone(),
        });
    }
    let ck = Checkpoint::load(&periodic, device)?;
    let text = std::fs::read_to_string(periodic.join("trainer.toml")).map_err(io(&periodic))?;
    let state = toml::from_str(&text)
        .map_err(|e| TrainError::Config(format!("periodic/trainer.toml: {}", e.message())))?;
    Ok((ck, state))
}

/// Loads the optimiser state of `periodic/` with `load`.
///
/// # Errors
/// The file is missing or does not fit the optimiser.
pub(crate) fn load_optimizer(
    opts: &TrainOptions,
    load: impl FnOnce(&Path) -> Result<(), AdamFileError>,
) -> Result<(), TrainError> {
    let path = opts.out.join("periodic").join(OPTIMIZER_FILE);
    load(&path).map_err(|e| TrainError::Optimizer {
        path: path.clone(),
        reason: e.to_string(),
    })
}

/// A resumed state must have one snapshot per configured env.
///
/// # Errors
/// The counts differ.
pub(crate) fn check_env_count(
    opts: &TrainOptions,
    state: &TrainerState,
    n_envs: usize,
) -> Result<(), TrainError> {
    if opts.resume && state.envs.len() != n_envs {
        return Err(TrainError::Config(format!(
            "periodic/trainer.toml holds {} envs but the config has {}; resume with the same config",
            state.envs.len(),
            n_envs
        )));
    }
    Ok(())
}

/// Writes `ck` to `out/periodic` with the optimiser (`save_optimizer`), `trainer.toml`
/// (`text`) and whatever `save_more` adds.
///
/// NOTE: all of it goes into the folder before it is renamed into place, so a crash never
/// leaves a periodic/ whose parts disagree.
///
/// # Errors
/// Any part cannot be written.
pub(crate) fn save_periodic(
    ck: &Checkpoint,
    out: &Path,
    text: &str,
    save_optimizer: impl FnOnce(&Path) -> Result<(), AdamFileError>,
    save_more: impl FnOnce(&Path) -> Result<(), CheckpointError>,
) -> Result<(), TrainError> {
    ck.save_with(&out.join("periodic"), |tmp| {
        let path = tmp.join(OPTIMIZER_FILE);
        save_optimizer(&path).map_err(|e| CheckpointError::Store {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        save_more(tmp)?;
        let path = tmp.join("trainer.toml");
        std::fs::write(&path, text).map_err(|cause| CheckpointError::Io { path, cause })
    })?;
    Ok(())
}
