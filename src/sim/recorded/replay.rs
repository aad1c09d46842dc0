//! A window of a recording as the world's pedestrians: each recorded pedestrian takes a free
//! slot when it enters the scene and gives it back when it leaves (parked otherwise), its
//! position interpolated at the simulator's clock and written after the physics step, so the
//! robot neither steers nor pushes it (non-reactive replay).

use super::recording::Recording;
use crate::sim::components::{Active, Position, Velocity};
use crate::sim::resources::SimClock;
use bevy_ecs::prelude::*;
use glam::{DVec2, Vec2};
use std::sync::Arc;

/// Default spatial scale, scene units per metre: the paper's world is a half-scale one (agent
/// radius 0.15, pedestrian desired speed 0.5, a 3–4 m arena), so a recorded human (radius ≈ 0.3
/// m, 1.0–1.5 m/s) maps onto it at 0.5 with time unscaled.
pub const DEFAULT_SCALE: f64 = 0.5;

/// Body radius of a recorded pedestrian, m (before scaling): 0.15 scene units at the default
/// scale, the paper's agent radius.
pub const RECORDED_BODY_RADIUS_M: f64 = 0.3;

/// Where free slot `slot` waits: the reference's parking base `(100 + 10·slot, 100 + 10·slot)`
/// (docs/reference-mode.md §4.4), without its jitter.
pub fn parked_spot(slot: usize) -> Vec2 {
    Vec2::splat((100.0 + 10.0 * slot as f64) as f32)
}

/// A recorded crowd as a scenario file holds it: the recording, the part of it episodes are
/// drawn from, and the map from metres to scene units.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplaySpec {
    /// The recording.
    pub recording: Arc<Recording>,
    /// Scene units per metre.
    pub scale: f64,
    /// Start of the usable part, s since the recording's first frame.
    pub t0: f64,
    /// Length of the usable part, s.
    pub duration: f64,
    /// Robot start–goal straight-line distance range, scene units.
    pub distance: (f32, f32),
    /// The recording's point that becomes the scene's origin (its bounding box's centre), m.
    pub origin: DVec2,
    /// Pedestrian slots: the most recorded pedestrians in the scene at once in the usable part.
    pub slots: usize,
}

impl ReplaySpec {
    /// Builds the spec; the origin is the recording's bounding-box centre.
    pub fn new(
        recording: Arc<Recording>,
        scale: f64,
        t0: f64,
        duration: f64,
        distance: (f32, f32),
    ) -> Self {
        let origin = (recording.min + recording.max) * 0.5;
        let slots = recording.max_concurrent(t0, t0 + duration);
        Self {
            recording,
            scale,
            t0,
            duration,
            distance,
            origin,
            slots,
        }
    }

    /// Metres of the recording → scene units:
    /// ```text
    /// q = s · (p − o)
    /// ```
    pub fn to_scene(&self, p: DVec2) -> Vec2 {
        ((p - self.origin) * self.scale).as_vec2()
    }

    /// A recorded pedestrian's body radius, scene units.
    pub fn body_radius(&self) -> f32 {
        (RECORDED_BODY_RADIUS_M * self.scale) as f32
    }

    /// Where track `k` is at recording time `t`, scene units (`None` outside its track).
    pub fn scene_position(&self, k: usize, t: f64) -> Option<Vec2> {
        self.recording.tracks[k]
            .position_at(t)
            .map(|p| self.to_scene(p))
    }
}

/// The replay of the current episode (inserted by the file world, restarted at every reset).
#[derive(Resource, Clone, Debug)]
pub struct ReplayCrowd {
    /// What is replayed.
    pub spec: Arc<ReplaySpec>,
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
    /// Tracks that may enter during the episode, by first sample.
    pending: Vec<usize>,
    /// Next of `pending` to enter.
    next: usize,
}

impl ReplayCrowd {
    /// A replay over these slots, not yet started.
    pub fn new(spec: Arc<ReplaySpec>, peds: Vec<Entity>, goals: Vec<Entity>, dt: f64) -> Self {
        let n = peds.len();
        Self {
            spec,
            peds,
            goals,
            dt,
            start: 0.0,
            present: vec![None; n],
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

    /// Frees the slots of tracks that left by `t`, then gives each track that entered by `t`
    /// the lowest free slot.
    fn assign(&mut self, t: f64) {
        let tracks = &self.spec.recording.tracks;
        for p in &mut self.present {
            if p.is_some_and(|k| !tracks[k].covers(t)) {
                *p = None;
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
    let end = start + max_steps as f64 * crowd.dt;
    let tracks = &crowd.spec.recording.tracks;
    let mut pending: Vec<usize> = (0..tracks.len())
        .filter(|&k| tracks[k].last() >= start && tracks[k].first() <= end)
        .collect();
    pending.sort_by(|&a, &b| {
        tracks[a]
            .first()
            .total_cmp(&tracks[b].first())
            .then(a.cmp(&b))
    });
    crowd.pending = pending;
    crowd.next = 0;
    crowd.start = start;
    crowd.present.iter_mut().for_each(|p| *p = None);
    place_crowd(world, crowd, start);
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

/// Assigns slots at `t` and writes every slot's state: a present track's interpolated
/// position, its velocity over the last step and its last recorded point as goal; a free slot
/// parked, inactive, at rest.
fn place_crowd(world: &mut World, mut crowd: ReplayCrowd, t: f64) {
    crowd.assign(t);
    let spec = Arc::clone(&crowd.spec);
    for (slot, (&ped, &goal)) in crowd.peds.iter().zip(&crowd.goals).enumerate() {
        let (pos, vel, target, active) = match crowd.present[slot] {
            Some(k) => {
                let track = &spec.recording.tracks[k];
                let p = track.position_at(t).unwrap_or(track.points[0]);
                let v = track.velocity_at(t, crowd.dt).unwrap_or(DVec2::ZERO) * spec.scale;
                let last = track.points[track.points.len() - 1];
                (spec.to_scene(p), v.as_vec2(), spec.to_scene(last), true)
            }
            None => (parked_spot(slot), Vec2::ZERO, parked_spot(slot), false),
        };
        let mut e = world.entity_mut(ped);
        e.insert((Position(pos), Velocity(vel)));
        if active {
            e.insert(Active);
        } else if e.contains::<Active>() {
            e.remove::<Active>();
        }
        world.entity_mut(goal).insert(Position(target));
    }
    world.insert_resource(crowd);
}
