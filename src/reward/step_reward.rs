//! One step's reward terms, computed from the post-step snapshot by the world's reward system.

use super::anneal::training_reward;
use super::config::RewardConfig;
use super::extrinsic::{ExtrinsicTerms, extrinsic_reward};
use super::pss_potential::{PotentialTerms, potential};
use super::shaping::shaping_reward;
use crate::sim::resources::{ContactReport, CrowdSnapshot, EpisodeStatus};
use bevy_ecs::prelude::*;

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
