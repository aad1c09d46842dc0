//! DS-RNN's forward pass and PPO backward pass written out by hand over the flat parameters of
//! [`ParamOffsets`] (docs/reference-mode.md §11.4): the same network and loss as [`DsRnn`](crate::rl::networks::ds_rnn::module::DsRnn)
//! with [`ppo_losses_of`](crate::rl::loss::autodiff::ppo_losses_of), its gradient test's oracle; every per-slot
//! layer is one `[B·24, ·]` gemm.
//!
//! Backward through one head h of the attention (w = softmax over the active slots of
//! s_k = q_h·K_{k,h}/4, all 0 when none is active; att_h = Σ_k w_k V_{k,h}):
//! ```text
//! ∂w_k = ∂att_h·V_{k,h},   ∂V_{k,h} = w_k ∂att_h
//! ∂s_k = w_k (∂w_k − Σ_j w_j ∂w_j)
//! ∂q_h = Σ_k ∂s_k K_{k,h} / 4,   ∂K_{k,h} = ∂s_k q_h / 4
//! ```

use crate::obs::OBS_DIM;
use crate::obs::layout::{EGO_DIM, GOAL_DIR, MAX_SLOTS as K, SCALAR_DIM, SCALARS, SLOT_DIM, SLOTS};
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::fused_grad::FusedGrad;
use crate::rl::loss::shard::Shard;
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::ds_rnn::module::{
    ACTIVE_RADIUS, EMBED as E, FEATURES as F, HEAD_DIM, HEAD_HIDDEN as H, HEADS,
};
use crate::rl::networks::fused_layers::fusion_heads::{FusionHeads, FusionHeadsBuffers};
use crate::rl::networks::fused_layers::linear::{Lin, bias, bias_relu, dot, relu_backward};
use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::networks::sb3_layers::EXTRACTOR;
use crate::rl::ops::kernels::multiversion;

/// Width of the ego encoder's input `[e, c]`.
const EGO_IN: usize = EGO_DIM + SCALAR_DIM;
/// Width of the neighbour encoder's input `[S_k, e[4:6]]`.
const NB_IN: usize = SLOT_DIM + 2;
/// Width of the fusion's input `[ego_emb, ctx]`.
const FIN: usize = 2 * E;

/// Where DS-RNN's layers are in the flat vector.
#[derive(Clone, Debug)]
pub struct DsRnnParams {
    ego1: Lin,
    ego2: Lin,
    nb1: Lin,
    nb2: Lin,
    query: Lin,
    key: Lin,
    value_proj: Lin,
    out: Lin,
    heads: FusionHeads<2>,
}

impl DsRnnParams {
    /// The offsets of DS-RNN's layout.
    ///
    /// # Panics
    /// `layout` is not DS-RNN's (a bug in the caller).
    pub fn of(layout: &ParamOffsets) -> Self {
        assert_eq!(
            layout.architecture(),
            Architecture::DsRnn,
            "not the DS-RNN layout"
        );
        let l = |name: &str, i, o| Lin::of(layout, &format!("{EXTRACTOR}{name}"), i, o);
        Self {
            ego1: l("ego_encoder.0", EGO_IN, E),
            ego2: l("ego_encoder.2", E, E),
            nb1: l("neighbor_encoder.0", NB_IN, E),
            nb2: l("neighbor_encoder.2", E, E),
            query: l("attention_query", E, E),
            key: l("attention_key", E, E),
            value_proj: l("attention_value", E, E),
            out: l("attention_out", E, E),
            heads: FusionHeads::of(layout, FIN, F, F, H),
        }
    }
}

/// Activations and gradients of up to `cap` samples.
#[derive(Clone, Debug, Default)]
pub struct DsRnnWorkspace {
    cap: usize,
    ego_in: Vec<f32>,
    nb_in: Vec<f32>,
    active: Vec<bool>,
    h1: Vec<f32>,
    fin: Vec<f32>,
    n1: Vec<f32>,
    nk: Vec<f32>,
    q: Vec<f32>,
    kk: Vec<f32>,
    vv: Vec<f32>,
    w: Vec<f32>,
    att: Vec<f32>,
    /// The fusion's and the heads': μ and V of the last forward pass are `heads.mu`, `heads.v`.
    pub heads: FusionHeadsBuffers<2>,
    dfin: Vec<f32>,
    datt: Vec<f32>,
    dq: Vec<f32>,
    dk: Vec<f32>,
    dvv: Vec<f32>,
    dnk: Vec<f32>,
    dn1: Vec<f32>,
    dh1: Vec<f32>,
}

impl DsRnnWorkspace {
    fn reserve(&mut self, n: usize) {
        if n <= self.cap {
            return;
        }
        self.cap = n;
        let nk = n * K;
        self.active.resize(nk, false);
        for (buf, len) in [
            (&mut self.ego_in, n * EGO_IN),
            (&mut self.nb_in, nk * NB_IN),
            (&mut self.h1, n * E),
            (&mut self.fin, n * FIN),
            (&mut self.n1, nk * E),
            (&mut self.nk, nk * E),
            (&mut self.q, n * E),
            (&mut self.kk, nk * E),
            (&mut self.vv, nk * E),
            (&mut self.w, n * HEADS * K),
            (&mut self.att, n * E),
            (&mut self.dfin, n * FIN),
            (&mut self.datt, n * E),
            (&mut self.dq, n * E),
            (&mut self.dk, nk * E),
            (&mut self.dvv, nk * E),
            (&mut self.dnk, nk * E),
            (&mut self.dn1, nk * E),
            (&mut self.dh1, n * E),
        ] {
            buf.resize(len, 0.0);
        }
    }
}

multiversion! {
    /// Per sample and head: w = softmax over the active slots of `q_h·K_{k,h}/4` (all 0 when
    /// no slot is active) into `w` `[B, 4, 24]`, and `att_h = Σ_k w_k V_{k,h}` into `att`.
    fn attend_all(n: usize, q: &[f32], kk: &[f32], vv: &[f32], active: &[bool], w: &mut [f32], att: &mut [f32]) {
        let scale = 1.0 / (HEAD_DIM as f32).sqrt();
        for bi in 0..n {
            let act = &active[bi * K..(bi + 1) * K];
            let any = act.iter().any(|a| *a);
            for h in 0..HEADS {
                let qh = &q[bi * E + h * HEAD_DIM..bi * E + (h + 1) * HEAD_DIM];
                let wh = &mut w[(bi * HEADS + h) * K..(bi * HEADS + h + 1) * K];
                let ah = &mut att[bi * E + h * HEAD_DIM..bi * E + (h + 1) * HEAD_DIM];
                ah.fill(0.0);
                if !any {
                    wh.fill(0.0);
                    continue;
                }
                let mut max = f32::NEG_INFINITY;
                for k in 0..K {
                    let r = bi * K + k;
                    wh[k] = if act[k] {
                        dot(qh, &kk[r * E + h * HEAD_DIM..r * E + (h + 1) * HEAD_DIM]) * scale
                    } else {
                        f32::NEG_INFINITY
                    };
                    max = max.max(wh[k]);
                }
                let mut sum = 0.0;
                for x in wh.iter_mut() {
                    *x = (*x - max).exp();
                    sum += *x;
                }
                for (k, x) in wh.iter_mut().enumerate() {
                    *x /= sum;
                    let r = bi * K + k;
                    let vh = &vv[r * E + h * HEAD_DIM..r * E + (h + 1) * HEAD_DIM];
                    ah.iter_mut().zip(vh).for_each(|(a, v)| *a += *x * v);
                }
            }
        }
    }
}

multiversion! {
    /// Back through the attention (module docs): ∂q into `dq` `[B, 64]`, ∂K into `dk` and ∂V
    /// into `dvv` `[B·24, 64]`, from ∂att `[B, 64]`.
    #[expect(clippy::too_many_arguments, reason = "the attention's saved activations")]
    fn attention_backward_all(
        n: usize,
        datt: &[f32],
        q: &[f32],
        kk: &[f32],
        vv: &[f32],
        w: &[f32],
        dq: &mut [f32],
        dk: &mut [f32],
        dvv: &mut [f32]
    ) {
        let scale = 1.0 / (HEAD_DIM as f32).sqrt();
        for bi in 0..n {
            for h in 0..HEADS {
                let cols = h * HEAD_DIM..(h + 1) * HEAD_DIM;
                let da = &datt[bi * E + cols.start..bi * E + cols.end];
                let qh = &q[bi * E + cols.start..bi * E + cols.end];
                let wh = &w[(bi * HEADS + h) * K..(bi * HEADS + h + 1) * K];
                let mut dw = [0.0f32; K];
                for k in 0..K {
                    let r = bi * K + k;
                    dw[k] = dot(da, &vv[r * E + cols.start..r * E + cols.end]);
                    let dvh = &mut dvv[r * E + cols.start..r * E + cols.end];
                    dvh.iter_mut().zip(da).for_each(|(d, x)| *d = wh[k] * x);
                }
                let sdot: f32 = wh.iter().zip(&dw).map(|(a, b)| a * b).sum();
                let dqh = &mut dq[bi * E + cols.start..bi * E + cols.end];
                dqh.fill(0.0);
                for k in 0..K {
                    let r = bi * K + k;
                    let ds = wh[k] * (dw[k] - sdot) * scale;
                    let kh = &kk[r * E + cols.start..r * E + cols.end];
                    dqh.iter_mut().zip(kh).for_each(|(d, x)| *d += ds * x);
                    let dkh = &mut dk[r * E + cols.start..r * E + cols.end];
                    dkh.iter_mut().zip(qh).for_each(|(d, x)| *d = ds * x);
                }
            }
        }
    }
}

/// μ `[B, 5]` and V `[B]` of normalised observations `obs` `[B, 115]` (into `ws.heads.mu`,
/// `ws.heads.v`).
pub fn forward(l: &DsRnnParams, p: &[f32], obs: &[f32], ws: &mut DsRnnWorkspace) {
    let n = obs.len() / OBS_DIM;
    let nk = n * K;
    ws.reserve(n);
    for bi in 0..n {
        let o = &obs[bi * OBS_DIM..(bi + 1) * OBS_DIM];
        let ein = &mut ws.ego_in[bi * EGO_IN..(bi + 1) * EGO_IN];
        ein[..EGO_DIM].copy_from_slice(&o[..EGO_DIM]);
        ein[EGO_DIM..].copy_from_slice(&o[SCALARS..SCALARS + SCALAR_DIM]);
        for k in 0..K {
            let s = &o[SLOTS + k * SLOT_DIM..SLOTS + (k + 1) * SLOT_DIM];
            let r = bi * K + k;
            let nb = &mut ws.nb_in[r * NB_IN..(r + 1) * NB_IN];
            nb[..SLOT_DIM].copy_from_slice(s);
            nb[SLOT_DIM..].copy_from_slice(&o[GOAL_DIR..GOAL_DIR + 2]);
            // REFERENCE: active_k = ‖S_k[0:2]‖ < 4 on the normalised observation (docs/reference-mode.md §11.4)
            ws.active[r] = (s[0] * s[0] + s[1] * s[1]).sqrt() < ACTIVE_RADIUS;
        }
    }
    // ego_emb = relu(ego_encoder.2(relu(ego_encoder.0([e, c]))))   [B, 64] → fin[:, 0..64]
    l.ego1.product(p, &ws.ego_in, n, EGO_IN, &mut ws.h1, E);
    bias_relu(&mut ws.h1[..n * E], E, bias(p, l.ego1));
    l.ego2.product(p, &ws.h1, n, E, &mut ws.fin, FIN);
    bias_relu(&mut ws.fin[..n * FIN], FIN, bias(p, l.ego2));
    // n_k = relu(neighbor_encoder.2(relu(neighbor_encoder.0([S_k, e[4:6]]))))   [B·24, 64]
    l.nb1.product(p, &ws.nb_in, nk, NB_IN, &mut ws.n1, E);
    bias_relu(&mut ws.n1[..nk * E], E, bias(p, l.nb1));
    l.nb2.product(p, &ws.n1, nk, E, &mut ws.nk, E);
    bias_relu(&mut ws.nk[..nk * E], E, bias(p, l.nb2));
    // Q, K, V and the 4-head attention; ctx → fin[:, 64..128]
    l.query.affine(p, &ws.fin, n, FIN, &mut ws.q, E);
    l.key.affine(p, &ws.nk, nk, E, &mut ws.kk, E);
    l.value_proj.affine(p, &ws.nk, nk, E, &mut ws.vv, E);
    attend_all(n, &ws.q, &ws.kk, &ws.vv, &ws.active, &mut ws.w, &mut ws.att);
    l.out.affine(p, &ws.att, n, E, &mut ws.fin[E..], FIN);
    // fusion and heads
    l.heads.forward(p, &ws.fin, n, &mut ws.heads);
}

/// The PPO loss of one shard and its gradient with respect to every DS-RNN parameter (into
/// `grad`, the layout's length); see [`crate::rl::loss::head_grad`] for the loss.
pub fn loss_grad(
    l: &DsRnnParams,
    p: &[f32],
    s: &Shard<'_>,
    c: LossCoefs,
    ws: &mut DsRnnWorkspace,
    grad: &mut [f32],
) -> ShardStats {
    let n = s.returns.len();
    let nk = n * K;
    forward(l, p, s.obs, ws);
    let st = l
        .heads
        .loss_grad(p, &ws.fin, s, c, &mut ws.heads, &mut ws.dfin, grad);
    // attention: ctx = out(att)
    l.out
        .backward_weights(&ws.att, n, E, &ws.dfin[E..], FIN, grad);
    l.out
        .backward_input(p, &ws.dfin[E..], n, FIN, &mut ws.datt, E, false);
    attention_backward_all(
        n,
        &ws.datt,
        &ws.q,
        &ws.kk,
        &ws.vv,
        &ws.w,
        &mut ws.dq,
        &mut ws.dk,
        &mut ws.dvv,
    );
    l.key.backward_weights(&ws.nk, nk, E, &ws.dk, E, grad);
    l.value_proj
        .backward_weights(&ws.nk, nk, E, &ws.dvv, E, grad);
    l.key
        .backward_input(p, &ws.dk, nk, E, &mut ws.dnk, E, false);
    l.value_proj
        .backward_input(p, &ws.dvv, nk, E, &mut ws.dnk, E, true);
    // neighbour encoder
    relu_backward(&mut ws.dnk[..nk * E], &ws.nk, E, E);
    l.nb2.backward_weights(&ws.n1, nk, E, &ws.dnk, E, grad);
    l.nb2
        .backward_input(p, &ws.dnk, nk, E, &mut ws.dn1, E, false);
    relu_backward(&mut ws.dn1[..nk * E], &ws.n1, E, E);
    l.nb1
        .backward_weights(&ws.nb_in, nk, NB_IN, &ws.dn1, E, grad);
    // ego encoder: ∂ego_emb = ∂fin[:, 0..64] + ∂q·W_q
    l.query.backward_weights(&ws.fin, n, FIN, &ws.dq, E, grad);
    l.query
        .backward_input(p, &ws.dq, n, E, &mut ws.dfin, FIN, true);
    relu_backward(&mut ws.dfin[..n * FIN], &ws.fin, FIN, E);
    l.ego2.backward_weights(&ws.h1, n, E, &ws.dfin, FIN, grad);
    l.ego2
        .backward_input(p, &ws.dfin, n, FIN, &mut ws.dh1, E, false);
    relu_backward(&mut ws.dh1[..n * E], &ws.h1, E, E);
    l.ego1
        .backward_weights(&ws.ego_in, n, EGO_IN, &ws.dh1, E, grad);
    st
}

/// The fused DS-RNN as a [`ShardGrad`](crate::rl::loss::shard::ShardGrad).
pub fn learner(layout: &ParamOffsets) -> FusedGrad<DsRnnParams, DsRnnWorkspace> {
    FusedGrad::new(DsRnnParams::of(layout), layout.n_params(), loss_grad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::grad_check::{
        assert_forward_matches_burn, gradients_against_burn, nudged_params_and_obs, tensor_errors,
    };
    use std::sync::Arc;

    /// A batch where slot positions reach past the active radius, so the mask bites; sample 0
    /// has no active slot at all.
    fn setup(seed: u64) -> (Arc<ParamOffsets>, Vec<f32>, Vec<f32>) {
        let b = 29;
        let (layout, p, mut obs) = nudged_params_and_obs(Architecture::DsRnn, seed, b);
        for bi in 0..b {
            for k in 0..K {
                let at = bi * OBS_DIM + SLOTS + k * SLOT_DIM;
                let r = if bi == 0 { 5.0 } else { 4.5 };
                obs[at] *= r;
            }
        }
        (layout, p, obs)
    }

    #[test]
    fn forward_matches_the_burn_module() {
        let (layout, p, obs) = setup(1);
        let b = obs.len() / OBS_DIM;
        let mut ws = DsRnnWorkspace::default();
        forward(&DsRnnParams::of(&layout), &p, &obs, &mut ws);
        let active = ws.active[..b * K].iter().filter(|a| **a).count();
        assert!(active > b && active < b * K - b, "{active} active slots");
        assert_forward_matches_burn(&layout, &p, &obs, &ws.heads.mu, &ws.heads.v);
    }

    #[test]
    fn gradient_equals_burn_autodiff() {
        let (layout, p, obs) = setup(2);
        let mut ws = DsRnnWorkspace::default();
        forward(&DsRnnParams::of(&layout), &p, &obs, &mut ws);
        let (fused, burn) =
            gradients_against_burn(&mut learner(&layout), &layout, &p, &obs, &ws.heads.mu);
        for (name, worst, scale) in tensor_errors(&layout, &fused, &burn) {
            if name == "features_extractor.attention_key.bias" {
                // docs/reference-mode.md §11.4: its gradient is exactly zero (Σ_k ∂s_k = 0); only rounding is left
                assert!(worst < 1e-6 && scale < 1e-6, "{name}: {worst}, {scale}");
                continue;
            }
            assert!(scale > 0.0, "{name}: no gradient");
            assert!(worst <= 2e-3 * scale, "{name}: {worst} vs scale {scale}");
        }
    }
}
