//! Rewards: the environment reward r_env (docs/reference-mode.md §6) and the potential-based proxemic shaping
//! r_pss with density-adaptive scaling (docs/reference-mode.md §7), combined for training by the β3 schedule.
//!
//! The three shipped configurations are data: `assets/configs/{pss_social,pss_only,baseline}.toml`.

pub mod anneal;
pub mod extrinsic;
pub mod pss_potential;
pub mod shaping;

pub use anneal::{Beta3Schedule, beta3, training_reward};
pub use extrinsic::{ExtrinsicParams, ExtrinsicTerms, extrinsic_reward};
pub use pss_potential::{PotentialTerms, PssParams, density_scale, potential};
pub use shaping::shaping_reward;

use crate::sim::resources::{ContactReport, CrowdSnapshot, EpisodeStatus};
use bevy_ecs::prelude::*;
use serde::{Deserialize, Serialize};

/// Everything that defines an experiment's reward (docs/reference-mode.md §7.4).
#[derive(Resource, Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    /// r_env constants.
    pub extrinsic: ExtrinsicParams,
    /// Φ constants.
    pub pss: PssParams,
    /// β3 over training.
    pub beta3: Beta3Schedule,
    /// Extra penalty per pedestrian in contact per step, on top of r_env's.
    pub collision_penalty: f64,
}

impl Default for RewardConfig {
    /// PSS_Social as shipped.
    fn default() -> Self {
        Self {
            extrinsic: ExtrinsicParams::default(),
            pss: PssParams::default(),
            beta3: Beta3Schedule::default(),
            collision_penalty: 5.0,
        }
    }
}

/// The reward terms of the latest step.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct RewardTerms {
    /// r_env and its terms.
    pub extrinsic: ExtrinsicTerms,
    /// Φ(s_{t+1}) and its terms.
    pub potential: PotentialTerms,
    /// r_pss, before β3.
    pub r_pss: f64,
    /// Pedestrians in contact this step (C_t), for the extra penalty.
    pub collisions: usize,
}

impl RewardTerms {
    /// r_train for a given β3 (docs/reference-mode.md §7.3).
    pub fn training(&self, beta3: f64, collision_penalty: f64) -> f64 {
        training_reward(
            self.extrinsic.total,
            beta3,
            self.r_pss,
            collision_penalty,
            self.collisions,
        )
    }
}

/// Φ of the previous step; cleared on reset.
#[derive(Resource, Clone, Copy, Debug, Default, PartialEq)]
pub struct PssState {
    /// Φ(s_t), `None` right after reset.
    pub last_phi: Option<f64>,
}

/// Computes r_env and r_pss on the post-step state.
pub fn compute_rewards(
    cfg: Res<RewardConfig>,
    snap: Res<CrowdSnapshot>,
    contacts: Res<ContactReport>,
    status: Res<EpisodeStatus>,
    mut pss: ResMut<PssState>,
    mut terms: ResMut<RewardTerms>,
) {
    let extrinsic = extrinsic_reward(
        &cfg.extrinsic,
        status.dist_to_goal,
        status.terminated,
        contacts.collisions,
        0, // REFERENCE: intrusions can never fire (docs/reference-mode.md §5).
    );
    let pot = potential(snap.robot_pos, snap.goal, &snap.ped_pos, &cfg.pss);
    let phi = pot.phi as f64;
    let r_pss = shaping_reward(
        pss.last_phi,
        phi,
        status.done(),
        cfg.pss.gamma,
        cfg.pss.reward_clip,
    );
    pss.last_phi = Some(phi);
    *terms = RewardTerms {
        extrinsic,
        potential: pot,
        r_pss,
        collisions: contacts.collisions,
    };
}
