//! The network a rollout samples from: the learner's parameters frozen for one update. With
//! `learner = "fused"` it is the fused forward pass (the function the update differentiates, so
//! the first epoch's ratios start at exactly 1 and MLP training stays bit-identical); with
//! `"burn"` the MLP still runs its fused pass and the other networks their burn module.

use crate::obs::ACTION_DIM;
use crate::obs::OBS_DIM;
use crate::rl::config::ppo::Learner;
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::ds_rnn::fused::{self as fused_ds_rnn, DsRnnParams, DsRnnWorkspace};
use crate::rl::networks::mlp::fused::{self as fused_mlp, Workspace};
use crate::rl::networks::network::Network;
use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::networks::sarl::fused::{self as fused_sarl, SarlParams, SarlWorkspace};
use burn::tensor::{Device, Tensor, TensorData};

/// μ and V of batches of normalised observations, for one update's rollout.
#[expect(
    clippy::large_enum_variant,
    reason = "two per update, built once each; a box would only add an indirection"
)]
pub enum RolloutNet {
    /// The fused MLP over flat parameters.
    Fused {
        /// Values per observation row.
        obs_dim: usize,
        /// The fused MLP's layout.
        params: Vec<f32>,
        /// Activations.
        ws: Workspace,
    },
    /// The fused SARL.
    FusedSarl {
        /// The layout's offsets.
        layers: SarlParams,
        /// Flat parameters.
        params: Vec<f32>,
        /// Activations.
        ws: SarlWorkspace,
    },
    /// The fused DS-RNN.
    FusedDsRnn {
        /// The layout's offsets.
        layers: DsRnnParams,
        /// Flat parameters.
        params: Vec<f32>,
        /// Activations.
        ws: DsRnnWorkspace,
    },
    /// A burn module.
    Module {
        /// The network.
        net: Network,
        /// Its device.
        device: Device,
        /// μ of the last batch `[B, 5]`.
        mu: Vec<f32>,
        /// V of the last batch `[B]`.
        v: Vec<f32>,
    },
}

impl RolloutNet {
    /// The rollout network of `params` in `layout` for `learner`.
    pub fn new(layout: &ParamOffsets, params: &[f32], learner: Learner, device: &Device) -> Self {
        match (layout.architecture(), learner) {
            (Architecture::Mlp, _) => Self::Fused {
                obs_dim: layout.obs_dim(),
                params: params.to_vec(),
                ws: Workspace::default(),
            },
            (Architecture::Sarl, Learner::Fused) => Self::FusedSarl {
                layers: SarlParams::of(layout),
                params: params.to_vec(),
                ws: SarlWorkspace::default(),
            },
            (Architecture::DsRnn, Learner::Fused) => Self::FusedDsRnn {
                layers: DsRnnParams::of(layout),
                params: params.to_vec(),
                ws: DsRnnWorkspace::default(),
            },
            // NOTE: the LSTM's rollout is `train::recurrent`'s (it carries the state); a
            // RolloutNet of it is stateless, each row the first step of an episode.
            (Architecture::Lstm, _) | (_, Learner::Burn) => Self::Module {
                net: layout.network_from_flat(params, device),
                device: device.clone(),
                mu: Vec::new(),
                v: Vec::new(),
            },
        }
    }

    /// μ `[B, 5]` and V `[B]` of `obs_n` `[B, obs_dim]` (row-major).
    pub fn forward(&mut self, obs_n: &[f32]) -> (&[f32], &[f32]) {
        let b = obs_n.len() / OBS_DIM;
        match self {
            Self::Fused {
                obs_dim,
                params,
                ws,
            } => {
                let b = obs_n.len() / *obs_dim;
                fused_mlp::forward(params, obs_n, ws);
                (&ws.mu[..b * ACTION_DIM], &ws.v[..b])
            }
            Self::FusedSarl { layers, params, ws } => {
                fused_sarl::forward(layers, params, obs_n, ws);
                (&ws.heads.mu[..b * ACTION_DIM], &ws.heads.v[..b])
            }
            Self::FusedDsRnn { layers, params, ws } => {
                fused_ds_rnn::forward(layers, params, obs_n, ws);
                (&ws.heads.mu[..b * ACTION_DIM], &ws.heads.v[..b])
            }
            Self::Module { net, device, mu, v } => {
                let dim = net.obs_dim();
                let x = Tensor::<2>::from_data(
                    TensorData::new(obs_n.to_vec(), [obs_n.len() / dim, dim]),
                    &*device,
                );
                let (m, val) = net.forward(x);
                *mu = m.into_data().try_to_vec::<f32>().unwrap_or_default();
                *v = val.into_data().try_to_vec::<f32>().unwrap_or_default();
                (&mu[..], &v[..])
            }
        }
    }
}
