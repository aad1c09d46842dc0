//! The actor-critic MLP of docs/reference-mode.md §10.1 over one flat parameter vector, with its forward pass and
//! the PPO loss's backward pass written out by hand: few, large matrix products (the two first
//! layers as one `[B, in]·[in, 128]` product), fused bias + tanh, and no allocation after
//! the workspace is sized. Mathematically the same network and loss as
//! [`ActorCritic`](crate::rl::networks::mlp::module::ActorCritic) with [`ppo_losses`](crate::rl::ppo::update::ppo_losses); the
//! burn version is the oracle of the gradient test.
//!
//! ```text
//! x [B,in] ─ W1 [128,in] (rows 0..64: pi.0, 64..128: vf.0) → tanh → h1 [B,128]
//! h1[:, :64] ─ W2pi → tanh → h2[:, :64] ─ action_net → μ [B,5]
//! h1[:, 64:] ─ W2vf → tanh → h2[:, 64:] ─ value_net  → V [B]
//! ```
//!
//! The input width `in` is the paper's 115, or 115 + rays with a lidar ([`MlpShape`]). It is a
//! run-time value: the products go through `gemm` with run-time sizes either way, so only the
//! offsets below are computed instead of constant (the 115 constants stay for the paper's net).

use crate::obs::ACTION_DIM as A;
use crate::obs::OBS_DIM;
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::fused_grad::FusedGrad;
use crate::rl::loss::head_grad::head_loss_grad;
use crate::rl::loss::shard::Shard;
use crate::rl::networks::mlp::module::{ARCH, HIDDEN as H};
use crate::rl::networks::state_dict::{NamedTensor, StateDict, StateDictError, take};
use crate::rl::ops::kernels::{Mat, add_bias, bias_tanh, column_sums, matmul, tanh_backward};

/// Width of both trunks side by side.
const H2: usize = 2 * H;
/// Parameters that do not depend on the input width: everything after `W1`.
const FIXED_PARAMS: usize = H2 + 2 * H * H + H2 + A * H + A + H + 1 + A;

/// Where each tensor of an MLP with `input` inputs lives in the flat vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MlpShape {
    /// Observation values the network reads (115, plus one per lidar ray).
    pub input: usize,
}

impl MlpShape {
    /// The paper's network: 115 inputs.
    pub const PAPER: Self = Self::new(OBS_DIM);

    /// The layout of an MLP reading `input` values.
    pub const fn new(input: usize) -> Self {
        Self { input }
    }

    /// The shape whose flat vector has `n` parameters (the count fixes the input width).
    pub const fn of_params(n: usize) -> Option<Self> {
        if n <= FIXED_PARAMS || !(n - FIXED_PARAMS).is_multiple_of(H2) {
            return None;
        }
        Some(Self::new((n - FIXED_PARAMS) / H2))
    }

    /// `[128, in]`: `mlp_extractor.policy_net.0.weight` over `mlp_extractor.value_net.0.weight`.
    pub const fn w1(self) -> usize {
        0
    }
    /// `[128]`: the two first-layer biases.
    pub const fn b1(self) -> usize {
        H2 * self.input
    }
    /// `[64, 64]`: `mlp_extractor.policy_net.2.weight`.
    pub const fn w2pi(self) -> usize {
        self.b1() + H2
    }
    /// `[64, 64]`: `mlp_extractor.value_net.2.weight`.
    pub const fn w2vf(self) -> usize {
        self.w2pi() + H * H
    }
    /// `[128]`: the two second-layer biases.
    pub const fn b2(self) -> usize {
        self.w2vf() + H * H
    }
    /// `[5, 64]`: `action_net.weight`.
    pub const fn wact(self) -> usize {
        self.b2() + H2
    }
    /// `[5]`: `action_net.bias`.
    pub const fn bact(self) -> usize {
        self.wact() + A * H
    }
    /// `[1, 64]`: `value_net.weight`.
    pub const fn wv(self) -> usize {
        self.bact() + A
    }
    /// `[1]`: `value_net.bias`.
    pub const fn bv(self) -> usize {
        self.wv() + H
    }
    /// `[5]`: `log_std`.
    pub const fn log_std(self) -> usize {
        self.bv() + 1
    }
    /// Parameters in all.
    pub const fn n_params(self) -> usize {
        self.log_std() + A
    }

    /// FLOPs of one sample's forward pass (multiply-adds count 2).
    pub const fn forward_flops(self) -> usize {
        2 * (self.input * H2 + 2 * H * H + H * (A + 1))
    }

    /// FLOPs of one training sample: forward, then backward to every weight (no input gradient).
    pub const fn train_flops(self) -> usize {
        self.forward_flops() + 2 * (self.input * H2 + 4 * H * H + 2 * H * (A + 1))
    }

    /// Each SB3 tensor: (name, [rows, cols] with cols = 1 for a vector, offset).
    fn tensors(self) -> [(&'static str, [usize; 2], usize); 13] {
        let i = self.input;
        [
            ("mlp_extractor.policy_net.0.weight", [H, i], self.w1()),
            (
                "mlp_extractor.value_net.0.weight",
                [H, i],
                self.w1() + H * i,
            ),
            ("mlp_extractor.policy_net.0.bias", [H, 1], self.b1()),
            ("mlp_extractor.value_net.0.bias", [H, 1], self.b1() + H),
            ("mlp_extractor.policy_net.2.weight", [H, H], self.w2pi()),
            ("mlp_extractor.value_net.2.weight", [H, H], self.w2vf()),
            ("mlp_extractor.policy_net.2.bias", [H, 1], self.b2()),
            ("mlp_extractor.value_net.2.bias", [H, 1], self.b2() + H),
            ("action_net.weight", [A, H], self.wact()),
            ("action_net.bias", [A, 1], self.bact()),
            ("value_net.weight", [1, H], self.wv()),
            ("value_net.bias", [1, 1], self.bv()),
            ("log_std", [A, 1], self.log_std()),
        ]
    }

    /// The flat parameters of an SB3 `MlpPolicy` state dict (PyTorch layout) of this width.
    ///
    /// # Errors
    /// A tensor is missing, has another shape, or the dict holds other tensors.
    pub fn flat_from_state_dict(self, sd: &StateDict) -> Result<Vec<f32>, StateDictError> {
        let mut sd = sd.clone();
        let mut flat = vec![0.0; self.n_params()];
        for (name, s, at) in self.tensors() {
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
    pub fn tensor_ranges(self) -> impl Iterator<Item = (&'static str, std::ops::Range<usize>)> {
        self.tensors()
            .into_iter()
            .map(|(name, s, at)| (name, at..at + s[0] * s[1]))
    }
}

/// The shape of a flat vector, which its length fixes.
///
/// # Panics
/// `p` is not the flat vector of an MLP (a bug in the caller).
fn shape_of(p: &[f32]) -> MlpShape {
    MlpShape::of_params(p.len()).expect("not the flat MLP")
}

/// `[128, 115]`: `mlp_extractor.policy_net.0.weight` over `mlp_extractor.value_net.0.weight`.
pub const W1: usize = MlpShape::PAPER.w1();
/// `[128]`: the two first-layer biases.
pub const B1: usize = MlpShape::PAPER.b1();
/// `[64, 64]`: `mlp_extractor.policy_net.2.weight`.
pub const W2PI: usize = MlpShape::PAPER.w2pi();
/// `[64, 64]`: `mlp_extractor.value_net.2.weight`.
pub const W2VF: usize = MlpShape::PAPER.w2vf();
/// `[128]`: the two second-layer biases.
pub const B2: usize = MlpShape::PAPER.b2();
/// `[5, 64]`: `action_net.weight`.
pub const WACT: usize = MlpShape::PAPER.wact();
/// `[5]`: `action_net.bias`.
pub const BACT: usize = MlpShape::PAPER.bact();
/// `[1, 64]`: `value_net.weight`.
pub const WV: usize = MlpShape::PAPER.wv();
/// `[1]`: `value_net.bias`.
pub const BV: usize = MlpShape::PAPER.bv();
/// `[5]`: `log_std`.
pub const LOG_STD: usize = MlpShape::PAPER.log_std();
/// Parameters in all (the paper's 115 inputs).
pub const N_PARAMS: usize = MlpShape::PAPER.n_params();

/// FLOPs of one sample's forward pass of the paper's network (multiply-adds count 2).
pub const FORWARD_FLOPS: usize = MlpShape::PAPER.forward_flops();
/// FLOPs of one training sample of the paper's network.
pub const TRAIN_FLOPS: usize = MlpShape::PAPER.train_flops();

fn shape(s: [usize; 2]) -> Vec<usize> {
    if s[1] == 1 { vec![s[0]] } else { s.to_vec() }
}

/// The flat parameters of the paper's SB3 `MlpPolicy` state dict (PyTorch layout, 115 inputs).
///
/// # Errors
/// A tensor is missing, has another shape, or the dict holds other tensors.
pub fn flat_from_state_dict(sd: &StateDict) -> Result<Vec<f32>, StateDictError> {
    MlpShape::PAPER.flat_from_state_dict(sd)
}

/// Each SB3 tensor's name and range in the paper's flat vector.
pub fn tensor_ranges() -> impl Iterator<Item = (&'static str, std::ops::Range<usize>)> {
    MlpShape::PAPER.tensor_ranges()
}

/// The SB3 state dict of flat parameters (any input width: the length tells).
pub fn state_dict_from_flat(flat: &[f32]) -> StateDict {
    shape_of(flat)
        .tensors()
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

/// μ `[B, 5]` and V `[B]` of normalised observations `x` `[B, in]` (into `ws.mu`, `ws.v`); the
/// width `in` is the one of the flat parameters `p` ([`MlpShape::of_params`]).
pub fn forward(p: &[f32], x: &[f32], ws: &mut Workspace) {
    let o = shape_of(p);
    debug_assert!(x.len().is_multiple_of(o.input), "rows of another width");
    let b = x.len() / o.input;
    ws.reserve(b);
    let (h1, h2) = (&mut ws.h1[..b * H2], &mut ws.h2[..b * H2]);
    matmul(
        h1,
        H2,
        Mat::rows(x, b, o.input, o.input),
        Mat::rows(&p[o.w1()..o.b1()], H2, o.input, o.input).t(),
        false,
    );
    bias_tanh(h1, H2, &p[o.b1()..o.w2pi()]);
    for (w, off) in [(o.w2pi(), 0), (o.w2vf(), H)] {
        matmul(
            &mut h2[off..],
            H2,
            Mat::rows(&h1[off..], b, H, H2),
            Mat::rows(&p[w..w + H * H], H, H, H).t(),
            false,
        );
    }
    bias_tanh(h2, H2, &p[o.b2()..o.wact()]);
    let (mu, v) = (&mut ws.mu[..b * A], &mut ws.v[..b]);
    matmul(
        mu,
        A,
        Mat::rows(h2, b, H, H2),
        Mat::rows(&p[o.wact()..o.bact()], A, H, H).t(),
        false,
    );
    add_bias(mu, A, &p[o.bact()..o.wv()]);
    matmul(
        v,
        1,
        Mat::rows(&h2[H..], b, H, H2),
        Mat::rows(&p[o.wv()..o.bv()], 1, H, H).t(),
        false,
    );
    add_bias(v, 1, &p[o.bv()..o.log_std()]);
}

/// The PPO loss of one shard [PPO-4…PPO-9] and its gradient with respect to every parameter
/// (written to `grad`, `[N]`, the length of `p`). The loss is the shard's share of
/// `−E[min(r·Â, clip(r, 1 ± ε)·Â)] + c_v·E[(R̂ − V)²] − c_H·H`, so the shards' gradients sum
/// to the minibatch's.
pub fn loss_grad(
    p: &[f32],
    s: &Shard<'_>,
    c: LossCoefs,
    ws: &mut Workspace,
    grad: &mut [f32],
) -> ShardStats {
    let o = shape_of(p);
    assert_eq!(
        grad.len(),
        o.n_params(),
        "gradient buffer of another network"
    );
    let b = s.returns.len();
    forward(p, s.obs, ws);
    let (st, d_log_std) = head_loss_grad(
        &ws.mu[..b * A],
        &ws.v[..b],
        &p[o.log_std()..o.n_params()],
        &s.targets(),
        c,
        &mut ws.dmu[..b * A],
        &mut ws.dv[..b],
    );
    grad[o.log_std()..o.n_params()].copy_from_slice(&d_log_std);
    backward(p, s.obs, b, ws, grad);
    st
}

/// Back from `ws.dmu`, `ws.dv` through the heads and both trunks into `grad`.
fn backward(p: &[f32], x: &[f32], b: usize, ws: &mut Workspace, grad: &mut [f32]) {
    let o = shape_of(p);
    let (h1, h2) = (&ws.h1[..b * H2], &ws.h2[..b * H2]);
    let (d1, d2) = (&mut ws.d1[..b * H2], &mut ws.d2[..b * H2]);
    let (dmu, dv) = (&ws.dmu[..b * A], &ws.dv[..b]);
    // heads: ∂W = ∂outᵀ·h2, ∂b = Σ ∂out, ∂h2 = ∂out·W
    matmul(
        &mut grad[o.wact()..o.bact()],
        H,
        Mat::rows(dmu, b, A, A).t(),
        Mat::rows(h2, b, H, H2),
        false,
    );
    column_sums(&mut grad[o.bact()..o.wv()], dmu, A, b);
    matmul(
        &mut grad[o.wv()..o.bv()],
        H,
        Mat::rows(dv, b, 1, 1).t(),
        Mat::rows(&h2[H..], b, H, H2),
        false,
    );
    column_sums(&mut grad[o.bv()..o.log_std()], dv, 1, b);
    matmul(
        d2,
        H2,
        Mat::rows(dmu, b, A, A),
        Mat::rows(&p[o.wact()..o.bact()], A, H, H),
        false,
    );
    matmul(
        &mut d2[H..],
        H2,
        Mat::rows(dv, b, 1, 1),
        Mat::rows(&p[o.wv()..o.bv()], 1, H, H),
        false,
    );
    tanh_backward(d2, h2, H2, H2);
    column_sums(&mut grad[o.b2()..o.wact()], d2, H2, b);
    for (w, off) in [(o.w2pi(), 0), (o.w2vf(), H)] {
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
    column_sums(&mut grad[o.b1()..o.w2pi()], d1, H2, b);
    matmul(
        &mut grad[o.w1()..o.b1()],
        o.input,
        Mat::rows(d1, b, H2, H2).t(),
        Mat::rows(x, b, o.input, o.input),
        false,
    );
}

/// The fused MLP of `shape` as a [`ShardGrad`](crate::rl::loss::shard::ShardGrad).
pub fn learner(shape: MlpShape) -> FusedGrad<MlpShape, Workspace> {
    FusedGrad::new(shape, shape.n_params(), |_, p, s, c, ws, grad| {
        loss_grad(p, s, c, ws, grad)
    })
}
