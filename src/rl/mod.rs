//! Learning: the actor-critic network (burn), checkpoints (throng's format and the authors'
//! Stable-Baselines3 files), and — with training — PPO.

pub mod adam;
pub mod burn_grad;
pub mod checkpoint;
pub mod data_parallel;
pub mod ds_rnn;
pub mod error;
pub mod fused_ds_rnn;
pub mod fused_grad;
pub mod fused_layers;
pub mod fused_mlp;
pub mod fused_sarl;
pub mod fusion_heads;
pub mod gaussian;
#[cfg(test)]
mod grad_check;
pub mod head_grad;
pub mod init;
pub mod kernels;
pub mod lstm;
pub mod lstm_policy;
pub mod metrics_log;
pub mod network;
pub mod obs_split;
pub mod param_layout;
pub mod pickle;
pub mod policy;
pub mod ppo;
pub mod ppo_config;
pub mod recurrent_ppo;
pub mod recurrent_rollout;
pub mod recurrent_train;
pub mod rollout;
pub mod rollout_net;
pub mod run_config;
pub mod sarl;
pub mod sb3_import;
pub mod sb3_init;
pub mod sb3_layers;
pub mod state_dict;
pub mod tanh_head;
pub mod train;
mod trainer_book;
mod trainer_core;

pub use checkpoint::{Checkpoint, CheckpointMeta};
pub use error::CheckpointError;
pub use network::{Architecture, Network};
pub use policy::ActorCritic;

use burn::tensor::Device;
use std::path::Path;

/// Which burn device runs the networks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviceKind {
    /// burn's pure-Rust Flex CPU backend.
    #[default]
    Flex,
    /// burn-ndarray (deprecated upstream; kept for comparison).
    Ndarray,
}

impl DeviceKind {
    /// The burn device.
    pub fn device(self) -> Device {
        match self {
            DeviceKind::Flex => Device::flex(),
            #[expect(
                deprecated,
                reason = "NdArray stays selectable for benchmarks against Flex"
            )]
            DeviceKind::Ndarray => Device::ndarray(),
        }
    }
}

impl std::str::FromStr for DeviceKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "flex" => Ok(Self::Flex),
            "ndarray" => Ok(Self::Ndarray),
            other => Err(format!("unknown device '{other}'; use flex or ndarray")),
        }
    }
}

/// Imports an SB3 model zip and its VecNormalize pickle as a [`Checkpoint`] (SPEC §13). The
/// network (MLP, SARL, DS-RNN) follows the zip's policy and extractor classes; the agent name
/// comes from `name`, else `meta.json` beside the zip (`exp_name`), else the file name.
///
/// # Errors
/// Unreadable files, an unknown policy or extractor class (named), or tensors that do not fit
/// the network (the message names the tensor and shape).
pub fn import_sb3(
    model_zip: &Path,
    vecnorm: &Path,
    name: Option<&str>,
    device: &Device,
) -> Result<Checkpoint, CheckpointError> {
    let (sd, meta) = sb3_import::read_sb3_zip(model_zip)?;
    let normalizer = sb3_import::read_vecnormalize(vecnorm)?;
    let arch = Architecture::from_sb3_classes(
        &meta.policy_class,
        meta.features_extractor_class.as_deref(),
    )
    .map_err(|reason| CheckpointError::UnsupportedNetwork {
        path: model_zip.to_path_buf(),
        reason,
    })?;
    let net = Network::from_sb3_state_dict(arch, &sd, device)?;
    // NOTE: meta.json comes with the stranger's zip: read within the size limit; the name
    // becomes a folder name, so it is made plain below.
    let exp_name = model_zip
        .parent()
        .map(|d| d.join("meta.json"))
        .and_then(|p| {
            let f = std::fs::File::open(&p).ok()?;
            sb3_import::read_limited(f, &p, "meta.json", 0).ok()
        })
        .and_then(|t| serde_json::from_slice::<serde_json::Value>(&t).ok())
        .and_then(|v| v["exp_name"].as_str().map(str::to_string));
    let agent_name = name.map(str::to_string).or(exp_name).unwrap_or_else(|| {
        model_zip
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let agent_name = checkpoint::plain_name(&agent_name);
    Ok(Checkpoint {
        net,
        normalizer,
        meta: CheckpointMeta {
            format_version: checkpoint::FORMAT_VERSION,
            architecture: arch.name().to_string(),
            obs_layout: checkpoint::OBS_LAYOUT.to_string(),
            obs_dim: crate::obs::OBS_DIM,
            lidar_range_m: None,
            action_dim: policy::ACTION_DIM,
            agent_name,
            seed: meta.seed,
            num_timesteps: meta.num_timesteps,
            source: format!(
                "sb3 {} ({}): {}",
                meta.sb3_version,
                meta.policy_class,
                model_zip.display()
            ),
        },
    })
}
