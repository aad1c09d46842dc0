//! The learner: what the training loop asks of the feed-forward and recurrent updates
//! ([`Learner`]), and which loss gradient runs each minibatch shard ([`learner_for`]): a fused
//! hand-written pass, or burn's autodiff.

use crate::rl::config::ppo::Learner as LearnerKind;
use crate::rl::loss::shard::ShardGrad;
use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::mlp::fused::MlpShape;
use crate::rl::networks::network::Network;
use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::networks::{ds_rnn, mlp, sarl};
use crate::rl::ops::adam::Adam;
use crate::rl::ppo::burn_learner::BurnGrad;
use burn::tensor::Device;
use std::sync::Arc;

/// A learner as the shared loop sees it: the policy's σ and what goes into checkpoints.
pub(crate) trait Learner {
    /// The state-independent log σ the rollouts sample with.
    fn log_std(&self) -> &[f32];
    /// The network as checkpoints hold it.
    fn network(&self, device: &Device) -> Network;
    /// The optimiser, saved in `periodic/`.
    fn adam(&self) -> &Adam;
    /// The optimiser, restored from `periodic/`.
    fn adam_mut(&mut self) -> &mut Adam;
}

/// The learner of a network: its fused forward/backward pass with `learner = "fused"`, burn's
/// autodiff with `"burn"`.
pub fn learner_for(
    layout: &Arc<ParamOffsets>,
    learner: LearnerKind,
    device: &Device,
) -> Box<dyn ShardGrad> {
    match (layout.architecture(), learner) {
        (Architecture::Mlp, LearnerKind::Fused) => {
            Box::new(mlp::fused::learner(MlpShape::new(layout.obs_dim())))
        }
        (Architecture::Sarl, LearnerKind::Fused) => Box::new(sarl::fused::learner(layout)),
        (Architecture::DsRnn, LearnerKind::Fused) => Box::new(ds_rnn::fused::learner(layout)),
        _ => Box::new(BurnGrad::new(layout.clone(), device)),
    }
}
