//! The environment reward r_env (docs/reference-mode.md §6), the only reward of SARL, DS-RNN and LSTM-RL.

use serde::{Deserialize, Serialize};

/// Constants of r_env (docs/reference-mode.md §6; `SocialNavConfig`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ExtrinsicParams {
    /// Per-step time penalty (`reward_time_penalty`).
    pub time_penalty: f64,
    /// Weight of the dense goal-distance term (hard-coded 0.1 in the reference).
    pub distance_weight: f64,
    /// Goal bonus (`reward_goal`).
    pub goal_bonus: f64,
    /// Penalty per pedestrian in contact per step (`reward_collision`).
    pub collision_penalty: f64,
    /// Penalty per intrusion (`reward_intrusion_penalty`; dead code in the reference, docs/reference-mode.md §5).
    pub intrusion_penalty: f64,
}

impl Default for ExtrinsicParams {
    fn default() -> Self {
        Self {
            time_penalty: 0.01,
            distance_weight: 0.1,
            goal_bonus: 10.0,
            collision_penalty: 5.0,
            intrusion_penalty: 0.1,
        }
    }
}

/// The terms of r_env for one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExtrinsicTerms {
    /// −0.01.
    pub time: f64,
    /// −0.1·d.
    pub distance: f64,
    /// +10 on reaching the goal.
    pub goal: f64,
    /// −5·C.
    pub collision: f64,
    /// −0.1·intrusions (always 0: intimate space equals the contact distance).
    pub intrusion: f64,
    /// r_env.
    pub total: f64,
}

/// Environment reward (docs/reference-mode.md §6):
/// ```text
/// r_env = −0.01 − 0.1·d(t) + 10·[d(t) < 0.2] − 5·C_t − 0.1·I_t      (−0.01 if not finite)
/// ```
/// `dist_to_goal` is d(t) (f32 state, widened), `goal_reached` the termination flag,
/// `collisions` C_t and `intrusions` I_t.
pub fn extrinsic_reward(
    p: &ExtrinsicParams,
    dist_to_goal: f32,
    goal_reached: bool,
    collisions: usize,
    intrusions: usize,
) -> ExtrinsicTerms {
    let time = -p.time_penalty;
    let distance = -p.distance_weight * dist_to_goal as f64;
    let goal = if goal_reached { p.goal_bonus } else { 0.0 };
    let collision = -p.collision_penalty * collisions as f64;
    let intrusion = -p.intrusion_penalty * intrusions as f64;
    let total = time + distance + goal + collision + intrusion;
    ExtrinsicTerms {
        time,
        distance,
        goal,
        collision,
        intrusion,
        total: if total.is_finite() { total } else { time },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goal_and_collisions_can_land_on_the_same_step() {
        let t = extrinsic_reward(&ExtrinsicParams::default(), 0.1, true, 2, 0);
        assert!((t.total - (-0.01 - 0.01 + 10.0 - 10.0)).abs() < 1e-8);
    }

    #[test]
    fn non_finite_distance_gives_the_time_penalty() {
        let t = extrinsic_reward(&ExtrinsicParams::default(), f32::NAN, false, 0, 0);
        assert_eq!(t.total, -0.01);
    }
}
