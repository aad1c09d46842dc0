//! One shard of a PPO minibatch, gathered into contiguous rows, and the interface every
//! network's loss gradient plugs into ([`ShardGrad`]): the fused learners, or a burn module
//! through autodiff.

use super::coefs::{LossCoefs, ShardStats};
use super::head_grad::Targets;

/// One shard of a PPO minibatch, gathered into contiguous rows.
#[derive(Clone, Copy, Debug)]
pub struct Shard<'a> {
    /// Normalised observations `[b, obs_dim]` (115, plus the lidar's rays).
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

impl<'a> Shard<'a> {
    /// The shard's PPO targets, for [`super::head_grad::head_loss_grad`].
    pub fn targets(&self) -> Targets<'a> {
        Targets {
            actions: self.actions,
            old_log_probs: self.old_log_probs,
            advantages: self.advantages,
            returns: self.returns,
            weight: self.weight,
            entropy: self.entropy,
        }
    }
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
