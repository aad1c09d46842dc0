//! The MLP and attention policies' half of the training loop: the rollout of SB3
//! `PPO.collect_rollouts` and the update of [`Ppo`].

use crate::rl::ppo::rollout::Rollout;
use crate::rl::ppo::rollout_net::RolloutNet;
use crate::rl::ppo::update::{Ppo, UpdateStats};
use crate::rl::train::error::TrainError;
use crate::rl::train::trainer::{Rollouts, TrainerCore};
use burn::tensor::Device;
use rand::rngs::Xoshiro256PlusPlus;

/// The MLP and attention policies' half of the loop: the rollout of SB3
/// `PPO.collect_rollouts` and the update of [`Ppo`].
pub(super) struct FeedForward {
    pub(super) ppo: Ppo,
    pub(super) device: Device,
    pub(super) rollout: Rollout,
}

impl Rollouts for FeedForward {
    type Learner = Ppo;

    fn learner(&self) -> &Ppo {
        &self.ppo
    }

    fn collect(
        &mut self,
        core: &mut TrainerCore<'_>,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Result<(Vec<f32>, Vec<f32>), TrainError> {
        let cfg = core.cfg;
        let p = &cfg.ppo;
        // NOTE: for the MLP the rollout's network is the learner's own fused forward pass
        // (the same function the update differentiates); checkpoints get a burn copy.
        let (layout, params) = (self.ppo.offsets(), &self.ppo.params);
        let mut net = RolloutNet::new(layout, params, p.learner, &self.device);
        let mut tv_net = RolloutNet::new(layout, params, p.learner, &self.device);
        self.rollout.clear();
        for _ in 0..p.n_steps {
            let out = net.forward(&core.stepper.obs_n);
            core.rollout_step(out, rng, &mut self.rollout, &self.ppo, |_, term| {
                tv_net.forward(term).1.to_vec()
            })?;
        }
        let last_values = net.forward(&core.stepper.obs_n).1.to_vec();
        Ok(core.gae(&self.rollout, &last_values))
    }

    fn update(
        &mut self,
        advantages: &[f32],
        returns: &[f32],
        rng: &mut Xoshiro256PlusPlus,
    ) -> UpdateStats {
        self.ppo.update(&self.rollout, advantages, returns, rng)
    }

    fn rollout(&self) -> &Rollout {
        &self.rollout
    }
}
