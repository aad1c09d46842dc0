//! Test helpers of the learners' gradient checks: one PPO batch whose ratios straddle the
//! clip range, and the loss sums two learners of the same loss must agree on.

use super::data_parallel::{Shard, ShardStats};
use super::gaussian;
use super::policy::ACTION_DIM as A;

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
