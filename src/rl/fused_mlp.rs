//! The actor-critic MLP of SPEC §10.1 over one flat parameter vector, with its forward pass and
//! the PPO loss's backward pass written out by hand: few, large matrix products (the two first
//! layers as one `[B, 115]·[115, 128]` product), fused bias + tanh, and no allocation after
//! the workspace is sized. Mathematically the same network and loss as
//! [`ActorCritic`](super::policy::ActorCritic) with [`ppo_losses`](super::ppo::ppo_losses); the
//! burn version is the oracle of the gradient test.
//!
//! ```text
//! x [B,115] ─ W1 [128,115] (rows 0..64: pi.0, 64..128: vf.0) → tanh → h1 [B,128]
//! h1[:, :64] ─ W2pi → tanh → h2[:, :64] ─ action_net → μ [B,5]
//! h1[:, 64:] ─ W2vf → tanh → h2[:, 64:] ─ value_net  → V [B]
//! ```

use super::data_parallel::{LossCoefs, Shard, ShardGrad, ShardStats};
use super::head_grad::head_loss_grad;
use super::kernels::{Mat, add_bias, bias_tanh, column_sums, matmul, tanh_backward};
use super::policy::{ACTION_DIM as A, ARCH, HIDDEN as H};
use super::state_dict::{NamedTensor, StateDict, StateDictError, take};
use crate::obs::OBS_DIM as IN;

/// Width of both trunks side by side.
const H2: usize = 2 * H;
/// `[128, 115]`: `mlp_extractor.policy_net.0.weight` over `mlp_extractor.value_net.0.weight`.
pub const W1: usize = 0;
/// `[128]`: the two first-layer biases.
pub const B1: usize = W1 + H2 * IN;
/// `[64, 64]`: `mlp_extractor.policy_net.2.weight`.
pub const W2PI: usize = B1 + H2;
/// `[64, 64]`: `mlp_extractor.value_net.2.weight`.
pub const W2VF: usize = W2PI + H * H;
/// `[128]`: the two second-layer biases.
pub const B2: usize = W2VF + H * H;
/// `[5, 64]`: `action_net.weight`.
pub const WACT: usize = B2 + H2;
/// `[5]`: `action_net.bias`.
pub const BACT: usize = WACT + A * H;
/// `[1, 64]`: `value_net.weight`.
pub const WV: usize = BACT + A;
/// `[1]`: `value_net.bias`.
pub const BV: usize = WV + H;
/// `[5]`: `log_std`.
pub const LOG_STD: usize = BV + 1;
/// Parameters in all.
pub const N_PARAMS: usize = LOG_STD + A;

/// FLOPs of one sample's forward pass (multiply-adds count 2).
pub const FORWARD_FLOPS: usize = 2 * (IN * H2 + 2 * H * H + H * (A + 1));
/// FLOPs of one training sample: forward, then backward to every weight (no input gradient).
pub const TRAIN_FLOPS: usize = FORWARD_FLOPS + 2 * (IN * H2 + 4 * H * H + 2 * H * (A + 1));

/// Where each SB3 tensor lives in the flat vector: (name, [rows, cols] with cols = 1 for a
/// vector, offset).
const TENSORS: [(&str, [usize; 2], usize); 13] = [
    ("mlp_extractor.policy_net.0.weight", [H, IN], W1),
    ("mlp_extractor.value_net.0.weight", [H, IN], W1 + H * IN),
    ("mlp_extractor.policy_net.0.bias", [H, 1], B1),
    ("mlp_extractor.value_net.0.bias", [H, 1], B1 + H),
    ("mlp_extractor.policy_net.2.weight", [H, H], W2PI),
    ("mlp_extractor.value_net.2.weight", [H, H], W2VF),
    ("mlp_extractor.policy_net.2.bias", [H, 1], B2),
    ("mlp_extractor.value_net.2.bias", [H, 1], B2 + H),
    ("action_net.weight", [A, H], WACT),
    ("action_net.bias", [A, 1], BACT),
    ("value_net.weight", [1, H], WV),
    ("value_net.bias", [1, 1], BV),
    ("log_std", [A, 1], LOG_STD),
];

fn shape(s: [usize; 2]) -> Vec<usize> {
    if s[1] == 1 { vec![s[0]] } else { s.to_vec() }
}

/// The flat parameters of an SB3 `MlpPolicy` state dict (PyTorch layout).
///
/// # Errors
/// A tensor is missing, has another shape, or the dict holds other tensors.
pub fn flat_from_state_dict(sd: &StateDict) -> Result<Vec<f32>, StateDictError> {
    let mut sd = sd.clone();
    let mut flat = vec![0.0; N_PARAMS];
    for (name, s, at) in TENSORS {
        let t = take(&mut sd, name, &shape(s), ARCH)?;
        flat[at..at + s[0] * s[1]].copy_from_slice(&t.values);
    }
    if !sd.is_empty() {
        return Err(StateDictError::Unexpected {
            names: sd.keys().cloned().collect(),
            arch: ARCH,
        });
    }
    Ok(flat)
}

/// Each SB3 tensor's name and range in the flat vector.
pub fn tensor_ranges() -> impl Iterator<Item = (&'static str, std::ops::Range<usize>)> {
    TENSORS
        .iter()
        .map(|&(name, s, at)| (name, at..at + s[0] * s[1]))
}

/// The SB3 state dict of flat parameters.
pub fn state_dict_from_flat(flat: &[f32]) -> StateDict {
    assert_eq!(flat.len(), N_PARAMS, "not the flat MLP");
    TENSORS
        .iter()
        .map(|&(name, s, at)| {
            (
                name.to_string(),
                NamedTensor {
                    shape: shape(s),
                    values: flat[at..at + s[0] * s[1]].to_vec(),
                },
            )
        })
        .collect()
}

/// Activations and gradients of up to `cap` samples, allocated once.
#[derive(Clone, Debug, Default)]
pub struct Workspace {
    cap: usize,
    h1: Vec<f32>,
    h2: Vec<f32>,
    d1: Vec<f32>,
    d2: Vec<f32>,
    dmu: Vec<f32>,
    dv: Vec<f32>,
    /// μ of the last forward pass, `[B, 5]`.
    pub mu: Vec<f32>,
    /// V of the last forward pass, `[B]`.
    pub v: Vec<f32>,
}

impl Workspace {
    fn reserve(&mut self, b: usize) {
        if b <= self.cap {
            return;
        }
        self.cap = b;
        for (buf, w) in [
            (&mut self.h1, H2),
            (&mut self.h2, H2),
            (&mut self.d1, H2),
            (&mut self.d2, H2),
            (&mut self.dmu, A),
            (&mut self.dv, 1),
            (&mut self.mu, A),
            (&mut self.v, 1),
        ] {
            buf.resize(b * w, 0.0);
        }
    }
}

/// μ `[B, 5]` and V `[B]` of normalised observations `x` `[B, 115]` (into `ws.mu`, `ws.v`).
pub fn forward(p: &[f32], x: &[f32], ws: &mut Workspace) {
    assert_eq!(p.len(), N_PARAMS, "not the flat MLP");
    let b = x.len() / IN;
    ws.reserve(b);
    let (h1, h2) = (&mut ws.h1[..b * H2], &mut ws.h2[..b * H2]);
    matmul(
        h1,
        H2,
        Mat::rows(x, b, IN, IN),
        Mat::rows(&p[W1..B1], H2, IN, IN).t(),
        false,
    );
    bias_tanh(h1, H2, &p[B1..W2PI]);
    for (w, off) in [(W2PI, 0), (W2VF, H)] {
        matmul(
            &mut h2[off..],
            H2,
            Mat::rows(&h1[off..], b, H, H2),
            Mat::rows(&p[w..w + H * H], H, H, H).t(),
            false,
        );
    }
    bias_tanh(h2, H2, &p[B2..WACT]);
    let (mu, v) = (&mut ws.mu[..b * A], &mut ws.v[..b]);
    matmul(
        mu,
        A,
        Mat::rows(h2, b, H, H2),
        Mat::rows(&p[WACT..BACT], A, H, H).t(),
        false,
    );
    add_bias(mu, A, &p[BACT..WV]);
    matmul(
        v,
        1,
        Mat::rows(&h2[H..], b, H, H2),
        Mat::rows(&p[WV..BV], 1, H, H).t(),
        false,
    );
    add_bias(v, 1, &p[BV..LOG_STD]);
}

/// The PPO loss of one shard [PPO-4…PPO-9] and its gradient with respect to every parameter
/// (written to `grad`, `[N_PARAMS]`). The loss is the shard's share of
/// `−E[min(r·Â, clip(r, 1 ± ε)·Â)] + c_v·E[(R̂ − V)²] − c_H·H`, so the shards' gradients sum
/// to the minibatch's.
pub fn loss_grad(
    p: &[f32],
    s: &Shard<'_>,
    c: LossCoefs,
    ws: &mut Workspace,
    grad: &mut [f32],
) -> ShardStats {
    assert_eq!(grad.len(), N_PARAMS, "gradient buffer of another network");
    let b = s.returns.len();
    forward(p, s.obs, ws);
    let (st, d_log_std) = head_loss_grad(
        &ws.mu[..b * A],
        &ws.v[..b],
        &p[LOG_STD..N_PARAMS],
        &s.targets(),
        c,
        &mut ws.dmu[..b * A],
        &mut ws.dv[..b],
    );
    grad[LOG_STD..N_PARAMS].copy_from_slice(&d_log_std);
    backward(p, s.obs, b, ws, grad);
    st
}

/// Back from `ws.dmu`, `ws.dv` through the heads and both trunks into `grad`.
fn backward(p: &[f32], x: &[f32], b: usize, ws: &mut Workspace, grad: &mut [f32]) {
    let (h1, h2) = (&ws.h1[..b * H2], &ws.h2[..b * H2]);
    let (d1, d2) = (&mut ws.d1[..b * H2], &mut ws.d2[..b * H2]);
    let (dmu, dv) = (&ws.dmu[..b * A], &ws.dv[..b]);
    // heads: ∂W = ∂outᵀ·h2, ∂b = Σ ∂out, ∂h2 = ∂out·W
    matmul(
        &mut grad[WACT..BACT],
        H,
        Mat::rows(dmu, b, A, A).t(),
        Mat::rows(h2, b, H, H2),
        false,
    );
    column_sums(&mut grad[BACT..WV], dmu, A, b);
    matmul(
        &mut grad[WV..BV],
        H,
        Mat::rows(dv, b, 1, 1).t(),
        Mat::rows(&h2[H..], b, H, H2),
        false,
    );
    column_sums(&mut grad[BV..LOG_STD], dv, 1, b);
    matmul(
        d2,
        H2,
        Mat::rows(dmu, b, A, A),
        Mat::rows(&p[WACT..BACT], A, H, H),
        false,
    );
    matmul(
        &mut d2[H..],
        H2,
        Mat::rows(dv, b, 1, 1),
        Mat::rows(&p[WV..BV], 1, H, H),
        false,
    );
    tanh_backward(d2, h2, H2, H2);
    column_sums(&mut grad[B2..WACT], d2, H2, b);
    for (w, off) in [(W2PI, 0), (W2VF, H)] {
        matmul(
            &mut grad[w..w + H * H],
            H,
            Mat::rows(&d2[off..], b, H, H2).t(),
            Mat::rows(&h1[off..], b, H, H2),
            false,
        );
        matmul(
            &mut d1[off..],
            H2,
            Mat::rows(&d2[off..], b, H, H2),
            Mat::rows(&p[w..w + H * H], H, H, H),
            false,
        );
    }
    tanh_backward(d1, h1, H2, H2);
    column_sums(&mut grad[B1..W2PI], d1, H2, b);
    matmul(
        &mut grad[W1..B1],
        IN,
        Mat::rows(d1, b, H2, H2).t(),
        Mat::rows(x, b, IN, IN),
        false,
    );
}

/// The fused MLP as a [`ShardGrad`].
#[derive(Clone, Debug, Default)]
pub struct FusedMlpGrad {
    ws: Workspace,
}

impl ShardGrad for FusedMlpGrad {
    fn n_params(&self) -> usize {
        N_PARAMS
    }

    fn loss_grad(
        &mut self,
        params: &[f32],
        shard: &Shard<'_>,
        coefs: LossCoefs,
        grad: &mut [f32],
    ) -> ShardStats {
        loss_grad(params, shard, coefs, &mut self.ws, grad)
    }
}
