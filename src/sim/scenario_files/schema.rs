//! The TOML schema `throng.scenario/1`, as serde reads it: every table denies unknown keys,
//! so a typo is an error naming the key, never a silently ignored setting.

use serde::Deserialize;
use std::collections::BTreeMap;

/// The schema tag every file must carry.
pub const SCHEMA: &str = "throng.scenario/1";

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawScenario {
    /// Must be [`SCHEMA`].
    pub schema: String,
    /// Name used in result CSVs and recordings.
    pub name: String,
    /// Steps before truncation.
    #[serde(default = "default_max_steps")]
    pub max_steps: u32,
    /// The arena box.
    pub arena: RawArena,
    /// `[[obstacle]]` tables.
    #[serde(default, rename = "obstacle")]
    pub obstacles: Vec<RawObstacle>,
    /// `[region.NAME]` tables.
    #[serde(default, rename = "region")]
    pub regions: BTreeMap<String, RawRegion>,
    /// The robot.
    pub robot: RawRobot,
    /// `[[robots]]`: the start and goal rules of robots 1, 2, … when several robots share the
    /// crowd (docs/multi-robot.md); robot k uses entry k − 1, or the last one when there are
    /// fewer, or `[robot]`'s without any.
    #[serde(default)]
    pub robots: Vec<RawRobot>,
    /// `[[ped_group]]` tables.
    #[serde(default, rename = "ped_group")]
    pub ped_groups: Vec<RawPedGroup>,
    /// Sampling settings.
    #[serde(default)]
    pub validation: RawValidation,
    /// Optional extra observation features.
    #[serde(default)]
    pub observation: RawObservation,
    /// `[crowd]`: a recorded crowd in place of pedestrian groups.
    #[serde(default)]
    pub crowd: RawCrowd,
}

fn default_max_steps() -> u32 {
    100
}

/// `[arena]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawArena {
    /// Lower-left corner `[x, y]`, m.
    pub min: [f32; 2],
    /// Upper-right corner `[x, y]`, m.
    pub max: [f32; 2],
    /// Whether the bounds are collidable walls (four segments); they always clamp centres.
    #[serde(default)]
    pub walls: bool,
}

/// One `[[obstacle]]`.
#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum RawObstacle {
    /// A disc.
    Circle {
        /// `[x, y]`, m.
        center: [f32; 2],
        /// m.
        radius: f32,
    },
    /// A rotated rectangle.
    Box {
        /// `[x, y]`, m.
        center: [f32; 2],
        /// `[hx, hy]`, m.
        half_extents: [f32; 2],
        /// Counter-clockwise rotation, rad.
        #[serde(default)]
        angle: f32,
    },
    /// A chain of segments, or a solid polygon when `closed`.
    Polyline {
        /// `[[x, y], …]`, m.
        points: Vec<[f32; 2]>,
        /// Joins last to first and fills the inside.
        #[serde(default)]
        closed: bool,
    },
}

/// One `[region.NAME]`.
#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase", deny_unknown_fields)]
pub enum RawRegion {
    /// Axis-aligned box, uniform sampling.
    Box {
        /// `[x, y]`, m.
        min: [f32; 2],
        /// `[x, y]`, m.
        max: [f32; 2],
    },
    /// Disc, uniform sampling (by rejection in its bounding box).
    Circle {
        /// `[x, y]`, m.
        center: [f32; 2],
        /// m.
        radius: f32,
    },
    /// One point.
    Point {
        /// `[x, y]`, m.
        at: [f32; 2],
    },
}

/// `{ region = "NAME" }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionRef {
    /// A key of `[region]`.
    pub region: String,
}

/// `[x, y]` or `{ region = "NAME" }`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum RawPlace {
    /// A fixed point.
    Point([f32; 2]),
    /// Sampled in a region.
    Region(RegionRef),
}

/// `[robot]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawRobot {
    /// m (the reference's 0.15 by default).
    #[serde(default = "default_radius")]
    pub radius: f32,
    /// Start (required, except in a replay, whose task rule draws it).
    #[serde(default)]
    pub start: Option<RawPlace>,
    /// Goal (as `start`).
    #[serde(default)]
    pub goal: Option<RawPlace>,
    /// Sampled goals lie farther than this from the start, m.
    #[serde(default)]
    pub min_start_goal_distance: f32,
    /// `kinematics = { model = "unicycle", v_max = 1.0 }`: the robot's base
    /// (docs/kinematics.md; default holonomic, the paper's).
    #[serde(default)]
    pub kinematics: crate::sim::kinematics::Kinematics,
}

fn default_radius() -> f32 {
    0.15
}

fn default_speed() -> f64 {
    0.5
}

/// `count = n` or `count = [lo, hi]` (drawn per episode, inclusive).
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum RawCount {
    /// Exactly n.
    Fixed(u32),
    /// U{lo..=hi}.
    Range([u32; 2]),
}

/// One `[[ped_group]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPedGroup {
    /// Group name (for messages and recordings).
    pub name: String,
    /// How many.
    pub count: RawCount,
    /// `sfm` (default) or `orca`.
    #[serde(default = "default_model")]
    pub model: String,
    /// Where they spawn.
    pub spawn: RegionRef,
    /// Where they go (exclusive with `waypoints`).
    #[serde(default)]
    pub goal: Option<RegionRef>,
    /// The points they visit in order (exclusive with `goal`).
    #[serde(default)]
    pub waypoints: Option<Vec<[f32; 2]>>,
    /// `stop` (default), `respawn` or `loop`.
    #[serde(default = "default_on_goal")]
    pub on_goal: String,
    /// Desired speed, m/s.
    #[serde(default = "default_speed")]
    pub speed: f64,
    /// Body radius, m.
    #[serde(default = "default_radius")]
    pub radius: f32,
}

fn default_model() -> String {
    "sfm".into()
}

fn default_on_goal() -> String {
    "stop".into()
}

/// `[validation]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawValidation {
    /// Extra free space between spawned bodies and around obstacles, m.
    #[serde(default)]
    pub spawn_clearance: f32,
    /// Candidates drawn per body before the file is rejected.
    #[serde(default = "default_tries")]
    pub max_sampling_tries: usize,
}

impl Default for RawValidation {
    fn default() -> Self {
        Self {
            spawn_clearance: 0.0,
            max_sampling_tries: default_tries(),
        }
    }
}

fn default_tries() -> usize {
    100
}

/// `[observation]`: extras appended after the paper's 115 values; empty by default.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawObservation {
    /// `lidar = { rays = 32, range = 3.0 }`.
    #[serde(default)]
    pub lidar: Option<RawLidar>,
}

/// The inline `lidar` table (`expecting`: a type error shows the expected form).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, expecting = "a table { rays, range }")]
pub struct RawLidar {
    /// Rays over the full turn.
    pub rays: usize,
    /// Reach, m.
    pub range: f32,
}

/// `[crowd]`: where the pedestrians come from when not from `[[ped_group]]`.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCrowd {
    /// `replay = { file, scale, t0, duration, distance, reactive }`: a recorded crowd.
    #[serde(default)]
    pub replay: Option<RawReplay>,
    /// `params = "…toml"`: a `throng.crowd/1` parameter set (e.g. `assets/crowds/ucy_sfm.toml`)
    /// for the pedestrians of its model, relative to the scenario file's folder (or absolute).
    #[serde(default)]
    pub params: Option<String>,
}

/// The `replay` table (`expecting`: a type error shows the expected form).
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table { file, scale, t0, duration, distance, reactive }"
)]
pub struct RawReplay {
    /// The recording, relative to the scenario file's folder (or absolute).
    pub file: String,
    /// Scene units per metre (`recorded_crowds::DEFAULT_SCALE`, 0.5).
    #[serde(default = "default_scale")]
    pub scale: f64,
    /// Start of the part episodes are drawn from, s since the first frame.
    #[serde(default)]
    pub t0: f64,
    /// Its length, s (to the end of the recording by default).
    #[serde(default)]
    pub duration: Option<f64>,
    /// Robot start–goal distance range `[lo, hi]`, scene units (`recorded_crowds::tasks::DEFAULT_DISTANCE`).
    #[serde(default)]
    pub distance: Option<[f32; 2]>,
    /// `reactive = { model, radius }`: hand pedestrians near the robot to SFM or ORCA.
    #[serde(default)]
    pub reactive: Option<RawReactive>,
}

/// The `reactive` table of a replay.
#[derive(Debug, Deserialize)]
#[serde(
    deny_unknown_fields,
    expecting = "a table { model, radius } or { model, mode = \"full\" }"
)]
pub struct RawReactive {
    /// `sfm`, `orca` or `ttc`.
    pub model: String,
    /// Hand-over radius around the robot, scene units (the hand-over only).
    #[serde(default)]
    pub radius: Option<f32>,
    /// `hand_over` (the default: those near the robot) or `full` (everyone, from their entry).
    #[serde(default)]
    pub mode: Option<String>,
}

fn default_scale() -> f64 {
    crate::sim::recorded_crowds::DEFAULT_SCALE
}
