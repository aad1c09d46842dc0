//! SARL (docs/reference-mode.md §11.3; the authors' `train_baselines.SARLFeatureExtractor` under SB3 PPO with
//! `net_arch = dict(pi=[64], vf=[64])`) as a burn module, quirks included.
//!
//! ```text
//! gate_k  = σ(gate_net.2(relu(gate_net.0(S_k)))) · hard_mask_k          hard_mask = 1 for k<16
//! Z_k     = pairwise_encoder.2(relu(pairwise_encoder.0([e, S_k])))
//! m       = Σ_k gate_k Z_k / max(1, Σ_k gate_k)
//! score_k = m · (W_a Z_k) + (1 − gate_k)·(−1e9);   α = softmax(score);   crowd = Σ_k α_k Z_k
//! feat    = relu(fusion.2(relu(fusion.0([relu(ego_encoder.0(e)), crowd, relu(scalar_encoder.0(c))]))))
//! pi: policy_net.0 (64→64) → tanh → action_net;   vf: value_net.0 (64→64) → tanh → value_net
//! ```
//! All 24 slots go through each layer as one `[B·24, d]` matmul.

use crate::obs::ACTION_DIM;
use crate::obs::layout::{EGO_DIM, MAX_SLOTS, SCALAR_DIM, SLOT_DIM};
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::obs_split::{ObsParts, per_slot, per_slot_linear, split_obs};
use crate::rl::networks::sb3_layers::{
    EXTRACTOR, head_linears, put_actor_critic, put_param, take_linear, take_param,
    take_with_extractor,
};
use crate::rl::networks::state_dict::{StateDict, StateDictError};
use burn::module::{Module, Param};
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::{relu, softmax};
use burn::tensor::{Device, Tensor, TensorData};

/// Name of this architecture in checkpoint metadata.
pub const ARCH: &str = Architecture::Sarl.name();
/// Embedding width of the pairwise encoder and attention.
pub const EMBED: usize = 64;
/// Width of the gate's hidden layer.
pub const GATE_HIDDEN: usize = 16;
/// Width of the crowd-scalar encoder.
pub const SCALAR_EMBED: usize = 32;
/// Width of the fusion's hidden layer.
pub const FUSION_HIDDEN: usize = 128;
/// Extractor output (`features_dim`) and head width.
pub const FEATURES: usize = 64;
/// Slots the hard mask lets through (K_cap: slots 16–23 are always padding, docs/reference-mode.md §8).
pub const UNMASKED_SLOTS: usize = 16;
/// The score penalty per unit of missing gate.
pub const GATE_PENALTY: f32 = -1e9;
/// FLOPs of one sample's forward pass (multiply-adds count 2): the per-slot layers ×24, the
/// three attention contractions, the encoders, the fusion and the heads.
pub const FORWARD_FLOPS: usize = 2
    * (MAX_SLOTS
        * (SLOT_DIM * GATE_HIDDEN
            + GATE_HIDDEN
            + (EGO_DIM + SLOT_DIM) * EMBED
            + 2 * EMBED * EMBED)
        + 3 * MAX_SLOTS * EMBED
        + EGO_DIM * EMBED
        + SCALAR_DIM * SCALAR_EMBED
        + (2 * EMBED + SCALAR_EMBED) * FUSION_HIDDEN
        + FUSION_HIDDEN * FEATURES
        + 2 * FEATURES * FEATURES
        + FEATURES * (ACTION_DIM + 1));
/// State-dict tensors that are buffers, not parameters: fixed, never trained (the optimiser
/// does not see them).
pub const BUFFERS: [&str; 1] = ["features_extractor.hard_mask"];

/// The SARL actor-critic: shared extractor, one-layer pi and vf heads, free log-std.
#[derive(Module, Debug)]
pub struct Sarl {
    /// `features_extractor.hard_mask` `[1, 24]` (a buffer: 1 for slots < 16, else 0).
    pub hard_mask: Param<Tensor<2>>,
    /// `features_extractor.gate_net.0` (4→16).
    pub gate1: Linear,
    /// `features_extractor.gate_net.2` (16→1).
    pub gate2: Linear,
    /// `features_extractor.pairwise_encoder.0` (11→64).
    pub pair1: Linear,
    /// `features_extractor.pairwise_encoder.2` (64→64).
    pub pair2: Linear,
    /// `features_extractor.W_a` (64→64, no bias).
    pub w_a: Linear,
    /// `features_extractor.ego_encoder.0` (7→64).
    pub ego: Linear,
    /// `features_extractor.scalar_encoder.0` (12→32).
    pub scalar: Linear,
    /// `features_extractor.fusion.0` (160→128).
    pub fusion1: Linear,
    /// `features_extractor.fusion.2` (128→64).
    pub fusion2: Linear,
    /// `mlp_extractor.policy_net.0` (64→64).
    pub pi1: Linear,
    /// `action_net` (64→5).
    pub action: Linear,
    /// `mlp_extractor.value_net.0` (64→64).
    pub vf1: Linear,
    /// `value_net` (64→1).
    pub value: Linear,
    /// `log_std` `[5]`.
    pub log_std: Param<Tensor<1>>,
}

/// The mean of the slot embeddings weighted by their gates, `m = Σ_k g_k Z_k / max(1, Σ_k g_k)`
/// (the floor of 1 keeps a crowd of closed gates from being blown up). `gate [B,24]`,
/// `z [B,24,d]` → `[B,d]`.
pub fn gated_mean(gate: Tensor<2>, z: Tensor<3>) -> Tensor<2> {
    let [b, _, d] = z.dims();
    let total = gate.clone().sum_dim(1).clamp_min(1.0); // [B,1]
    let sum = gate.unsqueeze_dim::<3>(1).matmul(z).reshape([b, d]);
    sum / total
}

/// Attention scores `score_k = m · (W_a Z_k) + (1 − g_k)·(−1e9)`: the penalty makes the softmax an
/// almost hard argmax over the gates (docs/reference-mode.md §11.3 quirk). `m [B,d]`, `wz [B,24,d]`,
/// `gate [B,24]` → `[B,24]`.
pub fn attention_scores(m: Tensor<2>, wz: Tensor<3>, gate: Tensor<2>) -> Tensor<2> {
    let [b, k, _] = wz.dims();
    let dot = wz.matmul(m.unsqueeze_dim::<3>(2)).reshape([b, k]);
    dot + gate.neg().add_scalar(1.0).mul_scalar(GATE_PENALTY)
}

/// `Σ_k w_k X_k`: `w [B,24]`, `x [B,24,d]` → `[B,d]`.
pub fn weighted_sum(w: Tensor<2>, x: Tensor<3>) -> Tensor<2> {
    let [b, _, d] = x.dims();
    w.unsqueeze_dim::<3>(1).matmul(x).reshape([b, d])
}

/// The logistic function as torch computes it, `1 / (1 + exp(−x))`. A gate near 1 is worth
/// 1e9 logits per unit, so one ulp matters: burn's backends differ here (NdArray goes through
/// `exp(−log(1 + exp(−x)))`), hence the explicit form.
pub fn logistic<const D: usize>(x: Tensor<D>) -> Tensor<D> {
    x.neg().exp().add_scalar(1.0).recip()
}

impl Sarl {
    /// A randomly initialised network (burn's default init) with the reference's hard mask.
    pub fn new(device: &Device) -> Self {
        let lin = |i, o| LinearConfig::new(i, o).init(device);
        let mask: Vec<f32> = (0..MAX_SLOTS)
            .map(|k| if k < UNMASKED_SLOTS { 1.0 } else { 0.0 })
            .collect();
        let mask = Tensor::<2>::from_data(TensorData::new(mask, [1, MAX_SLOTS]), device);
        Self {
            hard_mask: Param::from_tensor(mask).set_require_grad(false),
            gate1: lin(SLOT_DIM, GATE_HIDDEN),
            gate2: lin(GATE_HIDDEN, 1),
            pair1: lin(EGO_DIM + SLOT_DIM, EMBED),
            pair2: lin(EMBED, EMBED),
            w_a: LinearConfig::new(EMBED, EMBED)
                .with_bias(false)
                .init(device),
            ego: lin(EGO_DIM, EMBED),
            scalar: lin(SCALAR_DIM, SCALAR_EMBED),
            fusion1: lin(EMBED + EMBED + SCALAR_EMBED, FUSION_HIDDEN),
            fusion2: lin(FUSION_HIDDEN, FEATURES),
            pi1: lin(FEATURES, FEATURES),
            action: lin(FEATURES, ACTION_DIM),
            vf1: lin(FEATURES, FEATURES),
            value: lin(FEATURES, 1),
            log_std: Param::from_tensor(Tensor::zeros([ACTION_DIM], device)),
        }
    }

    /// Per-slot gates `g_k = σ(gate_net(S_k)) · hard_mask_k`: `[B,24,4]` → `[B,24]`.
    pub fn gates(&self, slots: Tensor<3>) -> Tensor<2> {
        let [b, k, _] = slots.dims();
        let h = relu(per_slot_linear(&self.gate1, slots));
        let g = logistic(per_slot_linear(&self.gate2, h).reshape([b, k]));
        g * self.hard_mask.val()
    }

    /// The shared extractor's 64-d features of normalised observations `[B, 115]`.
    pub fn features(&self, obs_n: Tensor<2>) -> Tensor<2> {
        let ObsParts {
            ego,
            slots,
            scalars,
        } = split_obs(obs_n);
        let gate = self.gates(slots.clone());
        let pair_in = Tensor::cat(vec![per_slot(ego.clone()), slots], 2); // [B,24,11]
        let z = per_slot_linear(&self.pair2, relu(per_slot_linear(&self.pair1, pair_in)));
        let m = gated_mean(gate.clone(), z.clone());
        let score = attention_scores(m, per_slot_linear(&self.w_a, z.clone()), gate);
        let crowd = weighted_sum(softmax(score, 1), z);
        let fused = Tensor::cat(
            vec![
                relu(self.ego.forward(ego)),
                crowd,
                relu(self.scalar.forward(scalars)),
            ],
            1,
        );
        relu(self.fusion2.forward(relu(self.fusion1.forward(fused))))
    }

    /// Action mean μ `[B, 5]` and value V `[B, 1]` of normalised observations `[B, 115]`.
    pub fn forward(&self, obs_n: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let feat = self.features(obs_n);
        let pi = self.pi1.forward(feat.clone()).tanh();
        let vf = self.vf1.forward(feat).tanh();
        (self.action.forward(pi), self.value.forward(vf))
    }

    /// The extractor's layers with their names under `features_extractor.`.
    fn extractor_linears(&self) -> [(&'static str, &Linear); 9] {
        [
            ("gate_net.0", &self.gate1),
            ("gate_net.2", &self.gate2),
            ("pairwise_encoder.0", &self.pair1),
            ("pairwise_encoder.2", &self.pair2),
            ("W_a", &self.w_a),
            ("ego_encoder.0", &self.ego),
            ("scalar_encoder.0", &self.scalar),
            ("fusion.0", &self.fusion1),
            ("fusion.2", &self.fusion2),
        ]
    }

    /// The authors' state dict of this network (PyTorch layout, the extractor under all three
    /// names), the inverse of [`Sarl::from_sb3_state_dict`].
    pub fn to_sb3_state_dict(&self) -> StateDict {
        let mut sd = StateDict::new();
        put_param(&mut sd, &format!("{EXTRACTOR}hard_mask"), &self.hard_mask);
        let heads = head_linears([&self.pi1], &self.action, [&self.vf1], &self.value);
        put_actor_critic(&mut sd, &self.extractor_linears(), &heads, &self.log_std);
        sd
    }

    /// Builds the network from the authors' SARL state dict (docs/reference-mode.md §13), checking that the
    /// `pi_`/`vf_features_extractor` aliases equal `features_extractor`.
    ///
    /// # Errors
    /// A tensor is missing, has another shape, an alias differs, or tensors are left over.
    pub fn from_sb3_state_dict(sd: &StateDict, device: &Device) -> Result<Self, StateDictError> {
        take_with_extractor(sd, ARCH, |sd| {
            let fx = |n: &str| format!("{EXTRACTOR}{n}");
            let hard_mask = take_param(sd, &fx("hard_mask"), [1, MAX_SLOTS], ARCH, device)?;
            let mut lin = |name: &str, shape: (usize, usize), bias: bool| {
                take_linear(sd, name, shape, bias, ARCH, device)
            };
            Ok(Self {
                hard_mask: hard_mask.set_require_grad(false),
                gate1: lin(&fx("gate_net.0"), (SLOT_DIM, GATE_HIDDEN), true)?,
                gate2: lin(&fx("gate_net.2"), (GATE_HIDDEN, 1), true)?,
                pair1: lin(&fx("pairwise_encoder.0"), (EGO_DIM + SLOT_DIM, EMBED), true)?,
                pair2: lin(&fx("pairwise_encoder.2"), (EMBED, EMBED), true)?,
                w_a: lin(&fx("W_a"), (EMBED, EMBED), false)?,
                ego: lin(&fx("ego_encoder.0"), (EGO_DIM, EMBED), true)?,
                scalar: lin(&fx("scalar_encoder.0"), (SCALAR_DIM, SCALAR_EMBED), true)?,
                fusion1: lin(
                    &fx("fusion.0"),
                    (EMBED + EMBED + SCALAR_EMBED, FUSION_HIDDEN),
                    true,
                )?,
                fusion2: lin(&fx("fusion.2"), (FUSION_HIDDEN, FEATURES), true)?,
                pi1: lin("mlp_extractor.policy_net.0", (FEATURES, FEATURES), true)?,
                action: lin("action_net", (FEATURES, ACTION_DIM), true)?,
                vf1: lin("mlp_extractor.value_net.0", (FEATURES, FEATURES), true)?,
                value: lin("value_net", (FEATURES, 1), true)?,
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

    fn t2(rows: &[&[f32]], device: &Device) -> Tensor<2> {
        let (b, d) = (rows.len(), rows[0].len());
        let flat: Vec<f32> = rows.iter().flat_map(|r| r.iter().copied()).collect();
        Tensor::from_data(TensorData::new(flat, [b, d]), device)
    }

    #[test]
    fn gated_mean_divides_by_at_least_one() {
        let device = DeviceKind::Flex.device();
        let z = Tensor::<3>::from_data(
            TensorData::new(vec![2.0, 4.0, 6.0, 8.0], [1, 2, 2]),
            &device,
        );
        // Σ gate = 0.5 < 1: the sum is not scaled up.
        let m = host(gated_mean(t2(&[&[0.25, 0.25]], &device), z.clone()));
        assert_eq!(m, vec![2.0, 3.0]);
        // Σ gate = 2: the weighted mean.
        let m = host(gated_mean(t2(&[&[1.0, 1.0]], &device), z));
        assert_eq!(m, vec![4.0, 6.0]);
    }

    #[test]
    fn closed_gates_cost_1e9_logits_per_unit() {
        let device = DeviceKind::Flex.device();
        let wz = Tensor::<3>::from_data(TensorData::new(vec![1.0, 1.0], [1, 2, 1]), &device);
        let m = t2(&[&[3.0]], &device);
        let s = host(attention_scores(m, wz, t2(&[&[1.0, 0.5]], &device)));
        assert_eq!(s, vec![3.0, 3.0 - 5e8]);
    }

    #[test]
    fn hard_mask_closes_slots_16_to_23() {
        let device = DeviceKind::Flex.device();
        let net = Sarl::new(&device);
        let slots = Tensor::<3>::ones([2, MAX_SLOTS, SLOT_DIM], &device);
        let g = host(net.gates(slots));
        for (i, v) in g.iter().enumerate() {
            let k = i % MAX_SLOTS;
            assert_eq!(*v == 0.0, k >= UNMASKED_SLOTS, "slot {k}: gate {v}");
        }
    }

    #[test]
    fn state_dict_round_trips_with_aliases() {
        let device = DeviceKind::Flex.device();
        let sd = Sarl::new(&device).to_sb3_state_dict();
        assert_eq!(sd.len(), 3 * 18 + 9, "3 × extractor + heads + log_std");
        let back = Sarl::from_sb3_state_dict(&sd, &device).unwrap();
        assert!(back.to_sb3_state_dict() == sd);
    }
}
