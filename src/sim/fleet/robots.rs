//! The extra robots' bodies: spawning them after the pedestrians, placing them on their
//! starts and parking a robot that has finished.

use crate::sim::components::{
    Active, AgentIndex, Force, Goal, GoalPoint, NativeAction, Position, Radius, Velocity,
};
use crate::sim::resources::WorldParams;
use bevy_ecs::prelude::*;
use glam::Vec2;

/// Most robots one world holds (robot 0 and seven [`FleetRobot`]s).
pub const MAX_ROBOTS: usize = 8;

/// Robot `index` (1..K) of a several-robot world; robot 0 is the
/// [`Robot`](crate::sim::components::Robot) entity. No steering system writes its
/// [`NativeAction`]: the environment does, before each step.
#[derive(Component, Clone, Copy, Debug, PartialEq, Eq)]
pub struct FleetRobot {
    /// Robot index, 1..K.
    pub index: usize,
}

/// One extra robot's body and goal point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FleetBody {
    /// The body (a [`FleetRobot`]).
    pub body: Entity,
    /// Its goal point.
    pub goal: Entity,
}

/// Spawns robots `1..robots` after the `n_slots` pedestrians: agent indices
/// `n_slots + 1 ..`, so the steering's and soft contacts' index-ordered sums keep robot 0 and
/// the pedestrians where they were and add the new bodies last. Each starts parked and inactive.
pub fn spawn_fleet(world: &mut World, n_slots: usize, robots: usize) -> Vec<FleetBody> {
    let radius = world
        .get_resource::<WorldParams>()
        .map_or(0.15, |p| p.agent_radius);
    (1..robots)
        .map(|index| {
            let goal = world.spawn((GoalPoint, Position::default())).id();
            let spot = parked_robot_spot(index);
            let body = world
                .spawn((
                    FleetRobot { index },
                    AgentIndex(n_slots + index),
                    Position(spot),
                    Velocity::default(),
                    Radius(radius),
                    Goal(goal),
                    NativeAction::default(),
                    Force::default(),
                ))
                .id();
            FleetBody { body, goal }
        })
        .collect()
}

/// Where robot `index` is parked once it has finished, m: `(−100 − 10·k, −100 − 10·k)`, far
/// from the arena, from every parked pedestrian slot (`(100 + 10·i, 100 + 10·i)`) and from
/// every other parked robot, beyond the SFM's reach and every ORCA neighbourhood.
pub fn parked_robot_spot(index: usize) -> Vec2 {
    let d = -100.0 - 10.0 * index as f32;
    Vec2::new(d, d)
}

/// Puts a robot body of `radius` at rest on `start` with its goal at `goal` and makes it
/// active.
pub fn place_body(
    world: &mut World,
    body: Entity,
    goal_point: Entity,
    (start, goal): (Vec2, Vec2),
    radius: f32,
) {
    world.entity_mut(body).insert((
        Radius(radius),
        Position(start),
        Velocity(Vec2::ZERO),
        NativeAction::default(),
        Force::default(),
        Active,
    ));
    world.entity_mut(goal_point).insert(Position(goal));
}

/// Parks a robot that has finished: at rest on `spot`, no action, inactive, so the arena no
/// longer clamps it, ORCA leaves it out and the SFM's and contacts' distances are too long to
/// act (as the reference parks unused pedestrian slots).
pub fn park_body(world: &mut World, body: Entity, spot: Vec2) {
    world
        .entity_mut(body)
        .insert((
            Position(spot),
            Velocity(Vec2::ZERO),
            NativeAction::default(),
            Force::default(),
        ))
        .remove::<Active>();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parked_robots_are_far_from_each_other_and_from_parked_pedestrians() {
        for a in 0..MAX_ROBOTS {
            let pa = parked_robot_spot(a);
            assert!(pa.x <= -100.0);
            // the nearest parked pedestrian sits at (100, 100)
            assert!(pa.distance(Vec2::new(100.0, 100.0)) > 280.0);
            for b in 0..a {
                assert!(pa.distance(parked_robot_spot(b)) >= 14.0);
            }
        }
    }

    #[test]
    fn fleet_bodies_take_the_agent_indices_after_the_pedestrians() {
        let mut world = World::new();
        let fleet = spawn_fleet(&mut world, 5, 3);
        assert_eq!(fleet.len(), 2);
        let idx: Vec<usize> = fleet
            .iter()
            .map(|f| world.get::<AgentIndex>(f.body).expect("spawned").0)
            .collect();
        assert_eq!(idx, vec![6, 7]);
        assert!(world.get::<Active>(fleet[0].body).is_none());
    }
}
