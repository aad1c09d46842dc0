//! Rewards: the environment reward r_env (docs/reference-mode.md §6) and the potential-based proxemic shaping
//! r_pss with density-adaptive scaling (docs/reference-mode.md §7), combined for training by the β3 schedule.
//!
//! The three shipped configurations are data: `assets/configs/{pss_social,pss_only,baseline}.toml`.

pub mod anneal;
pub mod config;
pub mod extrinsic;
pub mod pss_potential;
pub mod shaping;
pub mod step_reward;

pub use anneal::{Beta3Schedule, beta3, training_reward};
pub use config::RewardConfig;
pub use extrinsic::{ExtrinsicParams, ExtrinsicTerms, extrinsic_reward};
pub use pss_potential::{PotentialTerms, PssParams, density_scale, potential};
pub use shaping::shaping_reward;
pub use step_reward::{PssState, RewardTerms, compute_rewards};
