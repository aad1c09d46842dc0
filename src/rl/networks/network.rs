//! The networks a checkpoint can hold, behind one interface: the MLP (docs/reference-mode.md §10.1), SARL
//! (§11.3), DS-RNN (§11.4) and LSTM-RL (§11.5, recurrent: [`Network::forward`] is its first
//! step of an episode; evaluation carries its state in [`crate::rl::networks::lstm::module::LstmActor`]). All
//! read the same normalised 115-d observation (the MLP also 115 + lidar rays) and give an
//! action mean μ `[B,5]` and a value V `[B,1]`; the architecture name in `checkpoint.toml`
//! says which one a folder holds.

use super::architecture::Architecture;
use crate::obs::ACTION_DIM;
use crate::obs::OBS_DIM;
use crate::rl::networks::ds_rnn::module::DsRnn;
use crate::rl::networks::lstm::module::LstmNet;
use crate::rl::networks::mlp::module::ActorCritic;
use crate::rl::networks::sarl::module::Sarl;
use crate::rl::networks::state_dict::{StateDict, StateDictError};
use burn::module::{Module, ModuleMapper};
use burn::store::{ApplyResult, ModuleSnapshot, ModuleStore};
use burn::tensor::{Device, Tensor, TensorData};

/// One of the actor-critic networks.
#[derive(Clone, Debug)]
#[expect(
    clippy::large_enum_variant,
    reason = "one network per checkpoint or policy; a box would only add an indirection"
)]
pub enum Network {
    /// docs/reference-mode.md §10.1.
    Mlp(ActorCritic),
    /// docs/reference-mode.md §11.3.
    Sarl(Sarl),
    /// docs/reference-mode.md §11.4.
    DsRnn(DsRnn),
    /// docs/reference-mode.md §11.5.
    Lstm(LstmNet),
}

impl Network {
    /// A randomly initialised network of `arch` (burn's default init), e.g. to load into.
    pub fn new(arch: Architecture, device: &Device) -> Self {
        match arch {
            Architecture::Mlp => Self::Mlp(ActorCritic::new(device)),
            Architecture::Sarl => Self::Sarl(Sarl::new(device)),
            Architecture::DsRnn => Self::DsRnn(DsRnn::new(device)),
            Architecture::Lstm => Self::Lstm(LstmNet::new(device)),
        }
    }

    /// A randomly initialised network of `arch` reading `obs_dim` observation values: the MLP
    /// and the LSTM read any width (115 + lidar rays), SARL and DS-RNN the paper's 115 only.
    ///
    /// # Errors
    /// Another width than 115 for SARL or DS-RNN (the message names both).
    pub fn with_obs_dim(
        arch: Architecture,
        obs_dim: usize,
        device: &Device,
    ) -> Result<Self, String> {
        match arch {
            Architecture::Mlp => Ok(Self::Mlp(ActorCritic::with_input(obs_dim, device))),
            Architecture::Lstm => Ok(Self::Lstm(LstmNet::with_input(obs_dim, device))),
            _ if obs_dim == OBS_DIM => Ok(Self::new(arch, device)),
            _ => Err(format!(
                "{arch} reads the paper's {OBS_DIM} observation values, not {obs_dim} (only the MLP and the LSTM read a lidar)"
            )),
        }
    }

    /// Observation values the network reads.
    pub fn obs_dim(&self) -> usize {
        match self {
            Self::Mlp(n) => n.input(),
            Self::Lstm(n) => n.offsets().dims.input,
            Self::Sarl(_) | Self::DsRnn(_) => OBS_DIM,
        }
    }

    /// Which network this is.
    pub fn architecture(&self) -> Architecture {
        match self {
            Self::Mlp(_) => Architecture::Mlp,
            Self::Sarl(_) => Architecture::Sarl,
            Self::DsRnn(_) => Architecture::DsRnn,
            Self::Lstm(_) => Architecture::Lstm,
        }
    }

    /// Action mean μ `[B, 5]` and value V `[B, 1]` of normalised observations
    /// `[B, obs_dim]`.
    pub fn forward(&self, obs_n: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        match self {
            Self::Mlp(n) => n.forward(obs_n),
            Self::Sarl(n) => n.forward(obs_n),
            Self::DsRnn(n) => n.forward(obs_n),
            Self::Lstm(n) => n.forward(obs_n),
        }
    }

    /// Deterministic actions `clip(μ, −1, 1)` for a batch of normalised observations
    /// (row-major `[B, obs_dim]`), as SB3's `predict(deterministic=True)` sends them.
    pub fn deterministic_actions(&self, obs_n: &[f32], device: &Device) -> Vec<[f32; ACTION_DIM]> {
        let dim = self.obs_dim();
        let b = obs_n.len() / dim;
        let x = Tensor::<2>::from_data(TensorData::new(obs_n.to_vec(), [b, dim]), device);
        let (mu, _) = self.forward(x);
        let flat: Vec<f32> = mu.into_data().try_to_vec::<f32>().unwrap_or_default();
        flat.chunks_exact(ACTION_DIM)
            .map(|c| std::array::from_fn(|k| c[k].clamp(-1.0, 1.0)))
            .collect()
    }

    /// The network's SB3 state dict (the authors' names and PyTorch layout).
    pub fn to_sb3_state_dict(&self) -> StateDict {
        match self {
            Self::Mlp(n) => n.to_sb3_state_dict(),
            Self::Sarl(n) => n.to_sb3_state_dict(),
            Self::DsRnn(n) => n.to_sb3_state_dict(),
            Self::Lstm(n) => n.to_sb3_state_dict(),
        }
    }

    /// Builds an `arch` network from an SB3 state dict.
    ///
    /// # Errors
    /// The tensors do not fit `arch` (the message names the tensor).
    pub fn from_sb3_state_dict(
        arch: Architecture,
        sd: &StateDict,
        device: &Device,
    ) -> Result<Self, StateDictError> {
        Ok(match arch {
            Architecture::Mlp => Self::Mlp(ActorCritic::from_sb3_state_dict(sd, device)?),
            Architecture::Sarl => Self::Sarl(Sarl::from_sb3_state_dict(sd, device)?),
            Architecture::DsRnn => Self::DsRnn(DsRnn::from_sb3_state_dict(sd, device)?),
            Architecture::Lstm => Self::Lstm(LstmNet::from_sb3_state_dict(sd, device)?),
        })
    }

    /// The state-independent log σ `[5]`.
    pub fn log_std(&self) -> Tensor<1> {
        match self {
            Self::Mlp(n) => n.log_std.val(),
            Self::Sarl(n) => n.log_std.val(),
            Self::DsRnn(n) => n.log_std.val(),
            Self::Lstm(n) => n.tensors().log_std.val(),
        }
    }

    /// Maps every parameter tensor (burn's [`ModuleMapper`]), e.g. to gradients.
    pub fn map_params<M: ModuleMapper>(self, mapper: &mut M) -> Self {
        match self {
            Self::Mlp(n) => Self::Mlp(n.map(mapper)),
            Self::Sarl(n) => Self::Sarl(n.map(mapper)),
            Self::DsRnn(n) => Self::DsRnn(n.map(mapper)),
            Self::Lstm(n) => Self::Lstm(n.map(mapper)),
        }
    }

    /// The network with autodiff and training state enabled (burn's [`Module::train`]).
    pub fn train(self) -> Self {
        match self {
            Self::Mlp(n) => Self::Mlp(n.train()),
            Self::Sarl(n) => Self::Sarl(n.train()),
            Self::DsRnn(n) => Self::DsRnn(n.train()),
            // NOTE: the LSTM computes on its flat vector (recurrent_update differentiates by
            // hand); burn's autodiff never sees it.
            Self::Lstm(n) => Self::Lstm(n),
        }
    }

    /// The MLP, if this is one.
    pub fn into_mlp(self) -> Option<ActorCritic> {
        match self {
            Self::Mlp(n) => Some(n),
            _ => None,
        }
    }

    /// Writes the module's tensors into a burn store (the variant's own paths, so an MLP
    /// folder is the same as before the enum existed).
    ///
    /// # Errors
    /// The store fails.
    pub fn save_into<P: ModuleStore>(&self, store: &mut P) -> Result<(), P::Error> {
        match self {
            Self::Mlp(n) => n.save_into(store),
            Self::Sarl(n) => n.save_into(store),
            Self::DsRnn(n) => n.save_into(store),
            Self::Lstm(n) => n.save_into(store),
        }
    }

    /// Loads the module's tensors from a burn store.
    ///
    /// # Errors
    /// The store fails or does not fit.
    pub fn load_from<P: ModuleStore>(&mut self, store: &mut P) -> Result<ApplyResult, P::Error> {
        match self {
            Self::Mlp(n) => n.load_from(store),
            Self::Sarl(n) => n.load_from(store),
            Self::DsRnn(n) => n.load_from(store),
            Self::Lstm(n) => n.load_from(store),
        }
    }
}

impl From<ActorCritic> for Network {
    fn from(n: ActorCritic) -> Self {
        Self::Mlp(n)
    }
}
