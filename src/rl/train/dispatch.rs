//! The entry point of training: checks the configuration, then runs the feed-forward loop
//! ([`super::feed_forward`]) or LSTM-RL's ([`super::recurrent`]).

use crate::rl::checkpoint::error::CheckpointError;
use crate::rl::config::run::RunConfig;
use crate::rl::networks::architecture::Architecture;
use crate::rl::ppo::rollout::Rollout;
use crate::rl::ppo::sb3_init::initial_network_for;
use crate::rl::ppo::update::Ppo;
use crate::rl::train::error::TrainError;
use crate::rl::train::feed_forward::FeedForward;
use crate::rl::train::options::TrainOptions;
use crate::rl::train::report::{Progress, TrainSummary};
use crate::rl::train::trainer::{Origin, set_up};

/// Trains PPO as configured; see the module docs for the loop.
///
/// # Errors
/// Invalid configuration, nothing to resume, or unwritable outputs.
pub fn train(
    cfg: &RunConfig,
    opts: &TrainOptions,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<TrainSummary, TrainError> {
    let p = &cfg.ppo;
    if !p.sizes_are_set() {
        return Err(TrainError::Config(
            "[ppo] n_envs, n_steps, batch_size, n_epochs and update_shards must be at least 1"
                .into(),
        ));
    }
    if p.network == Architecture::Lstm {
        return crate::rl::train::recurrent::train_recurrent(cfg, opts, on_progress);
    }
    let (core, ppo) = set_up(cfg, opts, |origin, device| {
        let model = match origin {
            Origin::Resumed(net) => *net,
            Origin::Fresh { mut rng, obs_dim } => {
                initial_network_for(p.network, obs_dim, p, &mut rng, device)
                    .map_err(CheckpointError::from)?
            }
        };
        Ok(Ppo::new(&model, p.clone(), device))
    })?;
    let mut t = FeedForward {
        ppo,
        device: opts.device.device(),
        rollout: Rollout {
            n_envs: p.n_envs,
            obs_dim: core.obs_dim(),
            ..Default::default()
        },
    };
    core.run(&mut t, on_progress)
}
