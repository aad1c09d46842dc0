//! The SFM as the world's steering system: every active pedestrian's native action from the
//! social force on the pre-step state (docs/reference-mode.md §3).

use super::forces::{
    ObstacleForceParams, SfmAgent, SfmParams, force_to_native_action, pedestrian_force,
};
use crate::sim::components::{
    Active, AgentIndex, DesiredSpeed, Goal, NativeAction, Pedestrian, Position, Replayed, Velocity,
};
use crate::sim::obstacles::Obstacle;
use crate::sim::pedestrian_model::PedestrianModel;
use crate::sim::routes::Route;
use crate::sim::steering::model_choice::ModelChoice;
use bevy_ecs::prelude::*;

/// Sets every active pedestrian's native action from the social force on the pre-step state;
/// inactive pedestrians get the zero action (docs/reference-mode.md §3). The robot and parked slots take part in
/// the sums, as in the reference.
///
/// In file scenarios a pedestrian's [`DesiredSpeed`] replaces v0, and every obstacle adds its
/// [`obstacle_force`] before the clip; without obstacles nothing is added, so the reference's
/// arithmetic is unchanged.
#[expect(
    clippy::type_complexity,
    clippy::too_many_arguments,
    reason = "a system's queries and resources are its signature"
)]
pub fn steer_pedestrians_sfm(
    params: Res<SfmParams>,
    obstacle_params: Option<Res<ObstacleForceParams>>,
    obstacles: Query<&Obstacle>,
    agents: Query<(&AgentIndex, &Position, &Velocity, &Goal)>,
    goals: Query<&Position>,
    mut peds: Query<
        (
            &AgentIndex,
            &mut NativeAction,
            Has<Active>,
            Option<&DesiredSpeed>,
            Option<&Route>,
        ),
        (With<Pedestrian>, Without<Replayed>),
    >,
    mut scratch: Local<Vec<SfmAgent>>,
    models: ModelChoice,
) {
    let mut obstacle_list: Vec<&Obstacle> = obstacles.iter().collect();
    obstacle_list.sort_by_key(|o| o.index);
    let default_obstacle_params = ObstacleForceParams::default();
    let op = obstacle_params
        .as_deref()
        .unwrap_or(&default_obstacle_params);
    scratch.clear();
    scratch.resize(agents.iter().len(), SfmAgent::default());
    for (idx, pos, vel, goal) in &agents {
        let goal = goals.get(goal.0).map(|g| g.0).unwrap_or(pos.0);
        scratch[idx.0] = SfmAgent {
            pos: finite_or_zero(pos.0).as_dvec2(),
            vel: finite_or_zero(vel.0).as_dvec2(),
            goal: goal.as_dvec2(),
        };
    }
    for (idx, mut action, active, speed, route) in &mut peds {
        // another group's model steers it (a mixed file crowd)
        if models.of(route) != PedestrianModel::Sfm {
            continue;
        }
        if !active {
            action.0 = [0.0; 5];
            continue;
        }
        let f = pedestrian_force(
            idx.0,
            &scratch,
            &params,
            speed.map(|s| s.0),
            &obstacle_list,
            op,
        );
        action.0 = force_to_native_action(f);
    }
}

/// REFERENCE: NaNs become 0 before the SFM (docs/reference-mode.md §3).
fn finite_or_zero(v: glam::Vec2) -> glam::Vec2 {
    if v.is_nan() { glam::Vec2::ZERO } else { v }
}
