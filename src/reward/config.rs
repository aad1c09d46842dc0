//! A reward configuration: r_env's constants, the PSS potential's, the β3 schedule and the extra
//! collision penalty (the three shipped ones are `assets/configs/*.toml`).

use super::anneal::Beta3Schedule;
use super::extrinsic::ExtrinsicParams;
use super::pss_potential::PssParams;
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
