//! Test helpers of the learners' gradient checks: one PPO batch whose ratios straddle the
//! clip range, the loss sums two learners of the same loss must agree on, and the fused
//! attention learners' comparison with the burn module and its autodiff.

use crate::obs::ACTION_DIM as A;
use crate::obs::OBS_DIM;
use crate::rl::config::ppo::PpoConfig;
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::shard::{Shard, ShardGrad};
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::ops::gaussian;
use crate::rl::ppo::burn_learner::BurnGrad;
use crate::rl::ppo::sb3_init::initial_sb3_state_dict;
use burn::tensor::{Device, Tensor, TensorData};
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use std::sync::Arc;

/// log π_old of each sample: log π(`act` | `mu`, σ) less `shift`, so the ratios straddle the
/// clip range and both branches of the clipped objective are exercised.
pub fn shifted_old_log_probs(act: &[f32], mu: &[f32], log_std: &[f32], shift: &[f32]) -> Vec<f32> {
    (0..shift.len())
        .map(|i| {
            (gaussian::log_prob(&act[i * A..(i + 1) * A], &mu[i * A..(i + 1) * A], log_std)
                - f64::from(shift[i])) as f32
        })
        .collect()
}

/// The whole batch as one shard, entropy term included.
pub fn whole_batch<'a>(
    obs: &'a [f32],
    actions: &'a [f32],
    old_log_probs: &'a [f32],
    advantages: &'a [f32],
    returns: &'a [f32],
) -> Shard<'a> {
    Shard {
        obs,
        actions,
        old_log_probs,
        advantages,
        returns,
        weight: 1.0 / returns.len() as f32,
        entropy: true,
    }
}

/// Both learners clip the same samples of the `b` (some, not all) and agree on the sums.
pub fn assert_stats_agree(fused: &ShardStats, reference: &ShardStats, b: usize) {
    assert!(
        fused.clipped > 3 && fused.clipped < b - 3,
        "clipped {}",
        fused.clipped
    );
    assert_eq!(fused.clipped, reference.clipped);
    assert!((fused.policy_loss - reference.policy_loss).abs() < 1e-4 * b as f64);
    assert!((fused.value_loss - reference.value_loss).abs() < 1e-4 * b as f64);
}

/// `arch`'s layout and SB3's initial parameters from `seed`, each nudged by up to ±0.05 so that
/// biases and heads are non-zero and every term is exercised, then `b` observations `[b, 115]`
/// in (−2, 2), all from the one generator.
pub fn nudged_params_and_obs(
    arch: Architecture,
    seed: u64,
    b: usize,
) -> (Arc<ParamOffsets>, Vec<f32>, Vec<f32>) {
    let layout = Arc::new(ParamOffsets::of(arch));
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let sd = initial_sb3_state_dict(arch, &PpoConfig::default(), &mut rng);
    let mut p = layout.flat_from_state_dict(&sd).unwrap();
    for x in p.iter_mut() {
        *x += rng.random_range(-0.05..0.05);
    }
    let obs: Vec<f32> = (0..b * OBS_DIM)
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    (layout, p, obs)
}

/// Asserts that a fused forward pass's μ and V of `obs` are the burn module's of `p` (to 1e-4,
/// relative).
pub fn assert_forward_matches_burn(
    layout: &ParamOffsets,
    p: &[f32],
    obs: &[f32],
    mu: &[f32],
    v: &[f32],
) {
    let dev = Device::flex();
    let net = layout.network_from_flat(p, &dev);
    let b = obs.len() / OBS_DIM;
    let (want_mu, want_v) = net.forward(Tensor::from_data(
        TensorData::new(obs.to_vec(), [b, OBS_DIM]),
        &dev,
    ));
    let want_mu = want_mu.into_data().try_to_vec::<f32>().unwrap();
    let want_v = want_v.into_data().try_to_vec::<f32>().unwrap();
    for (x, y) in want_mu.iter().zip(mu).chain(want_v.iter().zip(v)) {
        assert!((x - y).abs() < 1e-4 * (1.0 + x.abs()), "{x} vs {y}");
    }
}

/// The gradients of one PPO batch on `obs` from `fused` and from burn's autodiff, after
/// checking that they agree on the loss sums. Actions, advantages and returns come from a fixed
/// seed; the old log-probabilities sit around μ `mu` of the fused forward pass so that the
/// ratios straddle the clip range.
pub fn gradients_against_burn(
    fused: &mut dyn ShardGrad,
    layout: &Arc<ParamOffsets>,
    p: &[f32],
    obs: &[f32],
    mu: &[f32],
) -> (Vec<f32>, Vec<f32>) {
    let b = obs.len() / OBS_DIM;
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let mut v =
        |n: usize, r: f32| -> Vec<f32> { (0..n).map(|_| rng.random_range(-r..r)).collect() };
    let (act, shift, adv, ret) = (v(b * A, 1.5), v(b, 0.4), v(b, 2.0), v(b, 1.0));
    let old = shifted_old_log_probs(&act, mu, &p[layout.log_std()], &shift);
    let shard = whole_batch(obs, &act, &old, &adv, &ret);
    let c = LossCoefs::of(&PpoConfig::default());
    let mut grad = vec![0.0; layout.n_params()];
    let sf = fused.loss_grad(p, &shard, c, &mut grad);
    let mut burn = vec![0.0; layout.n_params()];
    let sb = BurnGrad::new(layout.clone(), &Device::flex()).loss_grad(p, &shard, c, &mut burn);
    assert_stats_agree(&sf, &sb, b);
    (grad, burn)
}

/// Per tensor of `layout`: its name, the largest |fused − burn| and the largest |burn| (its
/// scale).
pub fn tensor_errors<'a>(
    layout: &'a ParamOffsets,
    fused: &[f32],
    burn: &[f32],
) -> Vec<(&'a str, f32, f32)> {
    layout
        .tensors()
        .map(|(name, r)| {
            let worst = fused[r.clone()]
                .iter()
                .zip(&burn[r.clone()])
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max);
            let scale = burn[r].iter().map(|g| g.abs()).fold(0.0f32, f32::max);
            (name, worst, scale)
        })
        .collect()
}
