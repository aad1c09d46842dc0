//! A window of a recording as the world's pedestrians: each recorded pedestrian takes a free
//! slot when it enters the scene and gives it back when it leaves (parked otherwise), its
//! position interpolated at the simulator's clock and written after the physics step, so the
//! robot neither steers nor pushes it (non-reactive replay), unless the replay is reactive and
//! the pedestrian near the robot (`reactive`).

use super::reactive::{SlotMode, catch_up_speed, is_away, lookahead_goal, next_mode};
use super::spec::ReplaySpec;
use super::tasks::ReplayTask;
use crate::sim::components::{Active, DesiredSpeed, Position, Replayed, Velocity};
use crate::sim::resources::SimClock;
use bevy_ecs::prelude::*;
use glam::{DVec2, Vec2};
use std::sync::Arc;

/// Where free slot `slot` waits: the reference's parking base `(100 + 10·slot, 100 + 10·slot)`
/// (docs/reference-mode.md §4.4), without its jitter.
pub fn parked_spot(slot: usize) -> Vec2 {
    Vec2::splat((100.0 + 10.0 * slot as f64) as f32)
}

/// The replay of the current episode (inserted by the file world, restarted at every reset).
#[derive(Resource, Clone, Debug)]
pub struct ReplayCrowd {
    /// What is replayed.
    pub spec: Arc<ReplaySpec>,
    /// The robot (the reactive hand-over measures from it).
    pub robot: Entity,
    /// Pedestrian entities by slot.
    pub peds: Vec<Entity>,
    /// Their goal markers by slot.
    pub goals: Vec<Entity>,
    /// Simulator step, s.
    pub dt: f64,
    /// Recording time of the episode's first state, s.
    pub start: f64,
    /// Track in each slot (`None`: parked).
    pub present: Vec<Option<usize>>,
    /// Whether each slot walks its track or is steered (always on track without `reactive`).
    pub mode: Vec<SlotMode>,
    /// Steps each slot's reactive walker has been away from the robot (0 on its track).
    pub away_steps: Vec<u32>,
    /// The share of its desired speed a steered walker settles at in this world
    /// ([`super::reactive::steady_speed_share`]); 1 until the world's file sets it.
    pub speed_share: f64,
    /// Tracks that may enter during the episode, by first sample.
    pending: Vec<usize>,
    /// Next of `pending` to enter.
    next: usize,
}

impl ReplayCrowd {
    /// A replay over these slots around `robot`, not yet started.
    pub fn new(
        spec: Arc<ReplaySpec>,
        robot: Entity,
        peds: Vec<Entity>,
        goals: Vec<Entity>,
        dt: f64,
    ) -> Self {
        let n = peds.len();
        Self {
            spec,
            robot,
            peds,
            goals,
            dt,
            start: 0.0,
            present: vec![None; n],
            mode: vec![SlotMode::OnTrack; n],
            away_steps: vec![0; n],
            speed_share: 1.0,
            pending: Vec::new(),
            next: 0,
        }
    }

    /// Recording time after `step` steps of the episode, s.
    pub fn time_at(&self, step: u32) -> f64 {
        self.start + step as f64 * self.dt
    }

    /// Recorded pedestrians in the scene now.
    pub fn present_count(&self) -> usize {
        self.present.iter().filter(|p| p.is_some()).count()
    }

    /// Reactive pedestrians in the scene now.
    pub fn reactive_count(&self) -> usize {
        self.present
            .iter()
            .zip(&self.mode)
            .filter(|(p, m)| p.is_some() && **m == SlotMode::Reactive)
            .count()
    }

    /// Frees the slots of tracks that left by `t`, then gives each track that entered by `t`
    /// the lowest free slot.
    fn assign(&mut self, t: f64) {
        let tracks = &self.spec.recording.tracks;
        for (p, m) in self.present.iter_mut().zip(&mut self.mode) {
            if p.is_some_and(|k| !tracks[k].covers(t)) {
                *p = None;
                *m = SlotMode::OnTrack;
            }
        }
        while let Some(&k) = self.pending.get(self.next) {
            if tracks[k].first() > t {
                break;
            }
            self.next += 1;
            if !tracks[k].covers(t) {
                continue;
            }
            match self.present.iter().position(Option::is_none) {
                Some(slot) => self.present[slot] = Some(k),
                // NOTE: slots are the window's most concurrent tracks, so this does not happen.
                None => eprintln!(
                    "warning: {}: no free slot for pedestrian {} at {t:.2} s",
                    self.spec.recording.name, tracks[k].id
                ),
            }
        }
    }
}

/// Starts the episode's replay at recording time `start`, for an episode of at most
/// `max_steps` steps, and places the crowd as it is at `start`.
pub fn start_replay(world: &mut World, start: f64, max_steps: u32) {
    let Some(mut crowd) = world.remove_resource::<ReplayCrowd>() else {
        return;
    };
    crowd.pending = pending_tracks(&crowd.spec, start, start + max_steps as f64 * crowd.dt);
    crowd.next = 0;
    crowd.start = start;
    crowd.present.iter_mut().for_each(|p| *p = None);
    crowd.mode.iter_mut().for_each(|m| *m = SlotMode::OnTrack);
    crowd.away_steps.iter_mut().for_each(|a| *a = 0);
    place_crowd(world, crowd, start);
}

/// The tracks in the scene at some time in `[start, end]`, by first sample (then index).
fn pending_tracks(spec: &ReplaySpec, start: f64, end: f64) -> Vec<usize> {
    let tracks = &spec.recording.tracks;
    let mut pending: Vec<usize> = (0..tracks.len())
        .filter(|&k| tracks[k].last() >= start && tracks[k].first() <= end)
        .collect();
    pending.sort_by(|&a, &b| {
        tracks[a]
            .first()
            .total_cmp(&tracks[b].first())
            .then(a.cmp(&b))
    });
    pending
}

/// A replay's mid-episode state, for an env snapshot (`--resume`): the episode's task and the
/// slots' state.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ReplaySnapshot {
    /// Recording time of the episode's first state, s.
    pub start: f64,
    /// The episode's step limit (it bounds the tracks that may enter).
    pub max_steps: u32,
    /// The task's robot start, goal and busiest point, scene units.
    pub task_points: [[f32; 2]; 3],
    /// Tracks entered so far (of the episode's pending list).
    pub next: usize,
    /// Track in each slot, −1 for a free one (TOML has no null).
    pub present: Vec<i64>,
    /// Mode of each slot.
    pub mode: Vec<SlotMode>,
    /// Steps each slot's reactive walker has been away from the robot (absent in snapshots
    /// written before the rule that rejoins after [`super::reactive::REJOIN_AFTER_S`]: zeros).
    #[serde(default)]
    pub away_steps: Vec<u32>,
}

impl ReplaySnapshot {
    /// The episode's task.
    pub fn task(&self) -> ReplayTask {
        let [start, goal, busiest] = self.task_points.map(Vec2::from_array);
        ReplayTask {
            start_time: self.start,
            start,
            goal,
            max_steps: self.max_steps,
            busiest,
        }
    }
}

/// The replay's state now, in the episode of `task` (`None` outside a replay).
pub fn save_replay(world: &World, task: &ReplayTask) -> Option<ReplaySnapshot> {
    let c = world.get_resource::<ReplayCrowd>()?;
    Some(ReplaySnapshot {
        start: c.start,
        max_steps: task.max_steps,
        task_points: [task.start, task.goal, task.busiest].map(|p| p.to_array()),
        next: c.next,
        present: c
            .present
            .iter()
            .map(|p| p.map_or(-1, |k| k as i64))
            .collect(),
        mode: c.mode.clone(),
        away_steps: c.away_steps.clone(),
    })
}

/// Restores a saved replay state over the world's current positions (written first from the
/// same snapshot): slots, modes, and each slot's markers, goal and desired speed as the step
/// that saved it left them; nothing moves.
pub fn restore_replay(world: &mut World, snap: &ReplaySnapshot) {
    let Some(mut crowd) = world.remove_resource::<ReplayCrowd>() else {
        return;
    };
    let end = snap.start + snap.max_steps as f64 * crowd.dt;
    crowd.pending = pending_tracks(&crowd.spec, snap.start, end);
    crowd.start = snap.start;
    crowd.next = snap.next;
    crowd.present = snap
        .present
        .iter()
        .map(|&k| usize::try_from(k).ok())
        .collect();
    crowd.mode.clone_from(&snap.mode);
    crowd.away_steps.clone_from(&snap.away_steps);
    crowd.away_steps.resize(crowd.peds.len(), 0);
    let t = crowd.time_at(world.resource::<SimClock>().step);
    for slot in 0..crowd.peds.len() {
        let ped = crowd.peds[slot];
        let own = world.get::<Position>(ped).map_or(Vec2::ZERO, |p| p.0);
        mark_slot(world, &crowd, slot, t, own);
    }
    world.insert_resource(crowd);
}

/// Moves every slot to where the recording has it after this step (runs after the physics
/// step and the clamp, before contacts: the robot meets the recorded positions).
pub fn drive_replay(world: &mut World) {
    let Some(crowd) = world.remove_resource::<ReplayCrowd>() else {
        return;
    };
    let step = world.resource::<SimClock>().step + 1;
    let t = crowd.time_at(step);
    place_crowd(world, crowd, t);
}

/// Assigns slots at `t`, decides each slot's mode (`reactive`), and writes every slot's
/// state: a track's interpolated position, its velocity over the last step and its last
/// recorded point as goal; a reactive pedestrian keeps the state the physics gave it and heads
/// for its look-ahead goal; a free slot parked, inactive, at rest.
fn place_crowd(world: &mut World, mut crowd: ReplayCrowd, t: f64) {
    crowd.assign(t);
    let spec = Arc::clone(&crowd.spec);
    let robot = world
        .get::<Position>(crowd.robot)
        .map_or(Vec2::ZERO, |p| p.0);
    for slot in 0..crowd.peds.len() {
        let ped = crowd.peds[slot];
        let own = world.get::<Position>(ped).map_or(Vec2::ZERO, |p| p.0);
        let was = crowd.mode[slot];
        if let (Some(k), Some(reactive)) = (crowd.present[slot], &spec.reactive) {
            let recorded = spec.scene_position(k, t).unwrap_or(own);
            let away_s = f64::from(crowd.away_steps[slot]) * crowd.dt;
            crowd.mode[slot] = next_mode(
                was,
                reactive,
                spec.body_radius(),
                (robot, own, recorded),
                away_s,
            );
            let away = crowd.mode[slot] == SlotMode::Reactive
                && was == SlotMode::Reactive
                && is_away(reactive, robot, own, recorded);
            crowd.away_steps[slot] = if away { crowd.away_steps[slot] + 1 } else { 0 };
        } else {
            crowd.away_steps[slot] = 0;
        }
        let steered = was == SlotMode::Reactive && crowd.mode[slot] == SlotMode::Reactive;
        let (pos, vel) = match crowd.present[slot] {
            // steered through this step: the physics' state
            Some(_) if steered => (own, world.get::<Velocity>(ped).map_or(Vec2::ZERO, |v| v.0)),
            // on its track, or handed over or back just now: the recording's state
            Some(k) => {
                let track = &spec.recording.tracks[k];
                let p = track.position_at(t).unwrap_or(track.points[0]);
                let v = track.velocity_at(t, crowd.dt).unwrap_or(DVec2::ZERO) * spec.scale;
                (spec.to_scene(p), v.as_vec2())
            }
            None => (parked_spot(slot), Vec2::ZERO),
        };
        world.entity_mut(ped).insert((Position(pos), Velocity(vel)));
        mark_slot(world, &crowd, slot, t, pos);
    }
    world.insert_resource(crowd);
}

/// A slot's markers and goal for the next step, given its position `pos`: on its track,
/// `Active` and [`Replayed`] (no steering), its track's last point as goal; reactive, `Active`
/// only, its look-ahead goal and catch-up speed; free, neither (its goal parked with it).
fn mark_slot(world: &mut World, crowd: &ReplayCrowd, slot: usize, t: f64, pos: Vec2) {
    let spec = &crowd.spec;
    let (ped, goal) = (crowd.peds[slot], crowd.goals[slot]);
    let target = match (crowd.present[slot], crowd.mode[slot]) {
        (Some(k), SlotMode::OnTrack) => {
            let track = &spec.recording.tracks[k];
            world.entity_mut(ped).insert((Active, Replayed));
            spec.to_scene(track.points[track.points.len() - 1])
        }
        (Some(k), SlotMode::Reactive) => {
            let g = lookahead_goal(spec, k, t);
            let speed = DesiredSpeed(catch_up_speed(pos, g, spec.scale, crowd.speed_share));
            let mut e = world.entity_mut(ped);
            e.insert((Active, speed));
            e.remove::<Replayed>();
            g
        }
        (None, _) => {
            let mut e = world.entity_mut(ped);
            e.remove::<(Active, Replayed)>();
            parked_spot(slot)
        }
    };
    world.entity_mut(goal).insert(Position(target));
}
