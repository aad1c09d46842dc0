//! The actor-critic MLP of docs/reference-mode.md §10.1 (SB3 `ActorCriticPolicy`, `MlpPolicy` defaults) as a burn
//! module. Device-agnostic: burn 0.22 modules carry no backend type; the device picks Flex or
//! NdArray at run time.
//!
//! ```text
//! obs_n [B,115] ─┬─ pi: Linear(115,64) → tanh → Linear(64,64) → tanh → action_net(64,5) = μ
//!                └─ vf: Linear(115,64) → tanh → Linear(64,64) → tanh → value_net(64,1)  = V
//! log_std [5], state-independent;  π(a|s) = N(μ, diag(exp(log_std)²))
//! ```
//!
//! With a lidar the first layers read 115 + rays values ([`ActorCritic::with_input`]); the rest
//! is the same network, and the architecture name stays (`checkpoint.toml`'s `obs_dim` tells).

use crate::obs::ACTION_DIM;
use crate::obs::OBS_DIM;
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::sb3_layers::{
    expect_consumed, head_linears, put_actor_critic, take_linear, take_param,
};
use crate::rl::networks::state_dict::{StateDict, StateDictError};
use burn::module::{Module, Param};
use burn::nn::{Linear, LinearConfig};
use burn::tensor::{Device, Tensor};

/// Hidden width of both trunks.
pub const HIDDEN: usize = 64;
/// Name of this architecture in checkpoint metadata (any input width: `obs_dim` says which).
pub const ARCH: &str = Architecture::Mlp.name();

/// How the hidden activations compute tanh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Tanh {
    /// The backend's `tanh` (libm `tanhf` on CPU backends): used for inference and evaluation.
    Exact,
    /// `tanh(x) = 2·σ(2x) − 1` through the backend's sigmoid, whose forward uses `expf` and whose
    /// backward is native: the same function to a few f32 ulps, about 3× cheaper on CPU, where
    /// `tanhf` took 58 % of a PPO update (perf). Used for the PPO update.
    ViaSigmoid,
}

impl Tanh {
    /// Applies the activation.
    pub fn apply<const D: usize>(self, x: Tensor<D>) -> Tensor<D> {
        match self {
            Tanh::Exact => x.tanh(),
            Tanh::ViaSigmoid => burn::tensor::activation::sigmoid(x.mul_scalar(2.0))
                .mul_scalar(2.0)
                .sub_scalar(1.0),
        }
    }
}

/// Separate policy and value trunks with their heads and the free log-std.
#[derive(Module, Debug)]
pub struct ActorCritic {
    /// `mlp_extractor.policy_net.0`.
    pub pi1: Linear,
    /// `mlp_extractor.policy_net.2`.
    pub pi2: Linear,
    /// `action_net`.
    pub action: Linear,
    /// `mlp_extractor.value_net.0`.
    pub vf1: Linear,
    /// `mlp_extractor.value_net.2`.
    pub vf2: Linear,
    /// `value_net`.
    pub value: Linear,
    /// `log_std`.
    pub log_std: Param<Tensor<1>>,
}

impl ActorCritic {
    /// A randomly initialised network (burn's default init; training re-initialises
    /// orthogonally, docs/reference-mode.md §10.1).
    pub fn new(device: &Device) -> Self {
        Self::with_input(OBS_DIM, device)
    }

    /// [`ActorCritic::new`] reading `input` observation values (115 + lidar rays).
    pub fn with_input(input: usize, device: &Device) -> Self {
        let lin = |i, o| LinearConfig::new(i, o).init(device);
        Self {
            pi1: lin(input, HIDDEN),
            pi2: lin(HIDDEN, HIDDEN),
            action: lin(HIDDEN, ACTION_DIM),
            vf1: lin(input, HIDDEN),
            vf2: lin(HIDDEN, HIDDEN),
            value: lin(HIDDEN, 1),
            log_std: Param::from_tensor(Tensor::zeros([ACTION_DIM], device)),
        }
    }

    /// Observation values the network reads (burn's `Linear` weight is `[in, out]`).
    pub fn input(&self) -> usize {
        self.pi1.weight.dims()[0]
    }

    /// Action mean μ `[B, 5]` and value V `[B, 1]` of normalised observations `[B, in]`.
    pub fn forward(&self, obs_n: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        self.forward_with(obs_n, Tanh::Exact)
    }

    /// [`ActorCritic::forward`] with a choice of tanh implementation.
    pub fn forward_with(&self, obs_n: Tensor<2>, tanh: Tanh) -> (Tensor<2>, Tensor<2>) {
        let pi = tanh.apply(
            self.pi2
                .forward(tanh.apply(self.pi1.forward(obs_n.clone()))),
        ); // [B, 64]
        let vf = tanh.apply(self.vf2.forward(tanh.apply(self.vf1.forward(obs_n)))); // [B, 64]
        (self.action.forward(pi), self.value.forward(vf))
    }

    /// The layers with their SB3 names (`<name>.weight`, `<name>.bias`).
    pub fn linears(&self) -> Vec<(&'static str, &Linear)> {
        head_linears(
            [&self.pi1, &self.pi2],
            &self.action,
            [&self.vf1, &self.vf2],
            &self.value,
        )
    }

    /// The SB3 `MlpPolicy` state dict of this network (PyTorch layout), the inverse of
    /// [`ActorCritic::from_sb3_state_dict`].
    pub fn to_sb3_state_dict(&self) -> StateDict {
        let mut sd = StateDict::new();
        put_actor_critic(&mut sd, &[], &self.linears(), &self.log_std);
        sd
    }

    /// Builds the network from an SB3 `MlpPolicy` state dict (PyTorch layout, docs/reference-mode.md §13).
    ///
    /// # Errors
    /// A tensor is missing, has another shape, or the dict holds tensors of another
    /// architecture (SARL, DS-RNN, …).
    pub fn from_sb3_state_dict(sd: &StateDict, device: &Device) -> Result<Self, StateDictError> {
        Self::from_sb3_state_dict_with_input(sd, OBS_DIM, device)
    }

    /// [`ActorCritic::from_sb3_state_dict`] of a network reading `input` values.
    ///
    /// # Errors
    /// As [`ActorCritic::from_sb3_state_dict`].
    pub fn from_sb3_state_dict_with_input(
        sd: &StateDict,
        input: usize,
        device: &Device,
    ) -> Result<Self, StateDictError> {
        let mut sd = sd.clone();
        // PyTorch stores (out, in); burn's Linear holds (in, out): take_linear transposes.
        let mut lin = |prefix: &str, i: usize, o: usize| {
            take_linear(&mut sd, prefix, (i, o), true, ARCH, device)
        };
        let net = Self {
            pi1: lin("mlp_extractor.policy_net.0", input, HIDDEN)?,
            pi2: lin("mlp_extractor.policy_net.2", HIDDEN, HIDDEN)?,
            action: lin("action_net", HIDDEN, ACTION_DIM)?,
            vf1: lin("mlp_extractor.value_net.0", input, HIDDEN)?,
            vf2: lin("mlp_extractor.value_net.2", HIDDEN, HIDDEN)?,
            value: lin("value_net", HIDDEN, 1)?,
            log_std: take_param(&mut sd, "log_std", [ACTION_DIM], ARCH, device)?,
        };
        expect_consumed(sd, ARCH)?;
        Ok(net)
    }
}
