//! The PPO loss's coefficients and the per-shard sums of its terms: what every learner
//! (fused, autodiff, recurrent) takes in and gives back.

/// The loss coefficients of docs/reference-mode.md §10.2.
#[derive(Clone, Copy, Debug)]
pub struct LossCoefs {
    /// ε of the clipped ratio.
    pub clip_range: f32,
    /// Value-loss coefficient.
    pub vf_coef: f32,
    /// Entropy coefficient.
    pub ent_coef: f32,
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

impl ShardStats {
    /// The sums of two shards (diagnostics add up in shard order).
    pub fn plus(&self, o: &Self) -> Self {
        Self {
            policy_loss: self.policy_loss + o.policy_loss,
            value_loss: self.value_loss + o.value_loss,
            approx_kl: self.approx_kl + o.approx_kl,
            clipped: self.clipped + o.clipped,
        }
    }
}
