//! Data-parallel minibatch gradients: a minibatch is cut into a fixed number of contiguous
//! shards, each shard's loss gradient is computed on its own worker (in parallel on the
//! current rayon pool), and the shard gradients are summed in shard order.
//!
//! The shard count is part of the configuration, not the thread count: with one thread the
//! shards run one after the other and give bit-identical results, so a run does not depend on
//! how many cores it had. Changing the shard count changes the order of floating-point sums
//! (the same mathematics, other rounding).
//!
//! Any network plugs in through [`ShardGrad`]: the fused MLP, or a burn module through
//! autodiff ([`super::burn_grad`]).

use super::policy::ACTION_DIM;
use super::rollout::Rollout;
use crate::obs::OBS_DIM;
use rayon::prelude::*;

/// One shard of a PPO minibatch, gathered into contiguous rows.
#[derive(Clone, Copy, Debug)]
pub struct Shard<'a> {
    /// Normalised observations `[b, 115]`.
    pub obs: &'a [f32],
    /// Raw sampled actions `[b, 5]`.
    pub actions: &'a [f32],
    /// log π_old `[b]`.
    pub old_log_probs: &'a [f32],
    /// Advantages, already normalised over the whole minibatch `[b]`.
    pub advantages: &'a [f32],
    /// Returns `[b]`.
    pub returns: &'a [f32],
    /// 1 / (samples in the whole minibatch): the shard's terms are its share of the means.
    pub weight: f32,
    /// Whether this shard carries the (sample-independent) entropy bonus.
    pub entropy: bool,
}

/// The loss coefficients of SPEC §10.2.
#[derive(Clone, Copy, Debug)]
pub struct LossCoefs {
    /// ε of the clipped ratio.
    pub clip_range: f32,
    /// Value-loss coefficient.
    pub vf_coef: f32,
    /// Entropy coefficient.
    pub ent_coef: f32,
}

impl LossCoefs {
    /// The coefficients of a PPO configuration.
    pub fn of(cfg: &super::ppo_config::PpoConfig) -> Self {
        Self {
            clip_range: cfg.clip_range as f32,
            vf_coef: cfg.vf_coef as f32,
            ent_coef: cfg.ent_coef as f32,
        }
    }
}

/// Sums over a shard's samples, for the update's diagnostics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShardStats {
    /// Σ −min(r·Â, clip(r)·Â).
    pub policy_loss: f64,
    /// Σ (R̂ − V)².
    pub value_loss: f64,
    /// Σ (r − 1) − log r.
    pub approx_kl: f64,
    /// Samples with |r − 1| > ε.
    pub clipped: usize,
}

/// A network's PPO loss gradient on one shard.
pub trait ShardGrad: Send {
    /// Parameters of the network (the length of `params` and `grad`).
    fn n_params(&self) -> usize;
    /// Writes the gradient of the shard's share of the loss to `grad` and returns its sums.
    fn loss_grad(
        &mut self,
        params: &[f32],
        shard: &Shard<'_>,
        coefs: LossCoefs,
        grad: &mut [f32],
    ) -> ShardStats;
}

/// One shard's gathered rows, gradient buffer and network.
pub struct Worker {
    net: Box<dyn ShardGrad>,
    obs: Vec<f32>,
    actions: Vec<f32>,
    old_log_probs: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
    grad: Vec<f32>,
}

impl Worker {
    /// A worker around `net`.
    pub fn new(net: Box<dyn ShardGrad>) -> Self {
        let n = net.n_params();
        Self {
            net,
            obs: Vec::new(),
            actions: Vec::new(),
            old_log_probs: Vec::new(),
            advantages: Vec::new(),
            returns: Vec::new(),
            grad: vec![0.0; n],
        }
    }
}

/// What a minibatch is made of: rollout rows `idx` with their normalised advantages and
/// returns (indexed like `idx`).
pub struct Minibatch<'a> {
    /// The rollout.
    pub rollout: &'a Rollout,
    /// Its rows in this minibatch.
    pub idx: &'a [usize],
    /// Normalised advantages, `[idx.len()]`.
    pub advantages: &'a [f32],
    /// Returns of the rollout, `[T·E]`.
    pub returns: &'a [f32],
}

/// The minibatch gradient (sum of the shards', in shard order) into `grad`, and the summed
/// statistics. One shard per worker; shard `k` holds rows `[k·n/S, (k+1)·n/S)`.
pub fn minibatch_grad(
    workers: &mut [Worker],
    params: &[f32],
    mb: &Minibatch<'_>,
    coefs: LossCoefs,
    grad: &mut [f32],
) -> ShardStats {
    let n = mb.idx.len();
    let shards = workers.len();
    let weight = 1.0 / n.max(1) as f32;
    let stats: Vec<ShardStats> = workers
        .par_iter_mut()
        .enumerate()
        .map(|(k, w)| {
            let rows = k * n / shards..(k + 1) * n / shards;
            let r = mb.rollout;
            w.obs.clear();
            w.actions.clear();
            w.old_log_probs.clear();
            w.returns.clear();
            for &i in &mb.idx[rows.clone()] {
                w.obs
                    .extend_from_slice(&r.obs[i * OBS_DIM..(i + 1) * OBS_DIM]);
                w.actions
                    .extend_from_slice(&r.actions[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
                w.old_log_probs.push(r.log_probs[i]);
                w.returns.push(mb.returns[i]);
            }
            w.advantages.clear();
            w.advantages.extend_from_slice(&mb.advantages[rows]);
            let shard = Shard {
                obs: &w.obs,
                actions: &w.actions,
                old_log_probs: &w.old_log_probs,
                advantages: &w.advantages,
                returns: &w.returns,
                weight,
                entropy: k == 0,
            };
            w.net.loss_grad(params, &shard, coefs, &mut w.grad)
        })
        .collect();
    grad.copy_from_slice(&workers[0].grad);
    for w in &workers[1..] {
        grad.iter_mut().zip(&w.grad).for_each(|(g, x)| *g += *x);
    }
    stats
        .iter()
        .fold(ShardStats::default(), |acc, s| ShardStats {
            policy_loss: acc.policy_loss + s.policy_loss,
            value_loss: acc.value_loss + s.value_loss,
            approx_kl: acc.approx_kl + s.approx_kl,
            clipped: acc.clipped + s.clipped,
        })
}
