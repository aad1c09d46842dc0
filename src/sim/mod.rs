//! The ECS crowd world: one `bevy_ecs::World` per environment, stepped by one [`Schedule`].
//!
//! Knows nothing of observations, rewards or learning. One step runs, in order (docs/reference-mode.md §10.3,
//! Appendix A):
//! 1. [`SimSystems::Steer`]: pedestrian steering on the pre-step state (SFM, docs/reference-mode.md §3, or the
//!    ORCA option);
//! 2. [`SimSystems::Act`]: the robot's command becomes its native action;
//! 3. [`SimSystems::Forces`]: action forces, then soft contact forces (docs/reference-mode.md §1.2), then
//!    obstacle contact forces (file scenarios);
//! 4. [`SimSystems::Integrate`]: explicit Euler, position first; a non-holonomic robot moves
//!    along the exact arc of its limited (v, ω) instead ([`robot_base`]);
//! 5. [`SimSystems::Boundaries`]: NaN guard, then the ±2 clamp of active agents (docs/reference-mode.md §1.3),
//!    then a recorded crowd's positions at the new time (replay scenarios);
//! 6. [`SimSystems::Contact`]: robot–pedestrian, then robot–obstacle contacts via parry2d;
//! 7. [`SimSystems::Bookkeeping`]: step count, termination flags, pedestrian routes (file
//!    scenarios), the post-step snapshot.
//!
//! Systems for file scenarios (obstacles, routes, replays) find nothing to do in the reference
//! scenarios, so the reference's arithmetic and draw order are untouched.

pub mod components;
pub mod contact;
pub mod crowd_params;
mod file_world;
pub mod math;
pub mod obstacles;
pub mod pedestrian_model;
pub mod physics;
pub mod recorded;
pub mod resources;
pub mod rng;
pub mod robot_base;
pub mod routes;
pub mod scenario_file;
pub mod scenarios;
pub mod steering;
mod world;

pub use file_world::{build_file_world, sample_file_layout, sample_replay_task};
pub use world::{SimEntities, WorldState, apply_layout, read_state, spawn_crowd, write_state};

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings};
use components::{Active, Position, Robot, Velocity};
use resources::{ContactReport, CrowdSnapshot, EpisodeParams, EpisodeStatus, SimClock};

/// The stages of one step, chained in this order by [`build_step_schedule`].
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimSystems {
    /// Pedestrian steering.
    Steer,
    /// Robot command.
    Act,
    /// Action and contact forces.
    Forces,
    /// Euler integration.
    Integrate,
    /// NaN guard and clamp.
    Boundaries,
    /// Contact detection.
    Contact,
    /// Clock, flags, snapshot.
    Bookkeeping,
}

/// Build settings shared by every throng schedule: ambiguities are errors, so the order is
/// fully determined (results must not depend on system order or threads).
pub fn strict_build_settings() -> ScheduleBuildSettings {
    ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    }
}

/// The schedule of one simulation step. Later layers add their systems after
/// [`SimSystems::Bookkeeping`].
pub fn build_step_schedule() -> Schedule {
    let mut schedule = Schedule::default();
    schedule.set_build_settings(strict_build_settings());
    schedule.configure_sets(
        (
            SimSystems::Steer,
            SimSystems::Act,
            SimSystems::Forces,
            SimSystems::Integrate,
            SimSystems::Boundaries,
            SimSystems::Contact,
            SimSystems::Bookkeeping,
        )
            .chain(),
    );
    schedule.add_systems((
        (
            steering::steer_pedestrians_sfm.run_if(steering::model_in_use(
                pedestrian_model::PedestrianModel::Sfm,
            )),
            steering::steer_pedestrians_orca.run_if(steering::model_in_use(
                pedestrian_model::PedestrianModel::Orca,
            )),
        )
            .chain()
            .in_set(SimSystems::Steer),
        physics::apply_robot_command.in_set(SimSystems::Act),
        (
            physics::apply_action_forces,
            physics::apply_soft_contacts,
            physics::apply_obstacle_contacts,
        )
            .chain()
            .in_set(SimSystems::Forces),
        (physics::integrate_motion, robot_base::drive_robot_base)
            .chain()
            .in_set(SimSystems::Integrate),
        (
            physics::guard_non_finite,
            physics::clamp_to_arena,
            recorded::drive_replay,
        )
            .chain()
            .in_set(SimSystems::Boundaries),
        (
            contact::detect_collisions,
            contact::detect_obstacle_collisions,
        )
            .chain()
            .in_set(SimSystems::Contact),
        (
            advance_clock,
            update_episode_status,
            routes::advance_routes,
            snapshot_crowd,
        )
            .chain()
            .in_set(SimSystems::Bookkeeping),
    ));
    schedule
}

/// The schedule that only refreshes the snapshot (after a reset): contacts and snapshot.
pub fn build_observe_schedule() -> Schedule {
    let mut schedule = Schedule::default();
    schedule.set_build_settings(strict_build_settings());
    schedule.configure_sets((SimSystems::Contact, SimSystems::Bookkeeping).chain());
    schedule.add_systems((
        (
            contact::detect_collisions,
            contact::detect_obstacle_collisions,
        )
            .chain()
            .in_set(SimSystems::Contact),
        snapshot_crowd.in_set(SimSystems::Bookkeeping),
    ));
    schedule
}

/// Counts the step.
pub fn advance_clock(mut clock: ResMut<SimClock>) {
    clock.step += 1;
}

/// Termination, truncation and freezing on the post-step state (docs/reference-mode.md §5):
/// ```text
/// terminated = |p − g| < 0.2;   truncated = t ≥ 100 ∧ ¬terminated;   freezing = |v| < 0.05 ∧ |p − g| > 0.2
/// ```
pub fn update_episode_status(
    params: Res<EpisodeParams>,
    clock: Res<SimClock>,
    robot: Query<(&Position, &Velocity, &components::Goal), With<Robot>>,
    goals: Query<&Position, Without<Robot>>,
    mut status: ResMut<EpisodeStatus>,
) {
    let Ok((pos, vel, goal)) = robot.single() else {
        return;
    };
    let goal = goals.get(goal.0).map(|g| g.0).unwrap_or(pos.0);
    let dist = math::norm_f32(goal - pos.0);
    let terminated = dist < params.goal_tolerance;
    *status = EpisodeStatus {
        terminated,
        truncated: clock.step >= params.max_steps && !terminated,
        dist_to_goal: dist,
        freezing: math::norm_f32(vel.0) < params.freeze_speed && dist > params.goal_tolerance,
    };
}

/// Copies the post-step state that observation and reward read into [`CrowdSnapshot`].
pub fn snapshot_crowd(
    robot: Query<
        (
            &Position,
            &Velocity,
            &components::Goal,
            Option<&components::BaseState>,
        ),
        With<Robot>,
    >,
    peds: Query<(&components::Pedestrian, &Position, &Velocity, Has<Active>)>,
    goals: Query<&Position, (With<components::GoalPoint>, Without<Robot>)>,
    mut snap: ResMut<CrowdSnapshot>,
) {
    let snap = &mut *snap;
    if let Ok((pos, vel, goal, base)) = robot.single() {
        snap.robot_pos = pos.0;
        snap.robot_vel = vel.0;
        snap.robot_base = base.copied();
        snap.goal = goals.get(goal.0).map(|g| g.0).unwrap_or(pos.0);
    }
    let n = peds.iter().len();
    snap.ped_pos.resize(n, glam::Vec2::ZERO);
    snap.ped_vel.resize(n, glam::Vec2::ZERO);
    snap.ped_active.resize(n, false);
    for (ped, pos, vel, active) in &peds {
        snap.ped_pos[ped.slot] = pos.0;
        snap.ped_vel[ped.slot] = vel.0;
        snap.ped_active[ped.slot] = active;
    }
}

/// Sets a built-in scenario's crowd to `params` (every pedestrian at the paper's v0 before
/// the set's desired-speed rule); the robot's ORCA and SFM oracles keep their own constants.
pub fn apply_builtin_crowd(world: &mut World, params: &crowd_params::CrowdParams) {
    use crowd_params::CrowdParams;
    match params {
        CrowdParams::Sfm(s) => {
            let p = s.apply_uniform(world.resource::<steering::SfmParams>());
            world.insert_resource(p);
        }
        CrowdParams::Orca(o) => {
            let p = o.apply_uniform(world.resource::<steering::OrcaParams>());
            world.insert_resource(p);
        }
    }
}

/// Inserts the resources a crowd world needs, with reference defaults.
pub fn insert_default_resources(world: &mut World) {
    world.insert_resource(resources::WorldParams::default());
    world.insert_resource(robot_base::Kinematics::default());
    world.insert_resource(EpisodeParams::default());
    world.insert_resource(steering::SfmParams::default());
    world.insert_resource(steering::OrcaParams::default());
    world.insert_resource(pedestrian_model::PedestrianModel::default());
    world.insert_resource(resources::RobotCommand::default());
    world.insert_resource(SimClock::default());
    world.insert_resource(ContactReport::default());
    world.insert_resource(resources::ObstacleReport::default());
    world.insert_resource(EpisodeStatus::default());
    world.insert_resource(CrowdSnapshot::default());
}
