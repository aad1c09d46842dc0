//! A network and its flat parameter vector: the [`ParamOffsets`] of each architecture, read off
//! a freshly built network of it, and the conversions between a [`Network`] and its flat
//! parameters. (The layout itself, which the fused passes read, is in `param_offsets`.)

use super::architecture::Architecture;
use super::mlp::{ActorCritic, MlpShape};
use super::network::Network;
use super::param_offsets::ParamOffsets;
use super::sarl;
use burn::tensor::Device;

/// Tensors of `arch` that are not trained (SARL's `hard_mask`): kept aside by the layout and
/// put back into every rebuilt state dict.
fn buffers(arch: Architecture) -> &'static [&'static str] {
    match arch {
        Architecture::Sarl => &sarl::BUFFERS,
        Architecture::Mlp | Architecture::DsRnn | Architecture::Lstm => &[],
    }
}

impl ParamOffsets {
    /// The layout of `arch` reading the paper's 115 values, read off a freshly built network's
    /// state dict.
    pub fn of(arch: Architecture) -> Self {
        if arch == Architecture::Mlp {
            return Self::mlp(MlpShape::PAPER);
        }
        let template = Network::new(arch, &Device::flex()).to_sb3_state_dict();
        Self::from_template(arch, template, buffers(arch))
    }

    /// The layout of `net` (an MLP's input width included).
    pub fn of_network(net: &Network) -> Self {
        match net.architecture() {
            Architecture::Mlp => Self::mlp(MlpShape::new(net.obs_dim())),
            arch => Self::of(arch),
        }
    }

    /// The flat parameters of a network of this architecture.
    ///
    /// # Panics
    /// `net` is another architecture (a bug in the caller).
    pub fn flat_from_network(&self, net: &Network) -> Vec<f32> {
        assert_eq!(
            net.architecture(),
            self.architecture(),
            "network of another layout"
        );
        self.gather(&net.to_sb3_state_dict())
    }

    /// The network of flat parameters on `device`.
    pub fn network_from_flat(&self, flat: &[f32], device: &Device) -> Network {
        let sd = self.state_dict_from_flat(flat);
        match self.architecture() {
            Architecture::Mlp => {
                ActorCritic::from_sb3_state_dict_with_input(&sd, self.obs_dim(), device)
                    .map(Network::Mlp)
            }
            arch => Network::from_sb3_state_dict(arch, &sd, device),
        }
        .expect("invariant: the layout's state dict fits its network")
    }
}
