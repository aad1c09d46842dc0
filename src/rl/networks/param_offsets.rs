//! Where each trainable tensor of a network lives in one flat `f32` vector, the form Adam, the
//! gradient shards and `adam.bin` work on.
//!
//! - MLP: the fused learner's layout ([`crate::rl::networks::mlp::fused`]), unchanged, so MLP training and
//!   its resumed runs stay bit-identical; its first layer is as wide as the observation (115,
//!   or 115 + rays with a lidar).
//! - SARL, DS-RNN: the SB3 state dict in its name order (`BTreeMap`, PyTorch layout), without
//!   the `pi_`/`vf_features_extractor` aliases (one shared extractor) and without buffers
//!   (SARL's `hard_mask`), which are kept aside and put back when a network is rebuilt.

use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::mlp::fused::{self as fused_mlp, MlpShape};
use crate::rl::networks::sb3_layers::{EXTRACTOR_ALIASES, put_extractor_aliases};
use crate::rl::networks::state_dict::{NamedTensor, StateDict, StateDictError, take};
use std::ops::Range;

/// One tensor of the layout.
#[derive(Clone, Debug)]
struct Slot {
    name: String,
    shape: Vec<usize>,
    at: usize,
}

/// The flat parameter layout of one architecture.
#[derive(Clone, Debug)]
pub struct ParamOffsets {
    arch: Architecture,
    /// The MLP's layout (the paper's for the other networks, which read 115 values only).
    mlp: MlpShape,
    /// Empty for the MLP (its layout is the fused MLP's, [`MlpShape`]).
    slots: Vec<Slot>,
    /// Buffers, put back into every rebuilt state dict.
    fixed: StateDict,
    n: usize,
}

fn is_alias(name: &str) -> bool {
    EXTRACTOR_ALIASES.iter().any(|a| name.starts_with(a))
}

impl ParamOffsets {
    /// The layout of `arch` read off `template`, a freshly built network's state dict, with
    /// `buffers` (tensors that are not trained) kept aside ([`ParamOffsets::of`] passes them).
    pub fn from_template(arch: Architecture, template: StateDict, buffers: &[&str]) -> Self {
        let mut slots = Vec::new();
        let mut fixed = StateDict::new();
        let mut n = 0;
        for (name, t) in template {
            if is_alias(&name) {
                continue;
            }
            if buffers.contains(&name.as_str()) {
                fixed.insert(name, t);
                continue;
            }
            let len = t.values.len();
            slots.push(Slot {
                name,
                shape: t.shape,
                at: n,
            });
            n += len;
        }
        Self {
            arch,
            mlp: MlpShape::PAPER,
            slots,
            fixed,
            n,
        }
    }

    /// The layout of an MLP of `shape`.
    pub fn mlp(shape: MlpShape) -> Self {
        Self {
            arch: Architecture::Mlp,
            mlp: shape,
            slots: Vec::new(),
            fixed: StateDict::new(),
            n: shape.n_params(),
        }
    }

    /// Observation values the network reads.
    pub fn obs_dim(&self) -> usize {
        self.mlp.input
    }

    /// The MLP's layout, if this is the MLP.
    pub fn mlp_shape(&self) -> Option<MlpShape> {
        (self.arch == Architecture::Mlp).then_some(self.mlp)
    }

    /// The architecture.
    pub fn architecture(&self) -> Architecture {
        self.arch
    }

    /// Trainable parameters.
    pub fn n_params(&self) -> usize {
        self.n
    }

    /// Where `log_std` is.
    pub fn log_std(&self) -> Range<usize> {
        if self.arch == Architecture::Mlp {
            return self.mlp.log_std()..self.mlp.n_params();
        }
        self.range("log_std")
            .expect("invariant: every network has a log_std")
    }

    /// Where the tensor `name` (SB3 name) is, if it is trainable.
    pub fn range(&self, name: &str) -> Option<Range<usize>> {
        self.slots
            .iter()
            .find(|s| s.name == name)
            .map(|s| s.at..s.at + s.shape.iter().product::<usize>())
    }

    /// The trainable tensors' SB3 names and ranges, in layout order (empty for the MLP).
    pub fn tensors(&self) -> impl Iterator<Item = (&str, Range<usize>)> {
        self.slots.iter().map(|s| {
            (
                s.name.as_str(),
                s.at..s.at + s.shape.iter().product::<usize>(),
            )
        })
    }

    /// The flat parameters of a state dict of this architecture (aliases, if present, must be
    /// equal and are dropped; buffers are ignored).
    ///
    /// # Errors
    /// A tensor is missing, has another shape or holds a non-finite value.
    pub fn flat_from_state_dict(&self, sd: &StateDict) -> Result<Vec<f32>, StateDictError> {
        if self.arch == Architecture::Mlp {
            return self.mlp.flat_from_state_dict(sd);
        }
        let mut sd = sd.clone();
        let mut flat = vec![0.0; self.n];
        for s in &self.slots {
            let t = take(&mut sd, &s.name, &s.shape, self.arch.name())?;
            flat[s.at..s.at + t.values.len()].copy_from_slice(&t.values);
        }
        Ok(flat)
    }

    /// The SB3 state dict (aliases and buffers included) of flat parameters.
    pub fn state_dict_from_flat(&self, flat: &[f32]) -> StateDict {
        assert_eq!(flat.len(), self.n, "flat vector of another layout");
        if self.arch == Architecture::Mlp {
            return fused_mlp::state_dict_from_flat(flat);
        }
        let mut sd = self.fixed.clone();
        for s in &self.slots {
            let len: usize = s.shape.iter().product();
            sd.insert(
                s.name.clone(),
                NamedTensor {
                    shape: s.shape.clone(),
                    values: flat[s.at..s.at + len].to_vec(),
                },
            );
        }
        put_extractor_aliases(&mut sd);
        sd
    }

    /// Copies the trainable tensors of `sd` (names and shapes of this layout, any values,
    /// NaN included: gradients) into a flat vector.
    ///
    /// # Panics
    /// A tensor of the layout is missing or has another size (a bug in the caller).
    pub fn gather(&self, sd: &StateDict) -> Vec<f32> {
        let mut flat = vec![0.0; self.n];
        if self.arch == Architecture::Mlp {
            for (name, range) in self.mlp.tensor_ranges() {
                flat[range].copy_from_slice(&sd[name].values);
            }
            return flat;
        }
        for s in &self.slots {
            let t = &sd[&s.name];
            flat[s.at..s.at + t.values.len()].copy_from_slice(&t.values);
        }
        flat
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::networks::network::Network;
    use burn::tensor::Device;

    #[test]
    fn layouts_count_the_trainable_parameters() {
        // docs/reference-mode.md §11.4: DS-RNN has 84 939 parameters.
        assert_eq!(ParamOffsets::of(Architecture::DsRnn).n_params(), 84_939);
        let sarl = ParamOffsets::of(Architecture::Sarl);
        assert!(sarl.range("features_extractor.hard_mask").is_none());
        assert!(sarl.range("pi_features_extractor.W_a.weight").is_none());
        assert_eq!(
            ParamOffsets::of(Architecture::Mlp).n_params(),
            fused_mlp::N_PARAMS
        );
    }

    #[test]
    fn a_lidar_mlp_round_trips_at_its_width() {
        let device = Device::flex();
        let net = Network::with_obs_dim(Architecture::Mlp, 147, &device).unwrap();
        let layout = ParamOffsets::of_network(&net);
        assert_eq!(layout.obs_dim(), 147);
        // only the first layers grow: 128 more weights per ray
        assert_eq!(layout.n_params(), fused_mlp::N_PARAMS + 128 * 32);
        let flat = layout.flat_from_network(&net);
        assert_eq!(MlpShape::of_params(flat.len()), Some(MlpShape::new(147)));
        let back = layout.network_from_flat(&flat, &device);
        assert_eq!(back.obs_dim(), 147);
        assert!(back.to_sb3_state_dict() == net.to_sb3_state_dict());
        assert_eq!(
            layout
                .flat_from_state_dict(&net.to_sb3_state_dict())
                .unwrap(),
            flat
        );
        // the paper's 115-wide dict does not fit a 147-wide layout
        let paper = Network::new(Architecture::Mlp, &device).to_sb3_state_dict();
        assert!(layout.flat_from_state_dict(&paper).is_err());
        assert!(Network::with_obs_dim(Architecture::Sarl, 147, &device).is_err());
        assert_eq!(MlpShape::of_params(fused_mlp::N_PARAMS + 1), None);
    }

    #[test]
    fn flat_round_trips_every_network() {
        let device = Device::flex();
        for arch in Architecture::ALL {
            let layout = ParamOffsets::of(arch);
            let net = Network::new(arch, &device);
            let flat = layout.flat_from_network(&net);
            assert_eq!(flat.len(), layout.n_params());
            let back = layout.network_from_flat(&flat, &device);
            assert!(
                back.to_sb3_state_dict() == net.to_sb3_state_dict(),
                "{arch}"
            );
            assert_eq!(
                layout
                    .flat_from_state_dict(&net.to_sb3_state_dict())
                    .unwrap(),
                flat
            );
            let ls = &flat[layout.log_std()];
            assert_eq!(ls, &[0.0; 5], "{arch}: log_std found");
        }
    }
}
