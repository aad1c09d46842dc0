//! DS-RNN's forward pass and PPO backward pass written out by hand over the flat parameters of
//! [`ParamLayout`] (SPEC §11.4): the same network and loss as [`DsRnn`](super::ds_rnn::DsRnn)
//! with [`ppo_losses_of`](super::ppo::ppo_losses_of), its gradient test's oracle; every per-slot
//! layer is one `[B·24, ·]` gemm.
//!
//! Backward through one head h of the attention (w = softmax over the active slots of
//! s_k = q_h·K_{k,h}/4, all 0 when none is active; att_h = Σ_k w_k V_{k,h}):
//! ```text
//! ∂w_k = ∂att_h·V_{k,h},   ∂V_{k,h} = w_k ∂att_h
//! ∂s_k = w_k (∂w_k − Σ_j w_j ∂w_j)
//! ∂q_h = Σ_k ∂s_k K_{k,h} / 4,   ∂K_{k,h} = ∂s_k q_h / 4
//! ```

use super::data_parallel::{LossCoefs, Shard, ShardGrad, ShardStats};
use super::ds_rnn::{ACTIVE_RADIUS, EMBED as E, FEATURES as F, HEAD_DIM, HEAD_HIDDEN as H, HEADS};
use super::fused_layers::{Lin, bias, bias_relu, dot, relu_backward};
use super::head_grad::head_loss_grad;
use super::kernels::multiversion;
use super::network::Architecture;
use super::param_layout::ParamLayout;
use super::policy::ACTION_DIM as A;
use super::tanh_head::{TanhHead, TanhHeadBuffers};
use crate::obs::OBS_DIM;
use crate::obs::layout::{EGO_DIM, GOAL_DIR, MAX_SLOTS as K, SCALAR_DIM, SCALARS, SLOT_DIM, SLOTS};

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
    fusion1: Lin,
    fusion2: Lin,
    pi: TanhHead<2>,
    vf: TanhHead<2>,
    log_std: std::ops::Range<usize>,
}

impl DsRnnParams {
    /// The offsets of DS-RNN's layout.
    ///
    /// # Panics
    /// `layout` is not DS-RNN's (a bug in the caller).
    pub fn of(layout: &ParamLayout) -> Self {
        assert_eq!(
            layout.architecture(),
            Architecture::DsRnn,
            "not the DS-RNN layout"
        );
        let fx = |n: &str| format!("features_extractor.{n}");
        let l = |name: &str, i, o| Lin::of(layout, name, i, o);
        Self {
            ego1: l(&fx("ego_encoder.0"), EGO_IN, E),
            ego2: l(&fx("ego_encoder.2"), E, E),
            nb1: l(&fx("neighbor_encoder.0"), NB_IN, E),
            nb2: l(&fx("neighbor_encoder.2"), E, E),
            query: l(&fx("attention_query"), E, E),
            key: l(&fx("attention_key"), E, E),
            value_proj: l(&fx("attention_value"), E, E),
            out: l(&fx("attention_out"), E, E),
            fusion1: l(&fx("fusion.0"), FIN, F),
            fusion2: l(&fx("fusion.2"), F, F),
            pi: TanhHead {
                hidden: [
                    l("mlp_extractor.policy_net.0", F, H),
                    l("mlp_extractor.policy_net.2", H, H),
                ],
                out: l("action_net", H, A),
            },
            vf: TanhHead {
                hidden: [
                    l("mlp_extractor.value_net.0", F, H),
                    l("mlp_extractor.value_net.2", H, H),
                ],
                out: l("value_net", H, 1),
            },
            log_std: layout.log_std(),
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
    f1: Vec<f32>,
    feat: Vec<f32>,
    pi: TanhHeadBuffers<2>,
    vf: TanhHeadBuffers<2>,
    /// μ of the last forward pass, `[B, 5]`.
    pub mu: Vec<f32>,
    /// V of the last forward pass, `[B]`.
    pub v: Vec<f32>,
    dmu: Vec<f32>,
    dv: Vec<f32>,
    dfeat: Vec<f32>,
    df1: Vec<f32>,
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
            (&mut self.f1, n * F),
            (&mut self.feat, n * F),
            (&mut self.mu, n * A),
            (&mut self.v, n),
            (&mut self.dmu, n * A),
            (&mut self.dv, n),
            (&mut self.dfeat, n * F),
            (&mut self.df1, n * F),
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
        self.pi.reserve(n, H);
        self.vf.reserve(n, H);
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

/// μ `[B, 5]` and V `[B]` of normalised observations `obs` `[B, 115]` (into `ws.mu`, `ws.v`).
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
            // REFERENCE: active_k = ‖S_k[0:2]‖ < 4 on the normalised observation (SPEC §11.4)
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
    l.fusion1.product(p, &ws.fin, n, FIN, &mut ws.f1, F);
    bias_relu(&mut ws.f1[..n * F], F, bias(p, l.fusion1));
    l.fusion2.product(p, &ws.f1, n, F, &mut ws.feat, F);
    bias_relu(&mut ws.feat[..n * F], F, bias(p, l.fusion2));
    l.pi.forward(p, &ws.feat, n, F, &mut ws.pi, &mut ws.mu);
    l.vf.forward(p, &ws.feat, n, F, &mut ws.vf, &mut ws.v);
}

/// The PPO loss of one shard and its gradient with respect to every DS-RNN parameter (into
/// `grad`, the layout's length); see [`super::head_grad`] for the loss.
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
    let (st, d_log_std) = head_loss_grad(
        &ws.mu[..n * A],
        &ws.v[..n],
        &p[l.log_std.clone()],
        &s.targets(),
        c,
        &mut ws.dmu[..n * A],
        &mut ws.dv[..n],
    );
    grad[l.log_std.clone()].copy_from_slice(&d_log_std);
    // heads: the value head adds to the policy head's ∂feat
    let (feat, dfeat) = (&ws.feat, &mut ws.dfeat);
    l.pi.backward(p, feat, n, F, &mut ws.pi, &ws.dmu, dfeat, false, grad);
    l.vf.backward(p, feat, n, F, &mut ws.vf, &ws.dv, dfeat, true, grad);
    // fusion
    relu_backward(&mut ws.dfeat[..n * F], &ws.feat, F, F);
    l.fusion2.backward_weights(&ws.f1, n, F, &ws.dfeat, F, grad);
    l.fusion2
        .backward_input(p, &ws.dfeat, n, F, &mut ws.df1, F, false);
    relu_backward(&mut ws.df1[..n * F], &ws.f1, F, F);
    l.fusion1
        .backward_weights(&ws.fin, n, FIN, &ws.df1, F, grad);
    l.fusion1
        .backward_input(p, &ws.df1, n, F, &mut ws.dfin, FIN, false);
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

/// The fused DS-RNN as a [`ShardGrad`].
#[derive(Clone, Debug)]
pub struct FusedDsRnnGrad {
    params: DsRnnParams,
    n: usize,
    ws: DsRnnWorkspace,
}

impl FusedDsRnnGrad {
    /// The learner of DS-RNN's `layout`.
    pub fn new(layout: &ParamLayout) -> Self {
        Self {
            params: DsRnnParams::of(layout),
            n: layout.n_params(),
            ws: DsRnnWorkspace::default(),
        }
    }
}

impl ShardGrad for FusedDsRnnGrad {
    fn n_params(&self) -> usize {
        self.n
    }

    fn loss_grad(
        &mut self,
        params: &[f32],
        shard: &Shard<'_>,
        coefs: LossCoefs,
        grad: &mut [f32],
    ) -> ShardStats {
        loss_grad(&self.params, params, shard, coefs, &mut self.ws, grad)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::burn_grad::BurnGrad;
    use crate::rl::grad_check::{assert_stats_agree, shifted_old_log_probs, whole_batch};
    use crate::rl::ppo_config::PpoConfig;
    use crate::rl::sb3_init::initial_sb3_state_dict;
    use burn::tensor::{Device, Tensor, TensorData};
    use rand::{RngExt, SeedableRng};
    use std::sync::Arc;

    /// A batch where slot positions reach past the active radius, so the mask bites; sample 0
    /// has no active slot at all.
    fn setup(seed: u64) -> (Arc<ParamLayout>, Vec<f32>, Vec<f32>) {
        let layout = Arc::new(ParamLayout::of(Architecture::DsRnn));
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        let sd = initial_sb3_state_dict(Architecture::DsRnn, &PpoConfig::default(), &mut rng);
        let mut p = layout.flat_from_state_dict(&sd).unwrap();
        for x in p.iter_mut() {
            *x += rng.random_range(-0.05..0.05);
        }
        let b = 29;
        let mut obs: Vec<f32> = (0..b * OBS_DIM)
            .map(|_| rng.random_range(-2.0..2.0))
            .collect();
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
        let dev = Device::flex();
        let net = layout.network_from_flat(&p, &dev);
        let b = obs.len() / OBS_DIM;
        let (mu, v) = net.forward(Tensor::from_data(
            TensorData::new(obs.clone(), [b, OBS_DIM]),
            &dev,
        ));
        let mu = mu.into_data().try_to_vec::<f32>().unwrap();
        let v = v.into_data().try_to_vec::<f32>().unwrap();
        let mut ws = DsRnnWorkspace::default();
        forward(&DsRnnParams::of(&layout), &p, &obs, &mut ws);
        let active = ws.active[..b * K].iter().filter(|a| **a).count();
        assert!(active > b && active < b * K - b, "{active} active slots");
        for (x, y) in mu.iter().zip(&ws.mu).chain(v.iter().zip(&ws.v)) {
            assert!((x - y).abs() < 1e-4 * (1.0 + x.abs()), "{x} vs {y}");
        }
    }

    #[test]
    fn gradient_equals_burn_autodiff() {
        let (layout, p, obs) = setup(2);
        let b = obs.len() / OBS_DIM;
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
        let mut v =
            |n: usize, r: f32| -> Vec<f32> { (0..n).map(|_| rng.random_range(-r..r)).collect() };
        let (act, shift, adv, ret) = (v(b * A, 1.5), v(b, 0.4), v(b, 2.0), v(b, 1.0));
        let params = DsRnnParams::of(&layout);
        let mut ws = DsRnnWorkspace::default();
        forward(&params, &p, &obs, &mut ws);
        let old = shifted_old_log_probs(&act, &ws.mu, &p[layout.log_std()], &shift);
        let shard = whole_batch(&obs, &act, &old, &adv, &ret);
        let c = LossCoefs::of(&PpoConfig::default());
        let mut fused = vec![0.0; layout.n_params()];
        let sf = loss_grad(&params, &p, &shard, c, &mut ws, &mut fused);
        let mut burn = vec![0.0; layout.n_params()];
        let sb = BurnGrad::new(layout.clone(), &Device::flex()).loss_grad(&p, &shard, c, &mut burn);
        assert_stats_agree(&sf, &sb, b);
        for (name, r) in layout.tensors() {
            let scale = burn[r.clone()]
                .iter()
                .map(|g| g.abs())
                .fold(0.0f32, f32::max);
            let worst = fused[r.clone()]
                .iter()
                .zip(&burn[r.clone()])
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max);
            if name == "features_extractor.attention_key.bias" {
                // SPEC §11.4: its gradient is exactly zero (Σ_k ∂s_k = 0); only rounding is left
                assert!(worst < 1e-6 && scale < 1e-6, "{name}: {worst}, {scale}");
                continue;
            }
            assert!(scale > 0.0, "{name}: no gradient");
            assert!(worst <= 2e-3 * scale, "{name}: {worst} vs scale {scale}");
        }
    }
}
