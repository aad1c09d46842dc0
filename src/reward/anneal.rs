//! The β3 schedule and the training reward (docs/reference-mode.md §7.3).

use serde::{Deserialize, Serialize};

/// How much of r_pss the learner sees, as a function of global steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Beta3Schedule {
    /// β3 before the anneal (`beta3_init`).
    pub init: f64,
    /// β3 at the end of the anneal (`beta3_final`).
    pub r#final: f64,
    /// Whether to anneal at all (`beta3_anneal`).
    pub anneal: bool,
    /// Progress at which the anneal starts (`anneal_start_ratio`).
    pub anneal_start: f64,
    /// Steps over which progress runs to 1 (`max_training_steps`).
    pub horizon_steps: u64,
}

impl Default for Beta3Schedule {
    fn default() -> Self {
        Self {
            init: 2.0,
            r#final: 1.0,
            anneal: true,
            anneal_start: 0.6,
            horizon_steps: 12_000_000,
        }
    }
}

/// β3 after `total_steps` VecEnv transitions (docs/reference-mode.md §7.3):
/// ```text
/// progress = min(1, total_steps / horizon)
/// β3 = β3_init + (progress − s)/(1 − s)·(β3_final − β3_init)   if anneal and progress > s, else β3_init
/// ```
pub fn beta3(s: &Beta3Schedule, total_steps: u64) -> f64 {
    let progress = (total_steps as f64 / s.horizon_steps.max(1) as f64).min(1.0);
    if s.anneal && progress > s.anneal_start {
        s.init + (progress - s.anneal_start) / (1.0 - s.anneal_start) * (s.r#final - s.init)
    } else {
        s.init
    }
}

/// The reward PPO sees (docs/reference-mode.md §7.3):
/// ```text
/// r_train = r_env + β3·r_pss − collision_penalty·C_t
/// ```
pub fn training_reward(
    r_env: f64,
    beta3: f64,
    r_pss: f64,
    collision_penalty: f64,
    collisions: usize,
) -> f64 {
    r_env + beta3 * r_pss - collision_penalty * collisions as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pss_social_beta3_is_two_until_7_2m_then_falls_to_one_at_12m() {
        let s = Beta3Schedule::default();
        assert_eq!(beta3(&s, 7_200_000), 2.0);
        assert!((beta3(&s, 9_600_000) - 1.5).abs() < 1e-12);
        assert_eq!(beta3(&s, 12_000_000), 1.0);
        assert_eq!(beta3(&s, 14_000_000), 1.0);
    }

    #[test]
    fn contact_costs_ten_per_pedestrian_step_with_the_extra_penalty() {
        assert_eq!(training_reward(-5.0, 2.0, 0.0, 5.0, 1), -10.0);
        assert_eq!(training_reward(0.0, 2.0, -1.0, 5.0, 0), -2.0);
    }
}
