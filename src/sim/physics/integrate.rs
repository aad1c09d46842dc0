//! Action forces and explicit Euler integration (docs/reference-mode.md §1.2 steps 1 and 3).

use crate::sim::components::{BaseState, Force, NativeAction, Position, Robot, Velocity};
use crate::sim::protocol::ProtocolRules;
use crate::sim::resources::{RobotCommand, WorldParams};
use bevy_ecs::prelude::*;
use glam::{DVec2, Vec2};

/// Copies the environment's command into the robot's native action.
pub fn apply_robot_command(
    command: Res<RobotCommand>,
    mut robot: Query<&mut NativeAction, With<Robot>>,
) {
    for mut action in &mut robot {
        action.0 = command.native;
    }
}

/// MPE action force (`SimpleEnv._set_action`, continuous):
/// ```text
/// u = sensitivity·(n2 − n1, n4 − n3)
/// ```
/// the differences in f32 (the action's type), the product in f64.
pub fn action_force(n: &[f32; 5], sensitivity: f64) -> DVec2 {
    DVec2::new((n[2] - n[1]) as f64, (n[4] - n[3]) as f64) * sensitivity
}

/// Sets every body's force to its action force (contacts are added after); the robot's comes
/// precomputed with its command.
pub fn apply_action_forces(
    params: Res<WorldParams>,
    command: Res<RobotCommand>,
    mut bodies: Query<(&NativeAction, &mut Force, Has<Robot>)>,
) {
    for (action, mut force, is_robot) in &mut bodies {
        force.0 = if is_robot {
            command.force
        } else {
            action_force(&action.0, params.sensitivity)
        };
    }
}

/// One explicit Euler step in the reference order and widths (docs/reference-mode.md §1.2, §1.4):
/// ```text
/// p ← p + v·dt          (f32)
/// v ← v·(1 − damping)   (f32)
/// v ← v + (F/m)·dt      (f64, rounded to f32 once)
/// ```
/// so the action chosen at step t moves the agent only from t + 1 on.
pub fn integrate_step(p: Vec2, v: Vec2, force: DVec2, params: &WorldParams) -> (Vec2, Vec2) {
    let p = p + v * params.dt as f32;
    let v = v * (1.0 - params.damping) as f32;
    let v = (v.as_dvec2() + (force / params.mass) * params.dt).as_vec2();
    (p, v)
}

/// The robot, or one of several ([`crate::sim::fleet`]).
type AnyRobot = Or<(With<Robot>, With<crate::sim::fleet::FleetRobot>)>;

/// A protocol's speed cap on each holonomic robot (`--protocol`, `sim::protocol`): its velocity
/// after the step scaled back onto the cap where it is faster; nothing without a cap (the
/// paper's protocol).
pub fn cap_robot_speed(
    rules: Option<Res<ProtocolRules>>,
    mut robot: Query<&mut Velocity, (AnyRobot, Without<BaseState>)>,
) {
    let Some(cap) = rules.and_then(|r| r.speed_cap) else {
        return;
    };
    for mut vel in &mut robot {
        let speed = vel.0.length();
        if speed > cap {
            vel.0 *= cap / speed;
        }
    }
}

/// Integrates every body (all agents are movable; goals have no velocity) but a robot with a
/// velocity-controlled base, which `kinematics::drive_robot_base` moves.
pub fn integrate_motion(
    params: Res<WorldParams>,
    mut bodies: Query<(&mut Position, &mut Velocity, &Force), Without<BaseState>>,
) {
    for (mut pos, mut vel, force) in &mut bodies {
        let (p, v) = integrate_step(pos.0, vel.0, force.0, &params);
        pos.0 = p;
        vel.0 = v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn position_moves_with_the_old_velocity() {
        let params = WorldParams::default();
        let (p, v) = integrate_step(Vec2::ZERO, Vec2::ZERO, DVec2::new(5.0, 0.0), &params);
        assert_eq!(p, Vec2::ZERO);
        assert!((v.x - 0.5).abs() < 1e-7);
        let (p, _) = integrate_step(p, v, DVec2::ZERO, &params);
        assert!((p.x - 0.05).abs() < 1e-7);
    }

    #[test]
    fn full_throttle_terminal_speed_is_two() {
        let params = WorldParams::default();
        let u = action_force(&[0.0, 0.0, 1.0, 0.0, 0.0], params.sensitivity);
        let mut v = Vec2::ZERO;
        for _ in 0..200 {
            v = integrate_step(Vec2::ZERO, v, u, &params).1;
        }
        assert!((v.x - 2.0).abs() < 1e-5, "{v}");
    }
}
