//! SARL's forward pass and PPO backward pass written out by hand over the flat parameters of
//! [`ParamOffsets`] (docs/reference-mode.md §11.3): the same network and loss as [`Sarl`](crate::rl::networks::sarl::module::Sarl) with
//! [`ppo_losses_of`](crate::rl::loss::autodiff::ppo_losses_of), which is the oracle of its gradient test, in
//! few large products (every per-slot layer one `[B·24, ·]` gemm) and no allocation once the
//! workspace is sized.
//!
//! Backward through the attention, per sample (α = softmax(score), N = Σ g_k Z_k,
//! T = max(1, Σ g_k), m = N/T, P = −1e9):
//! ```text
//! crowd = Σ α_k Z_k        → ∂α_k = ∂crowd·Z_k,  ∂Z_k += α_k ∂crowd
//! α = softmax(score)       → ∂score_k = α_k (∂α_k − Σ_j α_j ∂α_j)
//! score_k = m·WZ_k + (1 − g_k)P → ∂m = Σ ∂score_k WZ_k,  ∂WZ_k = ∂score_k m,  ∂g_k += −P ∂score_k
//! m = N/T                  → ∂Z_k += g_k ∂m/T,  ∂g_k += Z_k·∂m/T − [Σg > 1] (m·∂m)/T
//! ```

use crate::obs::OBS_DIM;
use crate::obs::layout::{EGO_DIM, MAX_SLOTS as K, SCALAR_DIM, SCALARS, SLOT_DIM, SLOTS};
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::fused_grad::FusedGrad;
use crate::rl::loss::shard::Shard;
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::fused_layers::fusion_heads::{FusionHeads, FusionHeadsBuffers};
use crate::rl::networks::fused_layers::linear::{Lin, bias, bias_relu, dot, relu_backward};
use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::networks::sarl::module::{
    EMBED as E, FEATURES as F, FUSION_HIDDEN as FH, GATE_HIDDEN as GH, GATE_PENALTY,
    SCALAR_EMBED as SE, UNMASKED_SLOTS,
};
use crate::rl::networks::sb3_layers::EXTRACTOR;
use crate::rl::ops::kernels::multiversion;

/// Width of `[e, S_k]`, the pairwise encoder's input.
const PAIR_IN: usize = EGO_DIM + SLOT_DIM;
/// Width of the fusion's input `[relu(ego), crowd, relu(scalars)]`.
const FIN: usize = 2 * E + SE;

/// Where SARL's layers are in the flat vector.
#[derive(Clone, Debug)]
pub struct SarlParams {
    gate1: Lin,
    gate2: Lin,
    pair1: Lin,
    pair2: Lin,
    w_a: Lin,
    ego: Lin,
    scalar: Lin,
    heads: FusionHeads<1>,
}

impl SarlParams {
    /// The offsets of SARL's layout.
    ///
    /// # Panics
    /// `layout` is not SARL's (a bug in the caller).
    pub fn of(layout: &ParamOffsets) -> Self {
        assert_eq!(
            layout.architecture(),
            Architecture::Sarl,
            "not the SARL layout"
        );
        let l = |name: &str, i, o| Lin::of(layout, &format!("{EXTRACTOR}{name}"), i, o);
        Self {
            gate1: l("gate_net.0", SLOT_DIM, GH),
            gate2: l("gate_net.2", GH, 1),
            pair1: l("pairwise_encoder.0", PAIR_IN, E),
            pair2: l("pairwise_encoder.2", E, E),
            w_a: l("W_a", E, E),
            ego: l("ego_encoder.0", EGO_DIM, E),
            scalar: l("scalar_encoder.0", SCALAR_DIM, SE),
            heads: FusionHeads::of(layout, FIN, FH, F, F),
        }
    }
}

/// Activations and gradients of up to `cap` samples.
#[derive(Clone, Debug, Default)]
pub struct SarlWorkspace {
    cap: usize,
    s_in: Vec<f32>,
    p_in: Vec<f32>,
    hg: Vec<f32>,
    graw: Vec<f32>,
    g: Vec<f32>,
    hp: Vec<f32>,
    z: Vec<f32>,
    wz: Vec<f32>,
    total: Vec<f32>,
    m: Vec<f32>,
    alpha: Vec<f32>,
    fin: Vec<f32>,
    /// The fusion's and the heads': μ and V of the last forward pass are `heads.mu`, `heads.v`.
    pub heads: FusionHeadsBuffers<1>,
    dfin: Vec<f32>,
    dwz: Vec<f32>,
    dz: Vec<f32>,
    dg: Vec<f32>,
    dhp: Vec<f32>,
    da: Vec<f32>,
    dhg: Vec<f32>,
}

impl SarlWorkspace {
    fn reserve(&mut self, n: usize) {
        if n <= self.cap {
            return;
        }
        self.cap = n;
        let nk = n * K;
        for (buf, len) in [
            (&mut self.s_in, nk * SLOT_DIM),
            (&mut self.p_in, nk * PAIR_IN),
            (&mut self.hg, nk * GH),
            (&mut self.graw, nk),
            (&mut self.g, nk),
            (&mut self.hp, nk * E),
            (&mut self.z, nk * E),
            (&mut self.wz, nk * E),
            (&mut self.total, n),
            (&mut self.m, n * E),
            (&mut self.alpha, nk),
            (&mut self.fin, n * FIN),
            (&mut self.dfin, n * FIN),
            (&mut self.dwz, nk * E),
            (&mut self.dz, nk * E),
            (&mut self.dg, nk),
            (&mut self.dhp, nk * E),
            (&mut self.da, nk),
            (&mut self.dhg, nk * GH),
        ] {
            buf.resize(len, 0.0);
        }
    }
}

/// μ `[B, 5]` and V `[B]` of normalised observations `obs` `[B, 115]` (into `ws.heads.mu`,
/// `ws.heads.v`).
pub fn forward(l: &SarlParams, p: &[f32], obs: &[f32], ws: &mut SarlWorkspace) {
    let n = obs.len() / OBS_DIM;
    let nk = n * K;
    ws.reserve(n);
    for bi in 0..n {
        let o = &obs[bi * OBS_DIM..(bi + 1) * OBS_DIM];
        for k in 0..K {
            let s = &o[SLOTS + k * SLOT_DIM..SLOTS + (k + 1) * SLOT_DIM];
            let r = bi * K + k;
            ws.s_in[r * SLOT_DIM..(r + 1) * SLOT_DIM].copy_from_slice(s);
            let pin = &mut ws.p_in[r * PAIR_IN..(r + 1) * PAIR_IN];
            pin[..EGO_DIM].copy_from_slice(&o[..EGO_DIM]);
            pin[EGO_DIM..].copy_from_slice(s);
        }
    }
    // gates g_k = σ(gate_net(S_k))·hard_mask_k   [B·24]
    l.gate1.product(p, &ws.s_in, nk, SLOT_DIM, &mut ws.hg, GH);
    bias_relu(&mut ws.hg[..nk * GH], GH, bias(p, l.gate1));
    l.gate2.affine(p, &ws.hg, nk, GH, &mut ws.graw, 1);
    for r in 0..nk {
        // the logistic as torch computes it (docs/reference-mode.md §11.3: one ulp of a gate is 1e3 logits)
        let s = 1.0 / (1.0 + (-ws.graw[r]).exp());
        ws.graw[r] = s;
        ws.g[r] = if r % K < UNMASKED_SLOTS { s } else { 0.0 };
    }
    // Z_k = pairwise_encoder([e, S_k])   [B·24, 64]
    l.pair1.product(p, &ws.p_in, nk, PAIR_IN, &mut ws.hp, E);
    bias_relu(&mut ws.hp[..nk * E], E, bias(p, l.pair1));
    l.pair2.affine(p, &ws.hp, nk, E, &mut ws.z, E);
    // m = Σ g_k Z_k / max(1, Σ g_k); score_k = m·W_a Z_k + (1 − g_k)·(−1e9);
    // α = softmax(score); crowd = Σ α_k Z_k
    gated_mean_all(n, &ws.g, &ws.z, &mut ws.total, &mut ws.m);
    l.w_a.product(p, &ws.z, nk, E, &mut ws.wz, E);
    attend_all(n, &ws.g, &ws.z, &ws.wz, &ws.m, &mut ws.alpha, &mut ws.fin);
    // fusion of [relu(ego_encoder(e)), crowd, relu(scalar_encoder(c))]
    l.ego.product(p, obs, n, OBS_DIM, &mut ws.fin, FIN);
    bias_relu(&mut ws.fin, FIN, bias(p, l.ego));
    l.scalar
        .product(p, &obs[SCALARS..], n, OBS_DIM, &mut ws.fin[2 * E..], FIN);
    bias_relu(&mut ws.fin[2 * E..], FIN, bias(p, l.scalar));
    // fusion.0 → fusion.2, then tanh(policy_net.0) → action_net, tanh(value_net.0) → value_net
    l.heads.forward(p, &ws.fin, n, &mut ws.heads);
}

multiversion! {
    /// Per sample: `T = max(1, Σ_k g_k)` into `total` `[B]`, `m = Σ_k g_k Z_k / T` into `m`
    /// `[B, 64]` (SARL's gated mean, [`crate::rl::networks::sarl::module::gated_mean`]).
    fn gated_mean_all(n: usize, g: &[f32], z: &[f32], total: &mut [f32], m: &mut [f32]) {
        for bi in 0..n {
            let g = &g[bi * K..(bi + 1) * K];
            let t = g.iter().sum::<f32>().max(1.0);
            total[bi] = t;
            let m = &mut m[bi * E..(bi + 1) * E];
            m.fill(0.0);
            for (k, gk) in g.iter().enumerate() {
                let z = &z[(bi * K + k) * E..(bi * K + k + 1) * E];
                m.iter_mut().zip(z).for_each(|(a, zz)| *a += gk * zz);
            }
            m.iter_mut().for_each(|a| *a /= t);
        }
    }
}

multiversion! {
    /// Per sample: the scores `m·WZ_k + (1 − g_k)·(−1e9)`, α = their softmax (into `alpha`
    /// `[B, 24]`) and `crowd = Σ_k α_k Z_k` into columns 64..128 of `fin` `[B, 160]`.
    fn attend_all(n: usize, g: &[f32], z: &[f32], wz: &[f32], m: &[f32], alpha: &mut [f32], fin: &mut [f32]) {
        for bi in 0..n {
            let m = &m[bi * E..(bi + 1) * E];
            let alpha = &mut alpha[bi * K..(bi + 1) * K];
            for (k, a) in alpha.iter_mut().enumerate() {
                let r = bi * K + k;
                *a = dot(m, &wz[r * E..(r + 1) * E]) + (1.0 - g[r]) * GATE_PENALTY;
            }
            let max = alpha.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            alpha.iter_mut().for_each(|a| *a = (*a - max).exp());
            let sum: f32 = alpha.iter().sum();
            alpha.iter_mut().for_each(|a| *a /= sum);
            let crowd = &mut fin[bi * FIN + E..bi * FIN + 2 * E];
            crowd.fill(0.0);
            for (k, a) in alpha.iter().enumerate() {
                let z = &z[(bi * K + k) * E..(bi * K + k + 1) * E];
                crowd.iter_mut().zip(z).for_each(|(c, zz)| *c += a * zz);
            }
        }
    }
}

multiversion! {
    /// Back through crowd, softmax, scores and the gated mean (module docs): `dz` `[B·24, 64]`
    /// gets ∂Z except the W_a path (added by its gemm), `dwz` ∂(W_a Z), `dg` ∂g.
    #[expect(clippy::too_many_arguments, reason = "the attention's saved activations")]
    fn attention_backward_all(
        n: usize,
        dfin: &[f32],
        alpha: &[f32],
        m: &[f32],
        z: &[f32],
        wz: &[f32],
        g: &[f32],
        total: &[f32],
        dz: &mut [f32],
        dwz: &mut [f32],
        dg: &mut [f32]
    ) {
        for bi in 0..n {
            let dcrowd = &dfin[bi * FIN + E..bi * FIN + 2 * E];
            let alpha = &alpha[bi * K..(bi + 1) * K];
            let m = &m[bi * E..(bi + 1) * E];
            let mut dalpha = [0.0f32; K];
            for k in 0..K {
                let r = bi * K + k;
                dalpha[k] = dot(dcrowd, &z[r * E..(r + 1) * E]);
                let dz = &mut dz[r * E..(r + 1) * E];
                dz.iter_mut().zip(dcrowd).for_each(|(d, c)| *d = alpha[k] * c);
            }
            let sdot: f32 = alpha.iter().zip(&dalpha).map(|(a, d)| a * d).sum();
            let mut dm = [0.0f32; E];
            for k in 0..K {
                let r = bi * K + k;
                let dscore = alpha[k] * (dalpha[k] - sdot);
                let wz = &wz[r * E..(r + 1) * E];
                dm.iter_mut().zip(wz).for_each(|(d, w)| *d += dscore * w);
                let dwz = &mut dwz[r * E..(r + 1) * E];
                dwz.iter_mut().zip(m).for_each(|(d, mm)| *d = dscore * mm);
                dg[r] = -GATE_PENALTY * dscore;
            }
            let t = total[bi];
            let g_sum: f32 = g[bi * K..(bi + 1) * K].iter().sum();
            let dt = if g_sum > 1.0 { -dot(m, &dm) / t } else { 0.0 };
            for k in 0..K {
                let r = bi * K + k;
                let gk = g[r];
                dg[r] += dot(&z[r * E..(r + 1) * E], &dm) / t + dt;
                let dz = &mut dz[r * E..(r + 1) * E];
                dz.iter_mut().zip(&dm).for_each(|(d, x)| *d += gk * x / t);
            }
        }
    }
}

/// The PPO loss of one shard and its gradient with respect to every SARL parameter (into
/// `grad`, the layout's length); see [`crate::rl::loss::head_grad`] for the loss.
pub fn loss_grad(
    l: &SarlParams,
    p: &[f32],
    s: &Shard<'_>,
    c: LossCoefs,
    ws: &mut SarlWorkspace,
    grad: &mut [f32],
) -> ShardStats {
    let n = s.returns.len();
    let nk = n * K;
    forward(l, p, s.obs, ws);
    let st = l
        .heads
        .loss_grad(p, &ws.fin, s, c, &mut ws.heads, &mut ws.dfin, grad);
    // the extractor's parts [relu(ego), crowd, relu(scalars)]
    relu_backward(&mut ws.dfin[..n * FIN], &ws.fin, FIN, E);
    l.ego
        .backward_weights(s.obs, n, OBS_DIM, &ws.dfin, FIN, grad);
    relu_backward(&mut ws.dfin[2 * E..n * FIN], &ws.fin[2 * E..], FIN, SE);
    l.scalar
        .backward_weights(&s.obs[SCALARS..], n, OBS_DIM, &ws.dfin[2 * E..], FIN, grad);
    // attention (module docs)
    attention_backward_all(
        n,
        &ws.dfin,
        &ws.alpha,
        &ws.m,
        &ws.z,
        &ws.wz,
        &ws.g,
        &ws.total,
        &mut ws.dz,
        &mut ws.dwz,
        &mut ws.dg,
    );
    l.w_a.backward_weights(&ws.z, nk, E, &ws.dwz, E, grad);
    l.w_a.backward_input(p, &ws.dwz, nk, E, &mut ws.dz, E, true);
    // pairwise encoder
    l.pair2.backward_weights(&ws.hp, nk, E, &ws.dz, E, grad);
    l.pair2
        .backward_input(p, &ws.dz, nk, E, &mut ws.dhp, E, false);
    relu_backward(&mut ws.dhp[..nk * E], &ws.hp, E, E);
    l.pair1
        .backward_weights(&ws.p_in, nk, PAIR_IN, &ws.dhp, E, grad);
    // gates: g = σ(a)·mask
    for r in 0..nk {
        let s = ws.graw[r];
        let mask = if r % K < UNMASKED_SLOTS { 1.0 } else { 0.0 };
        ws.da[r] = ws.dg[r] * mask * s * (1.0 - s);
    }
    l.gate2.backward_weights(&ws.hg, nk, GH, &ws.da, 1, grad);
    l.gate2
        .backward_input(p, &ws.da, nk, 1, &mut ws.dhg, GH, false);
    relu_backward(&mut ws.dhg[..nk * GH], &ws.hg, GH, GH);
    l.gate1
        .backward_weights(&ws.s_in, nk, SLOT_DIM, &ws.dhg, GH, grad);
    st
}

/// The fused SARL as a [`ShardGrad`](crate::rl::loss::shard::ShardGrad).
pub fn learner(layout: &ParamOffsets) -> FusedGrad<SarlParams, SarlWorkspace> {
    FusedGrad::new(SarlParams::of(layout), layout.n_params(), loss_grad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::grad_check::{
        assert_forward_matches_burn, gradients_against_burn, nudged_params_and_obs, tensor_errors,
    };

    const BATCH: usize = 37;

    #[test]
    fn forward_matches_the_burn_module() {
        let (layout, p, obs) = nudged_params_and_obs(Architecture::Sarl, 1, BATCH);
        let mut ws = SarlWorkspace::default();
        forward(&SarlParams::of(&layout), &p, &obs, &mut ws);
        assert_forward_matches_burn(&layout, &p, &obs, &ws.heads.mu, &ws.heads.v);
    }

    /// Gates far apart make α one-hot, so the gate layers get no gradient (docs/reference-mode.md §11.3 quirk);
    /// with `tie_gates` (gate_net.2's weight zero) all gates are equal, the penalty cancels and
    /// the gradient reaches them.
    fn gradient_equals_burn_autodiff(tie_gates: bool) -> Vec<String> {
        let (layout, mut p, obs) = nudged_params_and_obs(Architecture::Sarl, 2, BATCH);
        if tie_gates {
            let r = layout
                .range("features_extractor.gate_net.2.weight")
                .unwrap();
            p[r].fill(0.0);
        }
        let mut ws = SarlWorkspace::default();
        forward(&SarlParams::of(&layout), &p, &obs, &mut ws);
        let (fused, burn) =
            gradients_against_burn(&mut learner(&layout), &layout, &p, &obs, &ws.heads.mu);
        let mut zero = Vec::new();
        for (name, worst, scale) in tensor_errors(&layout, &fused, &burn) {
            // NOTE: with tied gates ∂/∂(gate bias) = 1e9·Σ_k ∂score_k·σ' where Σ_k ∂score_k = 0
            // exactly: what is left is f32 rounding times 1e9, different in every implementation.
            if tie_gates && name == "features_extractor.gate_net.2.bias" {
                continue;
            }
            assert!(
                worst <= 2e-3 * scale + 1e-7,
                "{name}: {worst} vs scale {scale}"
            );
            if scale == 0.0 {
                zero.push(name.to_string());
            }
        }
        zero
    }

    #[test]
    fn gradient_equals_burn_autodiff_with_one_hot_attention() {
        let zero = gradient_equals_burn_autodiff(false);
        // a one-hot α passes nothing back through the scores: W_a and the gates get nothing
        assert!(
            zero.iter()
                .all(|n| n.contains("gate_net") || n.contains("W_a")),
            "{zero:?}"
        );
        assert!(zero.len() <= 5, "{zero:?}");
    }

    #[test]
    fn gradient_equals_burn_autodiff_through_tied_gates() {
        let zero = gradient_equals_burn_autodiff(true);
        // gate_net.0 sits behind gate_net.2's zero weight
        assert!(zero.iter().all(|n| n.contains("gate_net.0")), "{zero:?}");
    }
}
