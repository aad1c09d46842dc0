//! PPO, in SB3's on-policy shape: the rollout buffer and GAE (`rollout`), its sequences for the
//! LSTM (`recurrent_rollout`), the network a rollout samples from (`rollout_net`), SB3's
//! initialisation (`sb3_init`), the minibatch gradient over shards (`data_parallel`) through a
//! fused or an autodiff learner (`learner`, `burn_learner`), and the updates themselves:
//! feed-forward (`update`, our CleanRL file) and recurrent (`recurrent_update`).

pub mod burn_learner;
pub mod data_parallel;
pub mod learner;
pub mod recurrent_rollout;
pub mod recurrent_update;
pub mod rollout;
pub mod rollout_net;
pub mod sb3_init;
pub mod update;

pub use recurrent_update::RecurrentPpo;
pub use rollout::{Rollout, gae_advantages};
pub use sb3_init::{
    initial_mlp_state_dict, initial_network, initial_network_for, initial_state_dict,
};
pub use update::{Ppo, UpdateStats};
