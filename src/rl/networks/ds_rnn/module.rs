//! DS-RNN (docs/reference-mode.md §11.4; the authors' `ds_rnn.DSRNNFeaturesExtractor` under SB3 PPO with
//! `net_arch = dict(pi=[64,64], vf=[64,64])`, features_dim 128) as a burn module. Despite the
//! name there is no recurrence: it is one multi-head attention from the ego over the slots.
//!
//! ```text
//! ego_emb = relu(ego_encoder.2(relu(ego_encoder.0([e, c]))))
//! n_k     = relu(neighbor_encoder.2(relu(neighbor_encoder.0([S_k, e[4:6]]))))
//! Q = attention_query(ego_emb);  K_k = attention_key(n_k);  V_k = attention_value(n_k);  4 heads × 16
//! active_k = ‖S_k[0:2]‖ < 4  (normalised observation)
//! attn_h  = softmax_k(Q_h·K_{h,k} / 4 over active k);  all weights 0 when no slot is active
//! ctx     = attention_out(concat_h Σ_k attn_{h,k} V_{h,k})
//! feat    = relu(fusion.2(relu(fusion.0([ego_emb, ctx]))))
//! pi: 128→64 tanh →64 tanh → action_net;   vf: 128→64 tanh →64 tanh → value_net
//! ```
//! All 24 slots go through each layer as one `[B·24, d]` matmul.

use crate::obs::ACTION_DIM;
use crate::obs::layout::{EGO_DIM, GOAL_DIR, MAX_SLOTS, SCALAR_DIM, SLOT_DIM};
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::obs_split::{ObsParts, per_slot, per_slot_linear, split_obs};
use crate::rl::networks::sb3_layers::{
    EXTRACTOR, head_linears, put_actor_critic, take_linear, take_param, take_with_extractor,
};
use crate::rl::networks::state_dict::{StateDict, StateDictError};
use burn::module::{Module, Param};
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::{relu, softmax};
use burn::tensor::{Bool, Device, Tensor};

/// Name of this architecture in checkpoint metadata.
pub const ARCH: &str = Architecture::DsRnn.name();
/// Ego, neighbour and social embedding width.
pub const EMBED: usize = 64;
/// Attention heads.
pub const HEADS: usize = 4;
/// Width of one head.
pub const HEAD_DIM: usize = EMBED / HEADS;
/// Extractor output (`features_dim`).
pub const FEATURES: usize = 128;
/// Width of the pi and vf layers.
pub const HEAD_HIDDEN: usize = 64;
/// FLOPs of one sample's forward pass (multiply-adds count 2): the ego encoder, the per-slot
/// encoder and key/value projections ×24, query, attention, output, fusion and heads.
pub const FORWARD_FLOPS: usize = 2
    * ((EGO_DIM + SCALAR_DIM) * EMBED
        + EMBED * EMBED
        + MAX_SLOTS * ((SLOT_DIM + 2) * EMBED + 3 * EMBED * EMBED)
        + 2 * MAX_SLOTS * EMBED
        + 2 * EMBED * EMBED
        + 2 * EMBED * FEATURES
        + FEATURES * FEATURES
        + 2 * (FEATURES * HEAD_HIDDEN + HEAD_HIDDEN * HEAD_HIDDEN)
        + HEAD_HIDDEN * (ACTION_DIM + 1));
/// A slot is attended to when its normalised relative position is shorter than this.
pub const ACTIVE_RADIUS: f32 = 4.0;

/// The DS-RNN actor-critic: shared extractor, two-layer pi and vf heads, free log-std.
#[derive(Module, Debug)]
pub struct DsRnn {
    /// `features_extractor.ego_encoder.0` (19→64).
    pub ego1: Linear,
    /// `features_extractor.ego_encoder.2` (64→64).
    pub ego2: Linear,
    /// `features_extractor.neighbor_encoder.0` (6→64).
    pub nb1: Linear,
    /// `features_extractor.neighbor_encoder.2` (64→64).
    pub nb2: Linear,
    /// `features_extractor.attention_query`.
    pub query: Linear,
    /// `features_extractor.attention_key`.
    pub key: Linear,
    /// `features_extractor.attention_value`.
    pub value_proj: Linear,
    /// `features_extractor.attention_out`.
    pub out: Linear,
    /// `features_extractor.fusion.0` (128→128).
    pub fusion1: Linear,
    /// `features_extractor.fusion.2` (128→128).
    pub fusion2: Linear,
    /// `mlp_extractor.policy_net.0` (128→64).
    pub pi1: Linear,
    /// `mlp_extractor.policy_net.2` (64→64).
    pub pi2: Linear,
    /// `action_net` (64→5).
    pub action: Linear,
    /// `mlp_extractor.value_net.0` (128→64).
    pub vf1: Linear,
    /// `mlp_extractor.value_net.2` (64→64).
    pub vf2: Linear,
    /// `value_net` (64→1).
    pub value: Linear,
    /// `log_std` `[5]`.
    pub log_std: Param<Tensor<1>>,
}

/// `active_k = ‖S_k[0:2]‖ < 4` on the normalised slots `[B,24,4]` → `[B,24]`. Padding
/// normalises to about 0, so it counts as active (docs/reference-mode.md §11.4 quirk).
pub fn active_slots(slots: Tensor<3>) -> Tensor<2, Bool> {
    let [b, k, _] = slots.dims();
    let rel = slots.slice([0..b, 0..k, 0..2]);
    rel.square()
        .sum_dim(2)
        .sqrt()
        .reshape([b, k])
        .lower_elem(ACTIVE_RADIUS)
}

/// Multi-head attention of one query per row over the slots:
/// `attn_h = softmax_k(Q_h·K_{h,k}/√16)` over active k (all 0 when none is), then
/// `concat_h Σ_k attn_{h,k} V_{h,k}`. `q [B,64]`, `k`, `v [B,24,64]`, `active [B,24]` → `[B,64]`.
pub fn slot_attention(
    q: Tensor<2>,
    k: Tensor<3>,
    v: Tensor<3>,
    active: Tensor<2, Bool>,
) -> Tensor<2> {
    let [b, n, _] = k.dims();
    let heads = |x: Tensor<3>| x.reshape([b, n, HEADS, HEAD_DIM]).swap_dims(1, 2); // [B,H,24,16]
    let q = q.reshape([b, HEADS, 1, HEAD_DIM]);
    let scale = 1.0 / (HEAD_DIM as f32).sqrt();
    let scores = q.matmul(heads(k).transpose()).mul_scalar(scale); // [B,H,1,24]
    let any = active.clone().float().sum_dim(1).greater_elem(0.0); // [B,1]
    let inactive = active
        .bool_not()
        .reshape([b, 1, 1, n])
        .expand([b, HEADS, 1, n]);
    // NOTE: a finite floor rather than −∞, so a row without active slots stays finite (uniform)
    // before it is zeroed below.
    let weights =
        softmax(scores.mask_fill(inactive, f32::MIN), 3) * any.float().reshape([b, 1, 1, 1]);
    weights.matmul(heads(v)).reshape([b, HEADS * HEAD_DIM])
}

impl DsRnn {
    /// A randomly initialised network (burn's default init).
    pub fn new(device: &Device) -> Self {
        let lin = |i, o| LinearConfig::new(i, o).init(device);
        Self {
            ego1: lin(EGO_DIM + SCALAR_DIM, EMBED),
            ego2: lin(EMBED, EMBED),
            nb1: lin(SLOT_DIM + 2, EMBED),
            nb2: lin(EMBED, EMBED),
            query: lin(EMBED, EMBED),
            key: lin(EMBED, EMBED),
            value_proj: lin(EMBED, EMBED),
            out: lin(EMBED, EMBED),
            fusion1: lin(2 * EMBED, FEATURES),
            fusion2: lin(FEATURES, FEATURES),
            pi1: lin(FEATURES, HEAD_HIDDEN),
            pi2: lin(HEAD_HIDDEN, HEAD_HIDDEN),
            action: lin(HEAD_HIDDEN, ACTION_DIM),
            vf1: lin(FEATURES, HEAD_HIDDEN),
            vf2: lin(HEAD_HIDDEN, HEAD_HIDDEN),
            value: lin(HEAD_HIDDEN, 1),
            log_std: Param::from_tensor(Tensor::zeros([ACTION_DIM], device)),
        }
    }

    /// The shared extractor's 128-d features of normalised observations `[B, 115]`.
    pub fn features(&self, obs_n: Tensor<2>) -> Tensor<2> {
        let ObsParts {
            ego,
            slots,
            scalars,
        } = split_obs(obs_n);
        let [b, _] = ego.dims();
        let goal_dir = ego.clone().slice([0..b, GOAL_DIR..GOAL_DIR + 2]);
        let ego_emb = relu(
            self.ego2
                .forward(relu(self.ego1.forward(Tensor::cat(vec![ego, scalars], 1)))),
        );
        let active = active_slots(slots.clone());
        let nb_in = Tensor::cat(vec![slots, per_slot(goal_dir)], 2); // [B,24,6]
        let n = relu(per_slot_linear(
            &self.nb2,
            relu(per_slot_linear(&self.nb1, nb_in)),
        ));
        let ctx = self.out.forward(slot_attention(
            self.query.forward(ego_emb.clone()),
            per_slot_linear(&self.key, n.clone()),
            per_slot_linear(&self.value_proj, n),
            active,
        ));
        let fused = Tensor::cat(vec![ego_emb, ctx], 1);
        relu(self.fusion2.forward(relu(self.fusion1.forward(fused))))
    }

    /// Action mean μ `[B, 5]` and value V `[B, 1]` of normalised observations `[B, 115]`.
    pub fn forward(&self, obs_n: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let feat = self.features(obs_n);
        let pi = self
            .pi2
            .forward(self.pi1.forward(feat.clone()).tanh())
            .tanh();
        let vf = self.vf2.forward(self.vf1.forward(feat).tanh()).tanh();
        (self.action.forward(pi), self.value.forward(vf))
    }

    /// The extractor's layers with their names under `features_extractor.`.
    fn extractor_linears(&self) -> [(&'static str, &Linear); 10] {
        [
            ("ego_encoder.0", &self.ego1),
            ("ego_encoder.2", &self.ego2),
            ("neighbor_encoder.0", &self.nb1),
            ("neighbor_encoder.2", &self.nb2),
            ("attention_query", &self.query),
            ("attention_key", &self.key),
            ("attention_value", &self.value_proj),
            ("attention_out", &self.out),
            ("fusion.0", &self.fusion1),
            ("fusion.2", &self.fusion2),
        ]
    }

    /// The authors' state dict of this network (PyTorch layout, the extractor under all three
    /// names), the inverse of [`DsRnn::from_sb3_state_dict`].
    pub fn to_sb3_state_dict(&self) -> StateDict {
        let mut sd = StateDict::new();
        let heads = head_linears(
            [&self.pi1, &self.pi2],
            &self.action,
            [&self.vf1, &self.vf2],
            &self.value,
        );
        put_actor_critic(&mut sd, &self.extractor_linears(), &heads, &self.log_std);
        sd
    }

    /// Builds the network from the authors' DS-RNN state dict (docs/reference-mode.md §13), checking that the
    /// `pi_`/`vf_features_extractor` aliases equal `features_extractor`.
    ///
    /// # Errors
    /// A tensor is missing, has another shape, an alias differs, or tensors are left over.
    pub fn from_sb3_state_dict(sd: &StateDict, device: &Device) -> Result<Self, StateDictError> {
        take_with_extractor(sd, ARCH, |sd| {
            let mut lin = |name: &str, shape: (usize, usize)| {
                take_linear(sd, name, shape, true, ARCH, device)
            };
            let fx = |n: &str| format!("{EXTRACTOR}{n}");
            Ok(Self {
                ego1: lin(&fx("ego_encoder.0"), (EGO_DIM + SCALAR_DIM, EMBED))?,
                ego2: lin(&fx("ego_encoder.2"), (EMBED, EMBED))?,
                nb1: lin(&fx("neighbor_encoder.0"), (SLOT_DIM + 2, EMBED))?,
                nb2: lin(&fx("neighbor_encoder.2"), (EMBED, EMBED))?,
                query: lin(&fx("attention_query"), (EMBED, EMBED))?,
                key: lin(&fx("attention_key"), (EMBED, EMBED))?,
                value_proj: lin(&fx("attention_value"), (EMBED, EMBED))?,
                out: lin(&fx("attention_out"), (EMBED, EMBED))?,
                fusion1: lin(&fx("fusion.0"), (2 * EMBED, FEATURES))?,
                fusion2: lin(&fx("fusion.2"), (FEATURES, FEATURES))?,
                pi1: lin("mlp_extractor.policy_net.0", (FEATURES, HEAD_HIDDEN))?,
                pi2: lin("mlp_extractor.policy_net.2", (HEAD_HIDDEN, HEAD_HIDDEN))?,
                action: lin("action_net", (HEAD_HIDDEN, ACTION_DIM))?,
                vf1: lin("mlp_extractor.value_net.0", (FEATURES, HEAD_HIDDEN))?,
                vf2: lin("mlp_extractor.value_net.2", (HEAD_HIDDEN, HEAD_HIDDEN))?,
                value: lin("value_net", (HEAD_HIDDEN, 1))?,
                log_std: take_param(sd, "log_std", [ACTION_DIM], ARCH, device)?,
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::networks::device::DeviceKind;
    use crate::rl::networks::sb3_layers::host;
    use burn::tensor::TensorData;

    fn kv(device: &Device) -> Tensor<3> {
        let v: Vec<f32> = (0..24 * EMBED).map(|i| (i % 7) as f32 - 3.0).collect();
        Tensor::from_data(TensorData::new(v, [1, 24, EMBED]), device)
    }

    fn mask(active: &[usize], device: &Device) -> Tensor<2, Bool> {
        let m: Vec<f32> = (0..24)
            .map(|k| if active.contains(&k) { 1.0 } else { 0.0 })
            .collect();
        Tensor::<2>::from_data(TensorData::new(m, [1, 24]), device).greater_elem(0.5)
    }

    #[test]
    fn no_active_slot_gives_zero_context() {
        let device = DeviceKind::Flex.device();
        let q = Tensor::<2>::ones([1, EMBED], &device);
        let ctx = host(slot_attention(
            q,
            kv(&device),
            kv(&device),
            mask(&[], &device),
        ));
        assert!(ctx.iter().all(|x| *x == 0.0), "{ctx:?}");
    }

    #[test]
    fn one_active_slot_takes_all_the_weight() {
        let device = DeviceKind::Flex.device();
        let q = Tensor::<2>::ones([1, EMBED], &device);
        let v = kv(&device);
        let ctx = host(slot_attention(
            q,
            kv(&device),
            v.clone(),
            mask(&[5], &device),
        ));
        let want = host(v.slice([0..1, 5..6, 0..EMBED]));
        assert_eq!(ctx, want);
    }

    #[test]
    fn active_means_normalised_distance_below_4() {
        let device = DeviceKind::Flex.device();
        let mut s = vec![0.0f32; 24 * 4];
        s[4] = 3.0; // slot 1: (3, 2.6) → 3.97
        s[5] = 2.6;
        s[8] = 3.0; // slot 2: (3, 2.7) → 4.04
        s[9] = 2.7;
        let slots = Tensor::<3>::from_data(TensorData::new(s, [1, 24, 4]), &device);
        let a: Vec<bool> = active_slots(slots)
            .into_data()
            .try_to_vec::<bool>()
            .unwrap();
        assert!(a[0] && a[1] && !a[2] && a[3..].iter().all(|x| *x));
    }

    #[test]
    fn state_dict_round_trips_with_aliases() {
        let device = DeviceKind::Flex.device();
        let sd = DsRnn::new(&device).to_sb3_state_dict();
        assert_eq!(sd.len(), 3 * 20 + 13, "3 × extractor + heads + log_std");
        let back = DsRnn::from_sb3_state_dict(&sd, &device).unwrap();
        assert!(back.to_sb3_state_dict() == sd);
    }
}
