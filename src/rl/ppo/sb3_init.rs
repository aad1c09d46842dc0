//! SB3's initialisation of any network (`ActorCriticPolicy._build` with `ortho_init`, docs/reference-mode.md §10.1,
//! §11.3): every `nn.Linear` is re-initialised orthogonally with the gain of the module it sits
//! in, biases are zeroed, and `log_std` is `log_std_init`.
//!
//! SB3 applies `init_weights` to `features_extractor` (gain √2, custom extractors included:
//! with `share_features_extractor` there is one), `mlp_extractor` (√2), `action_net` (0.01) and
//! `value_net` (1). Buffers (SARL's hard mask) keep their values.

use crate::obs::{ACTION_DIM, OBS_DIM};
use crate::rl::config::ppo::PpoConfig;
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::mlp::module::ActorCritic;
use crate::rl::networks::mlp::module::HIDDEN;
use crate::rl::networks::network::Network;
use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::networks::state_dict::NamedTensor;
use crate::rl::networks::state_dict::{StateDict, StateDictError};
use crate::rl::ops::init::orthogonal;
use burn::tensor::Device;

/// The orthogonal gain SB3 gives the Linear layer `name` (its SB3 state-dict prefix):
/// ```text
/// features_extractor.*, mlp_extractor.* → √2;   action_net → 0.01;   value_net → 1
/// ```
pub fn sb3_init_gain(name: &str) -> f64 {
    match name.split('.').next() {
        Some("action_net") => 0.01,
        Some("value_net") => 1.0,
        _ => std::f64::consts::SQRT_2,
    }
}

/// A state dict of `arch` with SB3's initialisation [PPO-1], aliases and buffers included. The
/// MLP's is [`initial_state_dict`] (its draw order is pinned by existing runs); the others draw
/// their Linear weights in state-dict name order.
pub fn initial_sb3_state_dict(
    arch: Architecture,
    cfg: &PpoConfig,
    rng: &mut impl rand::Rng,
) -> StateDict {
    if arch == Architecture::Mlp {
        return initial_state_dict(cfg, rng);
    }
    let layout = ParamOffsets::of(arch);
    let template = layout.state_dict_from_flat(&vec![0.0; layout.n_params()]);
    let mut flat = vec![0.0f32; layout.n_params()];
    for (name, range) in layout.tensors() {
        let t = &template[name];
        if name == "log_std" {
            flat[range].fill(cfg.log_std_init as f32);
        } else if let Some(prefix) = name.strip_suffix(".weight")
            && t.shape.len() == 2
        {
            let (o, i) = (t.shape[0], t.shape[1]);
            let w = if cfg.ortho_init {
                orthogonal(o, i, sb3_init_gain(prefix), rng)
            } else {
                // NOTE: as the MLP without ortho init: a small uniform init.
                let bound = 1.0 / (i as f64).sqrt();
                (0..o * i)
                    .map(|_| rand::RngExt::random_range(&mut *rng, -bound..bound) as f32)
                    .collect()
            };
            flat[range].copy_from_slice(&w);
        }
        // biases stay 0
    }
    layout.state_dict_from_flat(&flat)
}

/// A freshly initialised network of `arch` on `device`.
///
/// # Errors
/// Never for the shipped architectures (the state dict is built for them).
pub fn initial_network(
    arch: Architecture,
    cfg: &PpoConfig,
    rng: &mut impl rand::Rng,
    device: &Device,
) -> Result<Network, StateDictError> {
    Network::from_sb3_state_dict(arch, &initial_sb3_state_dict(arch, cfg, rng), device)
}

/// [`initial_network`] reading `obs_dim` observation values: an MLP of any width (115 + lidar
/// rays); the other networks read 115 only, which the training mix has checked.
///
/// # Errors
/// As [`initial_network`].
pub fn initial_network_for(
    arch: Architecture,
    obs_dim: usize,
    cfg: &PpoConfig,
    rng: &mut impl rand::Rng,
    device: &Device,
) -> Result<Network, StateDictError> {
    if arch == Architecture::Mlp {
        let sd = initial_mlp_state_dict(cfg, obs_dim, rng);
        return ActorCritic::from_sb3_state_dict_with_input(&sd, obs_dim, device).map(Network::Mlp);
    }
    initial_network(arch, cfg, rng, device)
}

/// A state dict of the SB3 architecture with SB3's initialisation [PPO-1].
pub fn initial_state_dict(cfg: &PpoConfig, rng: &mut impl rand::Rng) -> StateDict {
    initial_mlp_state_dict(cfg, OBS_DIM, rng)
}

/// [`initial_state_dict`] of an MLP reading `input` values (115 + lidar rays); the draws come
/// in the same order for any width.
pub fn initial_mlp_state_dict(
    cfg: &PpoConfig,
    input: usize,
    rng: &mut impl rand::Rng,
) -> StateDict {
    let mut sd = StateDict::new();
    let mut linear = |name: &str, i: usize, o: usize, gain: f64| {
        let w = if cfg.ortho_init {
            orthogonal(o, i, gain, rng)
        } else {
            // NOTE: without ortho init, a small uniform init keeps the network well-conditioned.
            let bound = 1.0 / (i as f64).sqrt();
            (0..o * i)
                .map(|_| (rand::RngExt::random_range(&mut *rng, -bound..bound)) as f32)
                .collect()
        };
        sd.insert(
            format!("{name}.weight"),
            NamedTensor {
                shape: vec![o, i],
                values: w,
            },
        );
        sd.insert(
            format!("{name}.bias"),
            NamedTensor {
                shape: vec![o],
                values: vec![0.0; o],
            },
        );
    };
    let s2 = std::f64::consts::SQRT_2;
    linear("mlp_extractor.policy_net.0", input, HIDDEN, s2);
    linear("mlp_extractor.policy_net.2", HIDDEN, HIDDEN, s2);
    linear("mlp_extractor.value_net.0", input, HIDDEN, s2);
    linear("mlp_extractor.value_net.2", HIDDEN, HIDDEN, s2);
    linear("action_net", HIDDEN, ACTION_DIM, 0.01);
    linear("value_net", HIDDEN, 1, 1.0);
    sd.insert(
        "log_std".into(),
        NamedTensor {
            shape: vec![ACTION_DIM],
            values: vec![cfg.log_std_init as f32; ACTION_DIM],
        },
    );
    sd
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn extractor_and_heads_get_sb3_gains_and_zero_biases() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
        let cfg = PpoConfig::default();
        for arch in [Architecture::Sarl, Architecture::DsRnn] {
            let sd = initial_sb3_state_dict(arch, &cfg, &mut rng);
            for (name, t) in &sd {
                if name.ends_with(".bias") {
                    assert!(t.values.iter().all(|v| *v == 0.0), "{name}");
                }
                if let Some(prefix) = name.strip_suffix(".weight") {
                    // orthogonal: the larger side's vectors have norm = gain
                    let (o, i) = (t.shape[0], t.shape[1]);
                    let gain = sb3_init_gain(prefix);
                    let row0: f64 = (0..i).map(|c| f64::from(t.values[c]).powi(2)).sum();
                    let col0: f64 = (0..o).map(|r| f64::from(t.values[r * i]).powi(2)).sum();
                    let n = if o <= i { row0 } else { col0 };
                    assert!(
                        (n.sqrt() - gain).abs() < 1e-4,
                        "{name}: {} vs {gain}",
                        n.sqrt()
                    );
                }
            }
            let net = Network::from_sb3_state_dict(arch, &sd, &Device::flex()).unwrap();
            assert_eq!(net.architecture(), arch);
        }
        let sd = initial_sb3_state_dict(Architecture::Sarl, &cfg, &mut rng);
        let mask = &sd["features_extractor.hard_mask"].values;
        assert_eq!(mask.iter().sum::<f32>(), 16.0, "the hard mask is kept");
        assert_eq!(
            sd["pi_features_extractor.W_a.weight"],
            sd["features_extractor.W_a.weight"]
        );
        assert_eq!(
            sb3_init_gain("features_extractor.fusion.0"),
            std::f64::consts::SQRT_2
        );
        assert_eq!(sb3_init_gain("action_net"), 0.01);
    }
}
