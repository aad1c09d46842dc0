//! Pedestrian routes of file scenarios: waypoints in order and what happens at the goal
//! (`stop`, `respawn`, `loop`), applied after each step with their own random stream.
//!
//! The reference scenarios spawn no [`Route`], so [`advance_routes`] does nothing there.

use crate::sim::components::{
    Active, DesiredSpeed, Goal, GoalPoint, Pedestrian, Position, Radius, Robot, Velocity,
};
use crate::sim::rng::FastRng;
use crate::sim::scenario_files::{
    FilePlacement, OnGoal, ScenarioFile, Target, draw_free, goal_is_free, spawn_is_free,
};
use crate::sim::world::SimEntities;
use bevy_ecs::prelude::*;
use glam::Vec2;
use std::sync::Arc;

/// A pedestrian counts as at its goal within this centre distance, m (the robot's tolerance).
pub const ROUTE_GOAL_TOLERANCE: f32 = 0.2;

/// The scenario file a world was built from (its arena, obstacles and groups).
#[derive(Resource, Clone, Debug)]
pub struct ActiveScenario(pub Arc<ScenarioFile>);

/// The in-episode stream of respawns and loops, seeded from the layout stream at reset.
#[derive(Resource, Clone, Debug)]
pub struct RouteRng(pub FastRng, pub u64);

/// One active pedestrian's route state, for an env snapshot.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RoutedPed {
    /// Index of its group in the file.
    pub group: usize,
    /// Body radius, m.
    pub radius: f32,
    /// Desired speed, m/s.
    pub speed: f64,
    /// Current waypoint.
    pub next: usize,
    /// Heading back to the spawn region.
    pub returning: bool,
}

/// The route state of a file-scenario episode mid-way (what [`apply_routes`] set up and
/// [`advance_routes`] changed since), so a restored env goes on exactly (`--resume`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RouteSnapshot {
    /// The active pedestrians, by slot.
    pub peds: Vec<RoutedPed>,
    /// Seed of the route stream.
    pub rng_seed: u64,
    /// Draws taken from it.
    pub rng_draws: u64,
}

/// The route state of the first `active` pedestrian slots (`None` outside file scenarios).
pub fn save_routes(world: &World, ents: &SimEntities, active: usize) -> Option<RouteSnapshot> {
    let rng = world.get_resource::<RouteRng>()?;
    let peds = ents.peds[..active]
        .iter()
        .map(|&e| {
            let e = world.entity(e);
            let route = e.get::<Route>()?;
            Some(RoutedPed {
                group: route.group,
                radius: e.get::<Radius>()?.0,
                speed: e.get::<DesiredSpeed>()?.0,
                next: route.next,
                returning: route.returning,
            })
        })
        .collect::<Option<Vec<_>>>()?;
    Some(RouteSnapshot {
        peds,
        rng_seed: rng.1,
        rng_draws: rng.0.draws(),
    })
}

/// Restores [`save_routes`]: each active slot's radius, speed and route, the other slots the
/// plain reference body, and the route stream at its position.
pub fn restore_routes(
    world: &mut World,
    ents: &SimEntities,
    snap: &RouteSnapshot,
    default_radius: f32,
) {
    set_routes(world, ents, &snap.peds, default_radius);
    let mut rng = FastRng::new(snap.rng_seed);
    rng.discard(snap.rng_draws);
    world.insert_resource(RouteRng(rng, snap.rng_seed));
}

/// Where an active file-scenario pedestrian is headed.
#[derive(Component, Clone, Debug, PartialEq)]
pub struct Route {
    /// Index of its group in the file.
    pub group: usize,
    /// Current waypoint (waypoint routes).
    pub next: usize,
    /// Heading back to the spawn region (`loop` with a goal region).
    pub returning: bool,
}

/// Gives the active pedestrians of a file layout their radius, speed and route, and resets
/// the inactive slots to the plain reference body.
pub fn apply_routes(
    world: &mut World,
    ents: &SimEntities,
    layout: &FilePlacement,
    default_radius: f32,
) {
    let starts: Vec<RoutedPed> = layout
        .peds
        .iter()
        .map(|plan| RoutedPed {
            group: plan.group,
            radius: plan.radius,
            speed: plan.speed,
            next: 0,
            returning: false,
        })
        .collect();
    set_routes(world, ents, &starts, default_radius);
    world.insert_resource(RouteRng(FastRng::new(layout.route_seed), layout.route_seed));
}

/// Slot k < `peds.len()` gets `peds[k]`'s body and route, the others the plain reference body.
fn set_routes(world: &mut World, ents: &SimEntities, peds: &[RoutedPed], default_radius: f32) {
    for (slot, &e) in ents.peds.iter().enumerate() {
        let mut ped = world.entity_mut(e);
        match peds.get(slot) {
            Some(p) => {
                ped.insert((
                    Radius(p.radius),
                    DesiredSpeed(p.speed),
                    Route {
                        group: p.group,
                        next: p.next,
                        returning: p.returning,
                    },
                ));
            }
            None => {
                ped.insert(Radius(default_radius));
                ped.remove::<(DesiredSpeed, Route)>();
            }
        }
    }
}

/// What reaching the goal leads to.
enum Arrival {
    Goal(Vec2),
    Respawn,
}

/// Moves each active pedestrian that reached its goal on along its route, in slot order:
/// the next waypoint, or at the end `stop` (keep the goal), `loop` (first waypoint, or a
/// fresh point of the region it came from) or `respawn` (a free spawn point at rest and the
/// route from its start). A respawn or loop that finds no free point within
/// `max_sampling_tries` leaves the pedestrian as it is and tries again next step.
#[expect(
    clippy::type_complexity,
    reason = "one query per role keeps the borrows disjoint"
)]
pub fn advance_routes(
    scenario: Option<Res<ActiveScenario>>,
    rng: Option<ResMut<RouteRng>>,
    mut peds: Query<
        (
            Entity,
            &Pedestrian,
            &mut Position,
            &mut Velocity,
            &Goal,
            &Radius,
            &mut Route,
        ),
        With<Active>,
    >,
    robot: Query<(&Position, &Radius), (With<Robot>, Without<Pedestrian>)>,
    mut goals: Query<&mut Position, (With<GoalPoint>, Without<Pedestrian>, Without<Robot>)>,
) {
    let (Some(scenario), Some(mut rng)) = (scenario, rng) else {
        return;
    };
    let file = &*scenario.0;
    let tries = file.max_sampling_tries;
    let mut order: Vec<(usize, Entity, Vec2, f32)> = peds
        .iter()
        .map(|(e, ped, pos, _, _, r, _)| (ped.slot, e, pos.0, r.0))
        .collect();
    order.sort_by_key(|o| o.0);
    let mut bodies: Vec<(Vec2, f32)> = robot.iter().map(|(p, r)| (p.0, r.0)).collect();
    let first_ped = bodies.len();
    bodies.extend(order.iter().map(|o| (o.2, o.3)));
    for (k, &(_, e, _, _)) in order.iter().enumerate() {
        let Ok((_, _, mut pos, mut vel, goal, radius, mut route)) = peds.get_mut(e) else {
            continue;
        };
        let Ok(mut goal_pos) = goals.get_mut(goal.0) else {
            continue;
        };
        if pos.0.distance(goal_pos.0) >= ROUTE_GOAL_TOLERANCE {
            continue;
        }
        let group = &file.groups[route.group];
        let arrival = match (&group.target, group.on_goal) {
            (Target::Waypoints(w), _) if route.next + 1 < w.len() => {
                route.next += 1;
                Some(Arrival::Goal(w[route.next]))
            }
            (_, OnGoal::Stop) => None,
            (_, OnGoal::Respawn) => Some(Arrival::Respawn),
            (Target::Waypoints(w), OnGoal::Loop) => {
                route.next = 0;
                Some(Arrival::Goal(w[0]))
            }
            (Target::Region(goal_region), OnGoal::Loop) => {
                let region = if route.returning {
                    goal_region
                } else {
                    &group.spawn
                };
                let g = draw_free(region, tries, &mut rng.0, |q| {
                    goal_is_free(file, q, radius.0)
                });
                if g.is_some() {
                    route.returning = !route.returning;
                }
                g.map(Arrival::Goal)
            }
        };
        match arrival {
            None => {}
            Some(Arrival::Goal(g)) => goal_pos.0 = g,
            Some(Arrival::Respawn) => {
                let others: Vec<(Vec2, f32)> = bodies
                    .iter()
                    .enumerate()
                    .filter(|(j, _)| *j != first_ped + k)
                    .map(|(_, b)| *b)
                    .collect();
                let Some(p) = draw_free(&group.spawn, tries, &mut rng.0, |q| {
                    spawn_is_free(file, q, radius.0, &others)
                }) else {
                    continue;
                };
                let g = match &group.target {
                    Target::Waypoints(w) => Some(w[0]),
                    Target::Region(r) => {
                        draw_free(r, tries, &mut rng.0, |q| goal_is_free(file, q, radius.0))
                    }
                };
                pos.0 = p;
                vel.0 = Vec2::ZERO;
                bodies[first_ped + k].0 = p;
                route.next = 0;
                route.returning = false;
                if let Some(g) = g {
                    goal_pos.0 = g;
                }
            }
        }
    }
}
