//! The actor-critic networks: each in its folder with its burn module and its hand-written
//! forward and backward passes (`mlp`, `sarl`, `ds_rnn`, `lstm`), what they share (named
//! tensors in PyTorch layout, SB3's layer names, the observation split, the fused layers), and
//! the two views of a network the rest of `rl` works with: [`Network`], the enum a checkpoint
//! holds, and [`ParamOffsets`], its flat parameter vector.
//!
//! Bottom to top: `state_dict` → `sb3_layers`, `obs_split`, `device`, `architecture` → `mlp`
//! → `param_offsets` → `fused_layers` → `sarl`, `ds_rnn`, `lstm` → `network` →
//! `flat_network`.

pub mod architecture;
pub mod device;
pub mod ds_rnn;
pub mod flat_network;
pub mod fused_layers;
pub mod lstm;
pub mod mlp;
pub mod network;
pub mod obs_split;
pub mod param_offsets;
pub mod sarl;
pub mod sb3_layers;
pub mod state_dict;

pub use architecture::{Architecture, SB3_ACTOR_CRITIC, SB3_RECURRENT};
pub use device::DeviceKind;
pub use mlp::ActorCritic;
pub use network::Network;
pub use param_offsets::ParamOffsets;
pub use state_dict::{NamedTensor, StateDict, StateDictError};
