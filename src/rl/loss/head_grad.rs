//! The PPO loss at the network's outputs, shared by the fused learners and the LSTM's: given
//! μ `[b, A]`, V `[b]` and log σ `[A]`, the rows' sums and the gradients ∂/∂μ, ∂/∂V, ∂/∂log σ
//! of their share of
//! `−E[min(r·Â, clip(r, 1 ± ε)·Â)] + c_v·E[(R̂ − V)²] − c_H·H` [PPO-4…PPO-9].

use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::ops::gaussian::HALF_LN_2PI;

/// The PPO targets of a batch, row for row.
#[derive(Clone, Copy, Debug)]
pub struct Targets<'a> {
    /// Raw sampled actions `[b, A]`.
    pub actions: &'a [f32],
    /// log π_old `[b]`.
    pub old_log_probs: &'a [f32],
    /// Advantages, already normalised over the whole minibatch `[b]`.
    pub advantages: &'a [f32],
    /// Returns `[b]`.
    pub returns: &'a [f32],
    /// 1 / (samples the minibatch's means run over): these rows' terms are their share.
    pub weight: f32,
    /// Whether these rows carry the (sample-independent) entropy bonus.
    pub entropy: bool,
}

/// Writes ∂loss/∂μ to `dmu` `[b, A]` and ∂loss/∂V to `dv` `[b]` (`b = v.len()`), returns the
/// sums and ∂loss/∂log σ.
pub fn head_loss_grad(
    mu: &[f32],
    v: &[f32],
    log_std: &[f32],
    s: &Targets<'_>,
    c: LossCoefs,
    dmu: &mut [f32],
    dv: &mut [f32],
) -> (ShardStats, Vec<f32>) {
    let (b, na) = (v.len(), log_std.len());
    let inv_var: Vec<f32> = log_std.iter().map(|l| (-2.0 * l).exp()).collect();
    let ls_sum: f32 = log_std.iter().sum();
    let mut d_log_std = vec![0.0f32; na];
    let mut st = ShardStats::default();
    let (lo, hi) = (1.0 - c.clip_range, 1.0 + c.clip_range);
    let mut diff = vec![0.0f32; na];
    for i in 0..b {
        let (mu, a) = (&mu[i * na..(i + 1) * na], &s.actions[i * na..(i + 1) * na]);
        for k in 0..na {
            diff[k] = a[k] - mu[k];
        }
        // [PPO-9] log π(a) of the stored raw action
        let quad: f32 = (0..na).map(|k| diff[k] * diff[k] * inv_var[k]).sum();
        let lp = -0.5 * quad - ls_sum - (HALF_LN_2PI * na as f64) as f32;
        let log_ratio = lp - s.old_log_probs[i];
        let r = log_ratio.exp();
        let adv = s.advantages[i];
        // [PPO-5] the min picks r·Â where it is the smaller term, and inside the clip range
        // both terms are r·Â; elsewhere the clipped term has no gradient.
        let (pg1, pg2) = (adv * r, adv * r.clamp(lo, hi));
        st.policy_loss -= f64::from(pg1.min(pg2));
        let g_r = if pg1 <= pg2 || (lo..=hi).contains(&r) {
            adv
        } else {
            0.0
        };
        let d_lp = -s.weight * g_r * r;
        for k in 0..na {
            let z = diff[k] * inv_var[k];
            dmu[i * na + k] = d_lp * z;
            d_log_std[k] += d_lp * (diff[k] * z - 1.0);
        }
        // [PPO-6] unclipped value loss
        let err = v[i] - s.returns[i];
        st.value_loss += f64::from(err * err);
        dv[i] = c.vf_coef * s.weight * 2.0 * err;
        let l = f64::from(log_ratio);
        st.approx_kl += (l.exp() - 1.0) - l;
        st.clipped += usize::from((l.exp() - 1.0).abs() > f64::from(c.clip_range));
    }
    if s.entropy {
        // [PPO-7] H = Σ (½ + ½ ln 2π + log σ): ∂(−c_H·H)/∂ log σ = −c_H
        d_log_std.iter_mut().for_each(|d| *d -= c.ent_coef);
    }
    (st, d_log_std)
}
