//! The robot's base in the crowd world: its state, the system that drives it, and its start.

use super::arc::arc_step;
use super::bases::Kinematics;
use super::command::{BaseVelocity, base_command};
use crate::sim::components::{BaseCommand, BaseState, NativeAction, Position, Robot, Velocity};
use crate::sim::resources::WorldParams;
use bevy_ecs::prelude::*;
use glam::{DVec2, Vec2};

/// The (v, ω) of a base state.
fn velocity_of(base: &BaseState) -> BaseVelocity {
    BaseVelocity {
        v: base.v as f64,
        w: base.w as f64,
    }
}

/// Sets the world's kinematics and gives the robot a base at rest when it is not holonomic
/// (the holonomic robot has none, so its world is the reference's).
pub fn mount_base(world: &mut World, robot: Entity, kinematics: Kinematics) {
    world.insert_resource(kinematics);
    let mut e = world.entity_mut(robot);
    if kinematics.is_holonomic() {
        e.remove::<(BaseState, BaseCommand)>();
    } else {
        e.insert((BaseState::default(), BaseCommand::default()));
    }
}

/// Starts a base at rest facing `to_goal` (m, world frame; +x when it is zero): a rule that
/// draws nothing, so the layout stream is the holonomic robot's. No-op without a base.
pub fn face_goal(world: &mut World, robot: Entity, to_goal: Vec2) {
    if let Some(mut base) = world.get_mut::<BaseState>(robot) {
        let heading = if to_goal == Vec2::ZERO {
            0.0
        } else {
            (to_goal.y as f64).atan2(to_goal.x as f64) as f32
        };
        *base = BaseState {
            heading,
            v: 0.0,
            w: 0.0,
        };
    }
    if let Some(mut cmd) = world.get_mut::<BaseCommand>(robot) {
        *cmd = BaseCommand::default();
    }
}

/// Moves a velocity-controlled robot (docs/kinematics.md §2), in place of its Euler step:
/// 1. its native action commands (v*, ω*), the limits give this step's (v, ω)
///    ([`base_command`]);
/// 2. the pose moves along the exact arc of (v, ω) over dt ([`arc_step`]), in f64, each state
///    value rounded to f32 once;
/// 3. its world velocity becomes `v·(cos θ', sin θ')`, which observation, freezing and the
///    pedestrians read.
///
/// Its force (action and contacts) is ignored: a velocity-controlled base is not pushed.
/// Unlike the force robot, whose action moves it from the next step on, the commanded
/// velocity acts during this step.
pub fn drive_robot_base(
    params: Res<WorldParams>,
    kinematics: Res<Kinematics>,
    mut robot: Query<
        (
            &NativeAction,
            &mut Position,
            &mut Velocity,
            &mut BaseState,
            &mut BaseCommand,
        ),
        With<Robot>,
    >,
) {
    for (action, mut pos, mut vel, mut base, mut cmd) in &mut robot {
        let Some((target, now)) =
            base_command(&kinematics, &action.0, velocity_of(&base), params.dt)
        else {
            continue;
        };
        let (p, heading) = arc_step(
            pos.0.as_dvec2(),
            base.heading as f64,
            now.v,
            now.w,
            params.dt,
        );
        pos.0 = p.as_vec2();
        *base = BaseState {
            heading: heading as f32,
            v: now.v as f32,
            w: now.w as f32,
        };
        vel.0 = (now.v * DVec2::new(heading.cos(), heading.sin())).as_vec2();
        *cmd = BaseCommand {
            v: target.v as f32,
            w: target.w as f32,
        };
    }
}
