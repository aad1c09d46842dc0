//! A validated scenario file: what the simulator builds a world from.

use crate::sim::crowd_params::CrowdParams;
use crate::sim::obstacles::{Obstacle, ObstacleShape};
use crate::sim::pedestrian_model::PedestrianModel;
use crate::sim::recorded_crowds::ReplaySpec;
use crate::sim::rng::ScenarioRng;
use glam::Vec2;
use std::path::PathBuf;
use std::sync::Arc;

/// Most pedestrians a scenario file may hold (slots of its world; the observation still sees
/// the 24 nearest).
pub const MAX_FILE_PEDESTRIANS: usize = 128;

/// The arena box; centres are clamped into it, and with `walls` its sides are obstacles.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arena {
    /// Lower-left corner, m.
    pub min: Vec2,
    /// Upper-right corner, m.
    pub max: Vec2,
    /// Sides are collidable.
    pub walls: bool,
}

impl Arena {
    /// Whether a disc of `radius` at `p` lies inside.
    pub fn contains_disc(&self, p: Vec2, radius: f32) -> bool {
        p.x >= self.min.x + radius
            && p.x <= self.max.x - radius
            && p.y >= self.min.y + radius
            && p.y <= self.max.y - radius
    }

    /// The four sides as segment obstacles (counter-clockwise from the bottom).
    pub fn wall_segments(&self) -> Vec<ObstacleShape> {
        let (a, c) = (self.min, self.max);
        let corners = [a, Vec2::new(c.x, a.y), c, Vec2::new(a.x, c.y)];
        (0..4)
            .map(|i| ObstacleShape::Polyline {
                points: vec![corners[i], corners[(i + 1) % 4]],
                closed: false,
            })
            .collect()
    }
}

/// The shape of a named region.
#[derive(Clone, Debug, PartialEq)]
pub enum RegionKind {
    /// Axis-aligned box.
    Box {
        /// m.
        min: Vec2,
        /// m.
        max: Vec2,
    },
    /// Disc.
    Circle {
        /// m.
        center: Vec2,
        /// m.
        radius: f32,
    },
    /// One point.
    Point(Vec2),
}

/// A named region.
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Its key in `[region]`.
    pub name: String,
    /// Its shape.
    pub kind: RegionKind,
}

impl Region {
    /// One candidate point: a box draws x then y, a disc draws x then y in its bounding box
    /// and returns `None` outside the disc (the caller counts it as a failed try), a point
    /// draws nothing.
    pub fn draw(&self, rng: &mut impl ScenarioRng) -> Option<Vec2> {
        match &self.kind {
            RegionKind::Box { min, max } => {
                let x = rng.uniform(min.x as f64, max.x as f64);
                let y = rng.uniform(min.y as f64, max.y as f64);
                Some(Vec2::new(x as f32, y as f32))
            }
            RegionKind::Circle { center, radius } => {
                let r = *radius as f64;
                let x = rng.uniform(-r, r);
                let y = rng.uniform(-r, r);
                (x * x + y * y <= r * r)
                    .then(|| Vec2::new((center.x as f64 + x) as f32, (center.y as f64 + y) as f32))
            }
            RegionKind::Point(p) => Some(*p),
        }
    }

    /// Whether the region is one point (sampling it twice gives the same place).
    pub fn is_point(&self) -> bool {
        matches!(self.kind, RegionKind::Point(_))
    }

    /// Bounding box (min, max), m.
    pub fn bounds(&self) -> (Vec2, Vec2) {
        match &self.kind {
            RegionKind::Box { min, max } => (*min, *max),
            RegionKind::Circle { center, radius } => (
                *center - Vec2::splat(*radius),
                *center + Vec2::splat(*radius),
            ),
            RegionKind::Point(p) => (*p, *p),
        }
    }

    /// A grid of `k × k` points covering the region (its points only, for the disc).
    pub fn grid(&self, k: usize) -> Vec<Vec2> {
        let (lo, hi) = self.bounds();
        let mut out = Vec::new();
        for i in 0..k {
            for j in 0..k {
                let t = |n: usize| {
                    if k == 1 {
                        0.5
                    } else {
                        n as f32 / (k - 1) as f32
                    }
                };
                let p = lo + (hi - lo) * Vec2::new(t(i), t(j));
                let keep = match &self.kind {
                    RegionKind::Circle { center, radius } => p.distance(*center) <= *radius,
                    _ => true,
                };
                if keep {
                    out.push(p);
                }
            }
        }
        out
    }
}

/// A start or goal: fixed, or sampled in a region.
#[derive(Clone, Debug, PartialEq)]
pub enum Place {
    /// Fixed point, m.
    Point(Vec2),
    /// Sampled in this region.
    Region(Region),
}

/// The robot.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotSpec {
    /// m.
    pub radius: f32,
    /// Start.
    pub start: Place,
    /// Goal.
    pub goal: Place,
    /// Sampled goals lie farther than this from the start, m.
    pub min_start_goal_distance: f32,
    /// The robot's base (`[robot] kinematics`; holonomic unless the file says otherwise).
    pub kinematics: crate::sim::kinematics::Kinematics,
}

/// Where a pedestrian group heads.
#[derive(Clone, Debug, PartialEq)]
pub enum Target {
    /// A point sampled in a region.
    Region(Region),
    /// These points in order.
    Waypoints(Vec<Vec2>),
}

/// What a pedestrian does at its (last) goal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnGoal {
    /// Keeps its goal (the reference's behaviour: it lingers there).
    Stop,
    /// Reappears at a fresh spawn point and starts its route again.
    Respawn,
    /// Waypoints: back to the first; a goal region: walks back to a fresh point of its spawn
    /// region, then to the goal region again.
    Loop,
}

/// A pedestrian group.
#[derive(Clone, Debug, PartialEq)]
pub struct PedGroup {
    /// Name.
    pub name: String,
    /// Count drawn per episode from `lo..=hi`.
    pub count: (usize, usize),
    /// Steering model.
    pub model: PedestrianModel,
    /// Spawn region.
    pub spawn: Region,
    /// Goal region or waypoints.
    pub target: Target,
    /// Behaviour at the goal.
    pub on_goal: OnGoal,
    /// Desired speed v0, m/s.
    pub speed: f64,
    /// Body radius, m.
    pub radius: f32,
}

/// A validated scenario file.
#[derive(Clone, Debug)]
pub struct ScenarioFile {
    /// Its `name`.
    pub name: String,
    /// Where it was read from.
    pub path: PathBuf,
    /// Steps before truncation.
    pub max_steps: u32,
    /// The arena.
    pub arena: Arena,
    /// The listed obstacles, polygons counter-clockwise, then the arena walls if any.
    pub obstacles: Vec<ObstacleShape>,
    /// The robot.
    pub robot: RobotSpec,
    /// `[[robots]]`: the rules of robots 1, 2, … of a several-robot env ([`ScenarioFile::robot_rule`]).
    pub fleet: Vec<RobotSpec>,
    /// Pedestrian groups.
    pub groups: Vec<PedGroup>,
    /// Extra free space around spawned bodies, m.
    pub spawn_clearance: f32,
    /// Candidates per body.
    pub max_sampling_tries: usize,
    /// The `[observation] lidar` range sensor, if the file asks for one.
    pub lidar: Option<super::lidar::LidarConfig>,
    /// `[crowd] replay`: a recorded crowd (then `groups` is empty and the robot's start and
    /// goal come from the task rule, `recorded_crowds::tasks`).
    pub replay: Option<Arc<ReplaySpec>>,
    /// `[crowd] params`: the parameters of the pedestrians of its model (their groups' speeds
    /// already follow its desired-speed rule).
    pub crowd_params: Option<CrowdParams>,
    /// The parry2d form of `obstacles` (derived, for sampling checks).
    pub(crate) bodies: Vec<Obstacle>,
}

impl PartialEq for ScenarioFile {
    fn eq(&self, other: &Self) -> bool {
        // NOTE: `bodies` is derived from `obstacles`.
        self.name == other.name
            && self.path == other.path
            && self.max_steps == other.max_steps
            && self.arena == other.arena
            && self.obstacles == other.obstacles
            && self.robot == other.robot
            && self.fleet == other.fleet
            && self.groups == other.groups
            && self.spawn_clearance == other.spawn_clearance
            && self.max_sampling_tries == other.max_sampling_tries
            && self.lidar == other.lidar
            && self.replay == other.replay
            && self.crowd_params == other.crowd_params
    }
}

impl ScenarioFile {
    /// The start and goal rule of robot `k` of several: `[robot]` for robot 0, then
    /// `[[robots]]` entry k − 1 (the last entry for robots beyond the list; `[robot]` without
    /// a list).
    pub fn robot_rule(&self, k: usize) -> &RobotSpec {
        match k {
            0 => &self.robot,
            _ => self
                .fleet
                .get(k - 1)
                .or(self.fleet.last())
                .unwrap_or(&self.robot),
        }
    }

    /// Pedestrian slots of its world: the largest possible crowd.
    pub fn max_pedestrians(&self) -> usize {
        self.groups.iter().map(|g| g.count.1).sum::<usize>()
            + self.replay.as_ref().map_or(0, |r| r.slots)
    }

    /// The world's steering model: the first group's (the SFM without groups); groups with
    /// another model steer their own pedestrians (`steering::model_of`).
    pub fn pedestrian_model(&self) -> PedestrianModel {
        self.groups
            .first()
            .map_or(PedestrianModel::Sfm, |g| g.model)
    }

    /// The same scenario with `n` pedestrians in all, shared among the groups in proportion
    /// to their largest counts (largest remainders first; counts fixed), for benchmarks that
    /// sweep the crowd size. Not re-validated: a crowd too dense for its regions is reported
    /// by the episode sampler.
    pub fn with_pedestrians(&self, n: usize) -> Self {
        let total = self.max_pedestrians().max(1);
        let mut out = self.clone();
        let shares: Vec<(usize, f64)> = self
            .groups
            .iter()
            .map(|g| {
                let exact = n as f64 * g.count.1 as f64 / total as f64;
                (exact.floor() as usize, exact - exact.floor())
            })
            .collect();
        let mut counts: Vec<usize> = shares.iter().map(|s| s.0).collect();
        let mut order: Vec<usize> = (0..shares.len()).collect();
        order.sort_by(|&a, &b| shares[b].1.total_cmp(&shares[a].1).then(a.cmp(&b)));
        let missing = n.saturating_sub(counts.iter().sum());
        for &g in order
            .iter()
            .cycle()
            .take(if order.is_empty() { 0 } else { missing })
        {
            counts[g] += 1;
        }
        for (g, c) in out.groups.iter_mut().zip(counts) {
            g.count = (c, c);
        }
        out
    }

    /// The obstacles as parry2d bodies.
    pub fn obstacle_bodies(&self) -> &[Obstacle] {
        &self.bodies
    }

    /// Smallest clearance of a disc at `p` to any obstacle, m (+inf without obstacles), and
    /// the index of that obstacle.
    pub fn obstacle_clearance(&self, p: Vec2, radius: f32) -> (f32, Option<usize>) {
        self.bodies
            .iter()
            .map(|o| (o.clearance(p, radius), Some(o.index)))
            .fold((f32::INFINITY, None), |a, b| {
                // NOTE: a NaN clearance counts as blocked, never as free.
                let b = if b.0.is_nan() {
                    (f32::NEG_INFINITY, b.1)
                } else {
                    b
                };
                if b.0 < a.0 { b } else { a }
            })
    }
}
