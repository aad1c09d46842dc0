//! The hand-written learners ([`crate::rl::networks::mlp::fused`], [`crate::rl::networks::sarl::fused`],
//! [`crate::rl::networks::ds_rnn::fused`]) as one [`ShardGrad`]: each is its layer offsets, a workspace and
//! its loss-gradient function, so the worker plumbing is written once.

use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::shard::{Shard, ShardGrad};

/// A fused network's PPO loss gradient on one shard:
/// `(layers, params, shard, coefs, workspace, grad) → the shard's sums`.
pub type LossGradFn<L, W> = fn(&L, &[f32], &Shard<'_>, LossCoefs, &mut W, &mut [f32]) -> ShardStats;

/// A fused network as a [`ShardGrad`]: layer offsets `L` and workspace `W` (sized on first use).
#[derive(Clone, Debug)]
pub struct FusedGrad<L, W> {
    layers: L,
    n_params: usize,
    ws: W,
    loss_grad: LossGradFn<L, W>,
}

impl<L, W: Default> FusedGrad<L, W> {
    /// The learner of the network `layers` of `n_params` parameters.
    pub fn new(layers: L, n_params: usize, loss_grad: LossGradFn<L, W>) -> Self {
        Self {
            layers,
            n_params,
            ws: W::default(),
            loss_grad,
        }
    }
}

impl<L: Send, W: Send> ShardGrad for FusedGrad<L, W> {
    fn n_params(&self) -> usize {
        self.n_params
    }

    fn loss_grad(
        &mut self,
        params: &[f32],
        shard: &Shard<'_>,
        coefs: LossCoefs,
        grad: &mut [f32],
    ) -> ShardStats {
        (self.loss_grad)(&self.layers, params, shard, coefs, &mut self.ws, grad)
    }
}
