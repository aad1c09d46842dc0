//! Every PPO and training hyper-parameter, one documented field each, with the paper's values
//! as defaults (docs/reference-mode.md §10.2, §4.4–§4.5, §10.5).

use crate::rl::loss::coefs::LossCoefs;
use crate::rl::networks::architecture::Architecture;
use serde::{Deserialize, Serialize};

/// PPO hyper-parameters (SB3 2.7.1 `PPO` as the authors ran it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Parallel environments.
    pub n_envs: usize,
    /// Steps per env per rollout (rollout = n_envs·n_steps transitions).
    pub n_steps: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Passes over the rollout per update.
    pub n_epochs: usize,
    /// Adam learning rate (constant).
    pub learning_rate: f64,
    /// Adam ε.
    pub adam_eps: f64,
    /// Discount γ.
    pub gamma: f64,
    /// GAE λ.
    pub gae_lambda: f64,
    /// PPO clip range ε.
    pub clip_range: f64,
    /// Entropy coefficient.
    pub ent_coef: f64,
    /// Value-loss coefficient.
    pub vf_coef: f64,
    /// Global gradient-norm clip.
    pub max_grad_norm: f64,
    /// Normalise advantages per minibatch.
    pub normalize_advantage: bool,
    /// Initial log σ of the Gaussian.
    pub log_std_init: f64,
    /// Orthogonal initialisation (gains √2 hidden, 0.01 actor head, 1 value head).
    pub ortho_init: bool,
    /// Shards each minibatch is cut into for the data-parallel gradient (throng's, not SB3's):
    /// fixed by the config so results do not depend on the thread count; 2 uses both cores.
    pub update_shards: usize,
    /// Which implementation computes the gradients.
    pub learner: Learner,
    /// The actor-critic trained: `"mlp"` (docs/reference-mode.md §10.1), `"sarl"` (§11.3) or `"ds_rnn"` (§11.4).
    pub network: Architecture,
}

/// The gradient implementation of the PPO update (the same loss either way).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Learner {
    /// The network's hand-written forward and backward pass ([`crate::rl::networks::mlp::fused`],
    /// [`crate::rl::networks::sarl::fused`], [`crate::rl::networks::ds_rnn::fused`]).
    #[default]
    Fused,
    /// burn's autodiff on the network's module ([`crate::rl::ppo::burn_learner`]); any network.
    Burn,
}

impl PpoConfig {
    /// Whether every size training divides by is at least 1 (`n_envs`, `n_steps`,
    /// `batch_size`, `n_epochs`, `update_shards`); training refuses a config where one is 0.
    pub fn sizes_are_set(&self) -> bool {
        ![
            self.n_envs,
            self.n_steps,
            self.batch_size,
            self.n_epochs,
            self.update_shards,
        ]
        .contains(&0)
    }
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            n_envs: 64,
            n_steps: 2048,
            batch_size: 256,
            n_epochs: 5,
            learning_rate: 3e-4,
            adam_eps: 1e-5,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_range: 0.2,
            ent_coef: 0.01,
            vf_coef: 0.5,
            max_grad_norm: 0.5,
            normalize_advantage: true,
            log_std_init: 0.0,
            ortho_init: true,
            update_shards: 2,
            learner: Learner::Fused,
            network: Architecture::Mlp,
        }
    }
}

/// The training protocol around PPO.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Transitions to train for (the shipped PSS_Social ran 14 M; the β3 horizon is 12 M).
    pub total_timesteps: u64,
    /// Pedestrian slots of training envs.
    pub n_slots: usize,
    /// Smallest active pedestrian count drawn per episode.
    pub min_active: usize,
    /// Largest active pedestrian count drawn per episode.
    pub max_active: usize,
    /// Scenario per env index (`parse_scenario_mix`); `file:<path>:<fraction>` entries name
    /// scenario files, each keeping its own crowd ([`crate::env::training_mix`]).
    pub scenario_mix: String,
    /// Layout stream: "fast" (default) or "reference" (numpy MT19937 per env).
    pub rng: String,
    /// Steps between periodic checkpoints.
    pub checkpoint_every: u64,
    /// Completed training episodes in the rolling safe-success window of the best rule.
    pub best_window: usize,
    /// Episodes needed before a best checkpoint can be written.
    pub best_min_episodes: usize,
    /// Steps between best-rule checks (≥ 1000, i.e. every 16 VecEnv steps with 64 envs), when
    /// `best_check = "interval"`.
    pub best_check_every: u64,
    /// When the best rule runs (each baseline's callback, docs/reference-mode.md §10.5).
    pub best_check: BestCheck,
    /// The robot's base in the built-in scenarios (default holonomic, the paper's;
    /// `kinematics = { model = "unicycle" }`, docs/kinematics.md); a scenario file's envs
    /// keep the file's `[robot] kinematics`, and a mix needs one base.
    pub kinematics: crate::sim::kinematics::Kinematics,
    /// A pedestrian parameter set (`throng.crowd/1`, e.g. `assets/crowds/ucy_sfm.toml`, the SFM
    /// fitted to recorded crowds: docs/realism.md) for the built-in scenarios' crowds, its
    /// path relative to the working directory as the mix's files are; `None`: the paper's.
    /// A scenario file's envs keep the file's own `[crowd] params`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crowd: Option<String>,
    /// Several pedestrian sets for the built-in scenarios' crowds, one per env round-robin: the
    /// built-in envs, in env order, take entry 0, 1, …, 0, 1, … (`"paper"`: the paper's
    /// constants; else a `throng.crowd/1` file's path, relative to the working directory), so
    /// every rollout mixes episodes among every set (docs/navigator.md). Empty: `crowd` alone.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub crowds: Vec<String>,
    /// A protocol profile every training env runs under (`throng.protocol/1`, e.g.
    /// `assets/protocols/holonomic_1p75.toml`: the speed cap of a real base, its collision and
    /// goal rules; docs/evaluation.md "Protocol profiles"), its path relative to the working
    /// directory; `None`: the paper's rules.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub protocol: Option<String>,
}

/// When the best-checkpoint rule of docs/reference-mode.md §10.5 looks at the rolling safe success.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BestCheck {
    /// Whenever ≥ `best_check_every` transitions have passed since the last check
    /// (`run_social.SocialNavCallback`: PSS variants and Baseline).
    #[default]
    Interval,
    /// At the 2 %-progress prints, the 1st, 3rd, 5th … percent of `total_timesteps`
    /// (`train_baselines.BaselineCallback`: SARL; every SARL best step is an odd multiple of
    /// 120 k of 12 M).
    Progress,
    /// After every VecEnv step (`train_dsrnn.DSRNNCallback`: DS-RNN).
    EveryStep,
}

impl TrainConfig {
    /// Whether the best rule looks at the rolling score now, after `timesteps` transitions with
    /// its last look at `last_check` ([`BestCheck`]).
    pub fn best_check_due(&self, timesteps: u64, last_check: u64) -> bool {
        match self.best_check {
            BestCheck::Interval => timesteps - last_check >= self.best_check_every,
            BestCheck::Progress => {
                timesteps >= next_progress_check(last_check, self.total_timesteps)
            }
            BestCheck::EveryStep => true,
        }
    }
}

/// The first progress print, in percent of the run ([`BestCheck::Progress`]).
pub const PROGRESS_FIRST_PERCENT: u64 = 1;
/// Percent between progress prints ([`BestCheck::Progress`]).
pub const PROGRESS_STEP_PERCENT: u64 = 2;

/// The first progress print strictly after `last` transitions of a `total`-transition run:
/// `total·(1 + 2j)/100` for the smallest such j (docs/reference-mode.md §10.5, SARL).
pub fn next_progress_check(last: u64, total: u64) -> u64 {
    let at = |j: u64| total * (PROGRESS_FIRST_PERCENT + PROGRESS_STEP_PERCENT * j) / 100;
    // NOTE: j from a division, then a step forward past rounding; a few iterations at most.
    let step = (total * PROGRESS_STEP_PERCENT / 100).max(1);
    let mut j = last.saturating_sub(at(0)) / step;
    while at(j) <= last {
        j += 1;
    }
    at(j)
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            total_timesteps: 12_000_000,
            n_slots: 16,
            min_active: 11,
            max_active: 16,
            scenario_mix: "random:0.5,circle:0.5".into(),
            rng: "fast".into(),
            checkpoint_every: 500_000,
            best_window: 100,
            best_min_episodes: 20,
            best_check_every: 1000,
            best_check: BestCheck::Interval,
            kinematics: crate::sim::kinematics::Kinematics::Holonomic,
            crowd: None,
            crowds: Vec::new(),
            protocol: None,
        }
    }
}

impl LossCoefs {
    /// The coefficients of a PPO configuration.
    pub fn of(cfg: &PpoConfig) -> Self {
        Self {
            clip_range: cfg.clip_range as f32,
            vf_coef: cfg.vf_coef as f32,
            ent_coef: cfg.ent_coef as f32,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_checks_fall_on_odd_percents() {
        let total = 12_000_000;
        assert_eq!(next_progress_check(0, total), 120_000);
        assert_eq!(next_progress_check(119_999, total), 120_000);
        assert_eq!(next_progress_check(120_000, total), 360_000);
        assert_eq!(next_progress_check(120_064, total), 360_000);
        // SARL s9's best model was written at 8.28 M = 69 % of 12 M
        assert_eq!(next_progress_check(8_100_000, total), 8_280_000);
        assert_eq!(next_progress_check(total, total), 12_120_000);
        assert_eq!(next_progress_check(0, 10), 1, "tiny runs still check");
    }
}
