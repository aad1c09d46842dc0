//! What one robot of several observes and is rewarded for: the crowd snapshot seen from it,
//! the other robots still in the episode appended after the pedestrian slots as active agents
//! (so the k-nearest slots, the crowd summaries and the PSS potential count them as they count
//! pedestrians), and its reward terms on that view.

use crate::obs::{ObsConfig, observe};
use crate::reward::{
    PssState, RewardConfig, RewardTerms, extrinsic_reward, potential, shaping_reward,
};
use crate::sim::fleet::RobotContacts;
use crate::sim::resources::{CrowdSnapshot, EpisodeStatus};
use glam::Vec2;

/// One robot's body on the post-step state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotBody {
    /// Robot index, 0..K.
    pub index: usize,
    /// Position, m.
    pub pos: Vec2,
    /// Velocity, m/s.
    pub vel: Vec2,
    /// Goal, m.
    pub goal: Vec2,
    /// Body radius, m.
    pub radius: f32,
}

/// The snapshot robot `me` observes: itself as the robot, the pedestrian slots as they are,
/// then every other robot in `robots` as one more active agent. With no other robot it is
/// `crowd` with the robot replaced, so a lone robot sees exactly what the single env's does.
pub fn robot_view(crowd: &CrowdSnapshot, me: &RobotBody, robots: &[RobotBody]) -> CrowdSnapshot {
    let mut view = CrowdSnapshot {
        robot_pos: me.pos,
        robot_vel: me.vel,
        goal: me.goal,
        robot_base: None,
        ped_pos: crowd.ped_pos.clone(),
        ped_vel: crowd.ped_vel.clone(),
        ped_active: crowd.ped_active.clone(),
    };
    for other in robots.iter().filter(|o| o.index != me.index) {
        view.ped_pos.push(other.pos);
        view.ped_vel.push(other.vel);
        view.ped_active.push(true);
    }
    view
}

/// One robot's step on its view: the single env's observation, reward and status rules
/// (`compute_rewards`, `update_episode_status`), with robot contacts added to the collision
/// count the reward penalises. `pss` holds the robot's own Φ of the previous step.
pub fn robot_outcome(
    view: &CrowdSnapshot,
    status: EpisodeStatus,
    contacts: &RobotContacts,
    obs_cfg: &ObsConfig,
    reward_cfg: &RewardConfig,
    pss: &mut PssState,
) -> (crate::obs::Observation, RewardTerms) {
    let collisions = contacts.pedestrians + contacts.robots;
    let extrinsic = extrinsic_reward(
        &reward_cfg.extrinsic,
        status.dist_to_goal,
        status.terminated,
        collisions,
        0, // REFERENCE: intrusions can never fire (docs/reference-mode.md §5).
    );
    let pot = potential(view.robot_pos, view.goal, &view.ped_pos, &reward_cfg.pss);
    let phi = pot.phi as f64;
    let r_pss = shaping_reward(
        pss.last_phi,
        phi,
        status.done(),
        reward_cfg.pss.gamma,
        reward_cfg.pss.reward_clip,
    );
    pss.last_phi = Some(phi);
    let terms = RewardTerms {
        extrinsic,
        potential: pot,
        r_pss,
        collisions,
    };
    (observe(view, obs_cfg), terms)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(index: usize, x: f32) -> RobotBody {
        RobotBody {
            index,
            pos: Vec2::new(x, 0.0),
            vel: Vec2::new(0.1 * index as f32, 0.0),
            goal: Vec2::new(x, 1.0),
            radius: 0.15,
        }
    }

    #[test]
    fn other_robots_follow_the_pedestrian_slots_as_active_agents() {
        let crowd = CrowdSnapshot {
            ped_pos: vec![Vec2::ONE, Vec2::splat(100.0)],
            ped_vel: vec![Vec2::ZERO; 2],
            ped_active: vec![true, false],
            ..Default::default()
        };
        let robots = [body(0, 0.0), body(1, 0.5), body(2, -0.5)];
        let view = robot_view(&crowd, &robots[1], &robots);
        assert_eq!(view.robot_pos, Vec2::new(0.5, 0.0));
        assert_eq!(view.goal, Vec2::new(0.5, 1.0));
        assert_eq!(
            view.ped_pos,
            vec![
                Vec2::ONE,
                Vec2::splat(100.0),
                Vec2::ZERO,
                Vec2::new(-0.5, 0.0)
            ]
        );
        assert_eq!(view.ped_active, vec![true, false, true, true]);
        assert_eq!(view.ped_vel[3], Vec2::new(0.2, 0.0));
        // alone, the view is the crowd's snapshot with this robot
        let alone = robot_view(&crowd, &robots[0], &robots[..1]);
        assert_eq!(alone.ped_pos, crowd.ped_pos);
        assert_eq!(alone.ped_active, crowd.ped_active);
    }
}
