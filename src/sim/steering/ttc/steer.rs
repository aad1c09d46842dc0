//! The anticipatory model as the world's steering system: every TTC pedestrian's native action
//! from [`ttc_acceleration`] on the pre-step state (docs/realism.md §8).

use super::forces::{TtcAgent, TtcParams, ttc_acceleration_among};
use crate::sim::components::{
    Active, AgentIndex, DesiredSpeed, Goal, NativeAction, Pedestrian, Position, Replayed, Velocity,
};
use crate::sim::obstacles::Obstacle;
use crate::sim::pedestrian_model::PedestrianModel;
use crate::sim::resources::WorldParams;
use crate::sim::routes::Route;
use crate::sim::steering::model_choice::ModelChoice;
use bevy_ecs::prelude::*;
use glam::{DVec2, Vec2};

/// The native action that gives a body with velocity `v` the velocity `v + a·dt` after the
/// world's damped Euler step (`v' = (1 − d)·v + s·u·dt/m`, u the action's difference per axis),
/// so that the body follows the paper's `dv/dt = a` rather than settling below its preferred
/// speed:
/// ```text
/// u = m·(a + d·v/dt)/s,   n = [0, min(max(−ux, 0), 1), min(max(ux, 0), 1), min(max(−uy, 0), 1), min(max(uy, 0), 1)]
/// ```
pub fn acceleration_to_native_action(a: DVec2, v: Vec2, w: &WorldParams) -> [f32; 5] {
    let u = w.mass * (a + w.damping * v.as_dvec2() / w.dt) / w.sensitivity;
    let split = |c: f64| -> (f32, f32) { ((-c).clamp(0.0, 1.0) as f32, c.clamp(0.0, 1.0) as f32) };
    let (left, right) = split(u.x);
    let (down, up) = split(u.y);
    [0.0, left, right, down, up]
}

/// A pedestrian's preferred velocity: toward its goal at `v0`, slowed to arrive within one step
/// (as ORCA's pedestrians):
/// ```text
/// v_pref = (g − x)/|g − x| · min(v0, |g − x|/Δt)     (0 when |g − x| ≤ 1e-5)
/// ```
pub fn preferred_velocity(pos: DVec2, goal: DVec2, v0: f64, dt: f64) -> DVec2 {
    let to_goal = goal - pos;
    let d = to_goal.length();
    if d > 1e-5 {
        to_goal / d * v0.min(d / dt)
    } else {
        DVec2::ZERO
    }
}

/// The closest surface point of every obstacle whose bounding box lies within `horizon` of
/// `x` (file order), for [`ttc_acceleration_among`].
pub fn surface_points(x: DVec2, obstacles: &[&Obstacle], horizon: f64, into: &mut Vec<DVec2>) {
    into.clear();
    let xf = x.as_vec2();
    for o in obstacles {
        if f64::from(o.distance_lower_bound(xf)) >= horizon {
            continue;
        }
        into.push(o.project(xf).point.as_dvec2());
    }
}

/// Sets the native action of every pedestrian the anticipatory model steers (all of them under
/// [`PedestrianModel::Ttc`], a file group's with `model = "ttc"`) from its acceleration among
/// the robot, every active pedestrian and the static obstacles (a scenario file's, their
/// closest surface points); inactive ones get the zero action. Without obstacles nothing is
/// added, so the arithmetic is that of the pedestrians alone.
#[expect(
    clippy::type_complexity,
    clippy::too_many_arguments,
    reason = "a system's queries and resources are its signature"
)]
pub fn steer_pedestrians_ttc(
    params: Option<Res<TtcParams>>,
    world: Res<WorldParams>,
    obstacles: Query<&Obstacle>,
    agents: Query<(
        &AgentIndex,
        &Position,
        &Velocity,
        &Goal,
        Has<Active>,
        Option<&DesiredSpeed>,
    )>,
    goals: Query<&Position>,
    mut peds: Query<
        (&AgentIndex, &mut NativeAction, Has<Active>, Option<&Route>),
        (With<Pedestrian>, Without<Replayed>),
    >,
    mut scratch: Local<Vec<(usize, TtcAgent, DVec2)>>,
    mut surface: Local<Vec<DVec2>>,
    models: ModelChoice,
) {
    let mut obstacle_list: Vec<&Obstacle> = obstacles.iter().collect();
    obstacle_list.sort_by_key(|o| o.index);
    let default_params = TtcParams::default();
    let p = params.as_deref().unwrap_or(&default_params);
    scratch.clear();
    for (idx, pos, vel, goal, active, speed) in &agents {
        if !active || pos.0.is_nan() || vel.0.is_nan() {
            continue;
        }
        let g = goals.get(goal.0).map(|g| g.0).unwrap_or(pos.0);
        let v0 = speed.map_or(p.desired_speed, |s| s.0);
        let x = pos.0.as_dvec2();
        let v_pref = preferred_velocity(x, g.as_dvec2(), v0, world.dt);
        scratch.push((
            idx.0,
            TtcAgent {
                pos: x,
                vel: vel.0.as_dvec2(),
            },
            v_pref,
        ));
    }
    scratch.sort_by_key(|(i, _, _)| *i);
    let solve: Vec<TtcAgent> = scratch.iter().map(|(_, a, _)| *a).collect();
    for (idx, mut action, active, route) in &mut peds {
        // another group's model steers it (a mixed file crowd)
        if models.of(route) != PedestrianModel::Ttc {
            continue;
        }
        action.0 = match (active, scratch.iter().position(|(i, _, _)| *i == idx.0)) {
            (true, Some(k)) => {
                surface_points(solve[k].pos, &obstacle_list, p.neighbor_dist, &mut surface);
                let a = ttc_acceleration_among(k, &solve, &surface, scratch[k].2, p);
                acceleration_to_native_action(a, solve[k].vel.as_vec2(), &world)
            }
            _ => [0.0; 5],
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_action_realises_the_acceleration_through_the_damped_step() {
        let w = WorldParams::default();
        let v = Vec2::new(0.4, -0.2);
        let a = DVec2::new(0.3, 0.1);
        let n = acceleration_to_native_action(a, v, &w);
        let u = DVec2::new((n[2] - n[1]) as f64, (n[4] - n[3]) as f64) * w.sensitivity;
        let next = v.as_dvec2() * (1.0 - w.damping) + u / w.mass * w.dt;
        assert!((next - (v.as_dvec2() + a * w.dt)).length() < 1e-6, "{next}");
    }
}
