//! Spawning the crowd world and moving whole states in and out of it.

use super::builtin_scenarios::Placement;
use super::components::*;
use super::resources::{SimClock, WorldParams};
use bevy_ecs::prelude::*;
use glam::Vec2;

/// The entities of one crowd world, in MPE agent order.
#[derive(Clone, Debug)]
pub struct SimEntities {
    /// The robot.
    pub robot: Entity,
    /// The robot's goal point.
    pub robot_goal: Entity,
    /// Pedestrians by slot.
    pub peds: Vec<Entity>,
    /// Pedestrian goal points by slot.
    pub ped_goals: Vec<Entity>,
}

/// Spawns the robot, `n_slots` pedestrians and a goal point for each, all at the origin and at
/// rest; [`apply_placement`] places them.
pub fn spawn_crowd(world: &mut World, n_slots: usize) -> SimEntities {
    let radius = world
        .get_resource::<WorldParams>()
        .map_or(0.15, |p| p.agent_radius);
    let body = |index: usize, goal: Entity| {
        (
            AgentIndex(index),
            Position::default(),
            Velocity::default(),
            Radius(radius),
            Goal(goal),
            NativeAction::default(),
            Force::default(),
        )
    };
    let robot_goal = world.spawn((GoalPoint, Position::default())).id();
    let robot = world.spawn((Robot, Active, body(0, robot_goal))).id();
    let mut peds = Vec::with_capacity(n_slots);
    let mut ped_goals = Vec::with_capacity(n_slots);
    for slot in 0..n_slots {
        let goal = world.spawn((GoalPoint, Position::default())).id();
        peds.push(
            world
                .spawn((Pedestrian { slot }, body(slot + 1, goal)))
                .id(),
        );
        ped_goals.push(goal);
    }
    SimEntities {
        robot,
        robot_goal,
        peds,
        ped_goals,
    }
}

/// Starts an episode: the layout's agents at rest on their starts (a robot base facing its
/// goal), slots beyond the layout parked at `parked[slot − active]` with their goal on
/// themselves, the clock at 0.
pub fn apply_placement(world: &mut World, ents: &SimEntities, layout: &Placement, parked: &[Vec2]) {
    let active = layout.ped_pos.len();
    place(
        world,
        ents.robot,
        ents.robot_goal,
        layout.robot_pos,
        layout.robot_goal,
    );
    super::kinematics::face_goal(world, ents.robot, layout.robot_goal - layout.robot_pos);
    for slot in 0..ents.peds.len() {
        let (p, g) = if slot < active {
            (layout.ped_pos[slot], layout.ped_goal[slot])
        } else {
            let p = parked[slot - active];
            (p, p)
        };
        place(world, ents.peds[slot], ents.ped_goals[slot], p, g);
        let mut e = world.entity_mut(ents.peds[slot]);
        if slot < active {
            e.insert(Active);
        } else {
            e.remove::<Active>();
        }
    }
    world.insert_resource(SimClock::default());
}

fn place(world: &mut World, agent: Entity, goal: Entity, p: Vec2, g: Vec2) {
    let mut e = world.entity_mut(agent);
    e.insert((
        Position(p),
        Velocity(Vec2::ZERO),
        NativeAction::default(),
        Force::default(),
    ));
    world.entity_mut(goal).insert(Position(g));
}

/// Positions, velocities and goals of every agent in MPE order (robot first), as the golden
/// traces store them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WorldState {
    /// Positions, m.
    pub pos: Vec<Vec2>,
    /// Velocities, m/s.
    pub vel: Vec<Vec2>,
    /// Goals, m.
    pub goal: Vec<Vec2>,
}

/// Reads the state of every agent.
pub fn read_state(world: &World, ents: &SimEntities) -> WorldState {
    let agents = std::iter::once((ents.robot, ents.robot_goal)).chain(
        ents.peds
            .iter()
            .copied()
            .zip(ents.ped_goals.iter().copied()),
    );
    let mut s = WorldState::default();
    for (a, g) in agents {
        let pos = world.get::<Position>(a).map_or(Vec2::NAN, |p| p.0);
        s.pos.push(pos);
        s.vel
            .push(world.get::<Velocity>(a).map_or(Vec2::NAN, |v| v.0));
        s.goal
            .push(world.get::<Position>(g).map_or(Vec2::NAN, |p| p.0));
    }
    s
}

/// Overwrites positions, velocities and goals of the first `state.pos.len()` agents (for replay
/// from a recorded state). Activity is left as it is.
pub fn write_state(world: &mut World, ents: &SimEntities, state: &WorldState) {
    let agents: Vec<(Entity, Entity)> = std::iter::once((ents.robot, ents.robot_goal))
        .chain(
            ents.peds
                .iter()
                .copied()
                .zip(ents.ped_goals.iter().copied()),
        )
        .collect();
    for (i, (a, g)) in agents.into_iter().enumerate().take(state.pos.len()) {
        world
            .entity_mut(a)
            .insert((Position(state.pos[i]), Velocity(state.vel[i])));
        world.entity_mut(g).insert(Position(state.goal[i]));
    }
}
