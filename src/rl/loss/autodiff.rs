//! PPO's loss terms as burn tensors, for the autodiff learner and the tests that check the
//! hand-written gradients against it [PPO-5…PPO-9].

use crate::obs::ACTION_DIM;
use crate::rl::ops::gaussian::HALF_LN_2PI;
use burn::tensor::Tensor;

/// The loss terms of one minibatch.
pub struct Losses {
    /// [PPO-5] `−E[min(r·Â, clip(r, 1 − ε, 1 + ε)·Â)]`, shape `[1]`.
    pub policy: Tensor<1>,
    /// [PPO-6] `E[(R̂ − V)²]`, shape `[1]`.
    pub value: Tensor<1>,
    /// [PPO-7] H of the Gaussian, shape `[1]`.
    pub entropy: Tensor<1>,
    /// `log π(a) − log π_old(a)`, shape `[b]`.
    pub log_ratio: Tensor<1>,
}

/// A minibatch as tensors.
pub struct LossInputs {
    /// Normalised observations `[b, obs_dim]` (115, plus the lidar rays for the MLP).
    pub obs: Tensor<2>,
    /// Raw sampled actions `[b, 5]`.
    pub actions: Tensor<2>,
    /// log π_old `[b]`.
    pub old_log_probs: Tensor<1>,
    /// Advantages (already normalised) `[b]`.
    pub advantages: Tensor<1>,
    /// Returns `[b]`.
    pub returns: Tensor<1>,
}

/// PPO's loss terms given the network's outputs on `x.obs`: μ `[b, 5]`, V `[b, 1]` and
/// log σ `[5]` (any network).
pub fn ppo_losses_of(
    mu: Tensor<2>,
    v: Tensor<2>,
    log_std: Tensor<1>,
    x: LossInputs,
    clip_range: f64,
) -> Losses {
    let ls = log_std.clone().unsqueeze::<2>(); // [1, 5]
    let diff = x.actions - mu; // [b, 5]
    let inv_var = ls.clone().mul_scalar(-2.0).exp(); // [1, 5]
    // [PPO-9] log π(a) of the stored raw action
    let lp = (diff.clone() * diff * inv_var).mul_scalar(-0.5) - ls;
    let lp = lp
        .sum_dim(1)
        .squeeze_dim::<1>(1)
        .sub_scalar(HALF_LN_2PI * ACTION_DIM as f64); // [b]
    let log_ratio = lp - x.old_log_probs;
    let ratio = log_ratio.clone().exp(); // [b]
    let eps = clip_range;
    let pg_loss1 = x.advantages.clone() * ratio.clone();
    let pg_loss2 = x.advantages * ratio.clamp(1.0 - eps, 1.0 + eps);
    let policy = pg_loss1.min_pair(pg_loss2).mean().neg();
    let v_err = x.returns - v.squeeze_dim::<1>(1);
    let value = (v_err.clone() * v_err).mean();
    // H = Σ (½ + ½ ln 2π + log σ), identical for every sample
    let entropy = log_std.add_scalar(0.5 + HALF_LN_2PI).sum();
    Losses {
        policy,
        value,
        entropy,
        log_ratio,
    }
}
