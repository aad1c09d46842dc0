//! From parsed TOML to a [`ScenarioFile`]: every value checked, names resolved, polygons
//! normalised counter-clockwise, regions and goals checked against arena and obstacles, and a
//! trial sampling on [`TRIAL_SEEDS`] seeds.

use super::error::ScenarioFileError;
use super::model::*;
use super::sampling::draw_file_task;
use super::sampling::{SamplingFailure, goal_is_free, sample_placement};
use super::schema::*;
use crate::sim::crowd_params::load_crowd_params;
use crate::sim::obstacles::{ObstacleShape, obstacle_bodies, signed_area2};
use crate::sim::pedestrian_model::PedestrianModel;
use crate::sim::recorded_crowds::tasks::{DEFAULT_DISTANCE, step_limit};
use crate::sim::recorded_crowds::{ReactiveMode, ReactiveSpec, ReplaySpec, load_recording};
use crate::sim::resources::WorldParams;
use crate::sim::rng::FastRng;
use glam::Vec2;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::Arc;

/// Seeds of the load-time trial sampling: a crowd that fails on any of them is rejected.
pub const TRIAL_SEEDS: u64 = 16;

/// Points per side of the grid that looks for free space in a region.
const REGION_GRID: usize = 9;

type Res<T> = Result<T, ScenarioFileError>;

struct Ctx<'a> {
    path: &'a Path,
}

impl Ctx<'_> {
    fn err<T>(&self, key: impl Into<String>, problem: impl Into<String>) -> Res<T> {
        Err(ScenarioFileError::Invalid {
            path: self.path.to_path_buf(),
            key: key.into(),
            problem: problem.into(),
        })
    }

    fn point(&self, key: &str, p: [f32; 2]) -> Res<Vec2> {
        if p.iter().all(|c| c.is_finite()) {
            Ok(Vec2::from_array(p))
        } else {
            self.err(key, "coordinates must be finite numbers")
        }
    }

    fn positive(&self, key: &str, x: f32) -> Res<f32> {
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            self.err(key, format!("must be a positive number of metres, got {x}"))
        }
    }
}

/// Parses and validates a scenario file's text; `path` names it in messages.
///
/// # Errors
/// See [`ScenarioFileError`]; the first problem found is reported.
pub fn parse_scenario(text: &str, path: &Path) -> Res<ScenarioFile> {
    let raw: RawScenario = toml::from_str(text).map_err(|e| {
        let start = e.span().map_or(0, |s| s.start.min(text.len()));
        let line = text[..start].matches('\n').count() + 1;
        let message = e.message().replace('\n', " ").trim().to_string();
        let message = if message.contains("untagged enum RawPlace") {
            "expected [x, y] or { region = \"NAME\" }".to_string()
        } else if message.contains("untagged enum RawCount") {
            "count: expected a whole number n or a range [lo, hi]".to_string()
        } else {
            message
        };
        ScenarioFileError::Parse {
            path: path.to_path_buf(),
            line,
            message,
        }
    })?;
    let cx = Ctx { path };
    // serde reads a pair off the front of a longer array: every pair is checked whole here
    if let Ok(table) = text.parse::<toml::Table>()
        && let Err((key, n)) = check_pairs(&toml::Value::Table(table), "")
    {
        return cx.err(
            key,
            format!("expected a pair [a, b] of two numbers, got {n} values"),
        );
    }
    if raw.schema != SCHEMA {
        return cx.err(
            "schema",
            format!("is '{}'; this version reads \"{SCHEMA}\"", raw.schema),
        );
    }
    if raw.name.trim().is_empty() {
        return cx.err("name", "must not be empty");
    }
    if raw.max_steps == 0 {
        return cx.err("max_steps", "must be at least 1");
    }
    let arena = arena(&cx, &raw.arena)?;
    let mut obstacles = Vec::new();
    for (i, o) in raw.obstacles.iter().enumerate() {
        obstacles.push(obstacle(&cx, &format!("obstacle[{i}]"), o)?);
    }
    let listed = obstacles.len();
    if arena.walls {
        obstacles.extend(arena.wall_segments());
    }
    let bodies = obstacle_bodies(&obstacles);
    let mut regions = BTreeMap::new();
    for (name, r) in &raw.regions {
        regions.insert(name.clone(), region(&cx, name, r, &arena)?);
    }
    let v = &raw.validation;
    if !(v.spawn_clearance.is_finite() && v.spawn_clearance >= 0.0) {
        return cx.err(
            "validation.spawn_clearance",
            "must be 0 or a positive number of metres",
        );
    }
    if v.max_sampling_tries == 0 {
        return cx.err("validation.max_sampling_tries", "must be at least 1");
    }
    let lidar = match &raw.observation.lidar {
        Some(l) => {
            let cfg = super::lidar::LidarConfig {
                rays: l.rays,
                range: l.range,
            };
            if let Err(problem) = cfg.check() {
                return cx.err("observation.lidar", problem);
            }
            Some(cfg)
        }
        None => None,
    };
    let mut file = ScenarioFile {
        name: raw.name.clone(),
        path: path.to_path_buf(),
        max_steps: raw.max_steps,
        arena,
        obstacles,
        robot: RobotSpec {
            radius: 0.15,
            start: Place::Point(Vec2::ZERO),
            goal: Place::Point(Vec2::ZERO),
            min_start_goal_distance: 0.0,
            kinematics: Default::default(),
        },
        fleet: Vec::new(),
        groups: Vec::new(),
        spawn_clearance: v.spawn_clearance,
        max_sampling_tries: v.max_sampling_tries,
        lidar,
        replay: None,
        crowd_params: None,
        bodies,
    };
    let free = FreeCheck {
        file: &file,
        listed,
    };
    let replaying = raw.crowd.replay.is_some();
    let robot = robot_spec(&cx, "robot", &raw.robot, &regions, &free, replaying)?;
    let mut fleet = Vec::new();
    for (i, r) in raw.robots.iter().enumerate() {
        let key = format!("robots[{i}]");
        if replaying {
            return cx.err(
                key,
                "a replay scenario has one robot, whose task rule draws its start and goal; remove [[robots]]",
            );
        }
        let spec = robot_spec(&cx, &key, r, &regions, &free, false)?;
        if !spec.kinematics.is_holonomic() {
            return cx.err(
                format!("{key}.kinematics"),
                "several robots move as the holonomic robot; remove kinematics (docs/multi-robot.md)",
            );
        }
        fleet.push(spec);
    }
    let mut groups = Vec::new();
    for (i, g) in raw.ped_groups.iter().enumerate() {
        groups.push(group(&cx, &format!("ped_group[{i}]"), g, &regions, &free)?);
    }
    let total: usize = groups.iter().map(|g: &PedGroup| g.count.1).sum();
    if total > MAX_FILE_PEDESTRIANS {
        return cx.err(
            "ped_group",
            format!("the groups hold up to {total} pedestrians; at most {MAX_FILE_PEDESTRIANS} are supported"),
        );
    }
    file.robot = robot;
    file.fleet = fleet;
    file.groups = groups;
    if let Some(p) = &raw.crowd.params {
        crowd_params(&cx, p, &mut file)?;
    }
    if let Some(r) = &raw.crowd.replay {
        if !file.groups.is_empty() {
            return cx.err(
                "ped_group",
                "a replay scenario's crowd is its recording; remove the [[ped_group]] tables or [crowd] replay",
            );
        }
        file.replay = Some(Arc::new(replay(&cx, r, &file)?));
        trial_tasks(&cx, &file)?;
        if let Some(w) = walkway_warning(&file) {
            eprintln!("warning: {}: {w}", path.display());
        }
        return Ok(file);
    }
    trial_sampling(&cx, &file)?;
    Ok(file)
}

fn arena(cx: &Ctx, a: &RawArena) -> Res<Arena> {
    let min = cx.point("arena.min", a.min)?;
    let max = cx.point("arena.max", a.max)?;
    if !(min.x < max.x && min.y < max.y) {
        return cx.err(
            "arena",
            format!("min {min} must lie below and left of max {max}"),
        );
    }
    Ok(Arena {
        min,
        max,
        walls: a.walls,
    })
}

fn obstacle(cx: &Ctx, key: &str, o: &RawObstacle) -> Res<ObstacleShape> {
    Ok(match o {
        RawObstacle::Circle { center, radius } => ObstacleShape::Circle {
            center: cx.point(&format!("{key}.center"), *center)?,
            radius: cx.positive(&format!("{key}.radius"), *radius)?,
        },
        RawObstacle::Box {
            center,
            half_extents,
            angle,
        } => {
            if !angle.is_finite() {
                return cx.err(format!("{key}.angle"), "must be a finite angle in radians");
            }
            ObstacleShape::Box {
                center: cx.point(&format!("{key}.center"), *center)?,
                half_extents: Vec2::new(
                    cx.positive(&format!("{key}.half_extents"), half_extents[0])?,
                    cx.positive(&format!("{key}.half_extents"), half_extents[1])?,
                ),
                angle: *angle,
            }
        }
        RawObstacle::Polyline { points, closed } => {
            let k = format!("{key}.points");
            let mut pts = points
                .iter()
                .map(|p| cx.point(&k, *p))
                .collect::<Res<Vec<_>>>()?;
            let need = if *closed { 3 } else { 2 };
            if pts.len() < need {
                return cx.err(
                    k,
                    format!(
                        "a {} polyline needs at least {need} points, got {}",
                        if *closed { "closed" } else { "open" },
                        pts.len()
                    ),
                );
            }
            if pts.windows(2).any(|w| w[0] == w[1]) {
                return cx.err(k, "two consecutive points are equal; remove the duplicate");
            }
            if *closed {
                let area = signed_area2(&pts);
                if area.abs() < 1e-6 {
                    return cx.err(
                        k,
                        "the closed polygon has no area; its points are collinear",
                    );
                }
                if area < 0.0 {
                    pts.reverse();
                }
            }
            ObstacleShape::Polyline {
                points: pts,
                closed: *closed,
            }
        }
    })
}

fn region(cx: &Ctx, name: &str, r: &RawRegion, arena: &Arena) -> Res<Region> {
    let key = format!("region.{name}");
    let kind = match r {
        RawRegion::Box { min, max } => {
            let (lo, hi) = (cx.point(&key, *min)?, cx.point(&key, *max)?);
            if !(lo.x <= hi.x && lo.y <= hi.y) {
                return cx.err(
                    &key,
                    format!("min {lo} must lie below and left of max {hi}"),
                );
            }
            RegionKind::Box { min: lo, max: hi }
        }
        RawRegion::Circle { center, radius } => RegionKind::Circle {
            center: cx.point(&format!("{key}.center"), *center)?,
            radius: cx.positive(&format!("{key}.radius"), *radius)?,
        },
        RawRegion::Point { at } => RegionKind::Point(cx.point(&format!("{key}.at"), *at)?),
    };
    let region = Region {
        name: name.to_string(),
        kind,
    };
    let (lo, hi) = region.bounds();
    if lo.x < arena.min.x || lo.y < arena.min.y || hi.x > arena.max.x || hi.y > arena.max.y {
        return cx.err(
            key,
            format!(
                "spans {lo}..{hi}, outside the arena {}..{}; move it inside",
                arena.min, arena.max
            ),
        );
    }
    Ok(region)
}

/// Checks regions and points for free space against the listed obstacles and the arena.
struct FreeCheck<'a> {
    file: &'a ScenarioFile,
    listed: usize,
}

impl FreeCheck<'_> {
    /// The listed obstacle that covers `p` for a disc of `radius` (walls are the arena's).
    fn blocking(&self, p: Vec2, radius: f32) -> Option<usize> {
        self.file.bodies[..self.listed]
            .iter()
            .find(|o| o.clearance(p, radius) < 0.0)
            .map(|o| o.index)
    }

    /// `Ok` if some point of `region` fits a disc of `radius`; else the problem.
    fn region_has_room(&self, region: &Region, radius: f32) -> Result<(), String> {
        let grid = region.grid(REGION_GRID);
        if grid.iter().any(|p| goal_is_free(self.file, *p, radius)) {
            return Ok(());
        }
        let centre = grid.get(grid.len() / 2).copied().unwrap_or_default();
        Err(match self.blocking(centre, radius) {
            Some(k) => format!(
                "region '{}' lies inside obstacle[{k}] for a body of radius {radius}; move the region or the obstacle",
                region.name
            ),
            None => format!(
                "region '{}' leaves no room for a body of radius {radius} inside the arena and clear of obstacles",
                region.name
            ),
        })
    }

    fn point_fits(&self, p: Vec2, radius: f32) -> Result<(), String> {
        if !self.file.arena.contains_disc(p, radius) {
            return Err(format!(
                "{p} is outside the arena {}..{} for a body of radius {radius}",
                self.file.arena.min, self.file.arena.max
            ));
        }
        match self.blocking(p, radius) {
            Some(k) => Err(format!(
                "{p} lies inside obstacle[{k}] for a body of radius {radius}"
            )),
            None => Ok(()),
        }
    }
}

fn lookup<'a>(
    cx: &Ctx,
    key: &str,
    regions: &'a BTreeMap<String, Region>,
    name: &str,
) -> Res<&'a Region> {
    match regions.get(name) {
        Some(r) => Ok(r),
        None => cx.err(
            key,
            format!(
                "names region '{name}', which is not defined; add [region.{name}] (defined: {})",
                if regions.is_empty() {
                    "none".to_string()
                } else {
                    regions.keys().cloned().collect::<Vec<_>>().join(", ")
                }
            ),
        ),
    }
}

fn place(
    cx: &Ctx,
    key: &str,
    p: &RawPlace,
    regions: &BTreeMap<String, Region>,
    free: &FreeCheck,
    radius: f32,
) -> Res<Place> {
    match p {
        RawPlace::Point(xy) => {
            let p = cx.point(key, *xy)?;
            free.point_fits(p, radius).or_else(|e| cx.err(key, e))?;
            Ok(Place::Point(p))
        }
        RawPlace::Region(r) => {
            let region = lookup(cx, key, regions, &r.region)?;
            free.region_has_room(region, radius)
                .or_else(|e| cx.err(key, e))?;
            Ok(Place::Region(region.clone()))
        }
    }
}

fn robot_spec(
    cx: &Ctx,
    prefix: &str,
    r: &RawRobot,
    regions: &BTreeMap<String, Region>,
    free: &FreeCheck,
    replaying: bool,
) -> Res<RobotSpec> {
    let radius = cx.positive(&format!("{prefix}.radius"), r.radius)?;
    if let Err(problem) = r.kinematics.check() {
        return cx.err(format!("{prefix}.kinematics"), problem);
    }
    if !(r.min_start_goal_distance.is_finite() && r.min_start_goal_distance >= 0.0) {
        return cx.err(
            format!("{prefix}.min_start_goal_distance"),
            "must be 0 or a positive number of metres",
        );
    }
    let mut places = [Place::Point(Vec2::ZERO), Place::Point(Vec2::ZERO)];
    for (what, given, out) in [("start", &r.start, 0), ("goal", &r.goal, 1)] {
        let key = format!("{prefix}.{what}");
        places[out] = match (given, replaying) {
            (Some(p), false) => place(cx, &key, p, regions, free, radius)?,
            (None, false) => {
                return cx.err(key, "missing; give [x, y] or { region = \"NAME\" }");
            }
            (Some(_), true) => {
                return cx.err(
                    key,
                    "a replay scenario draws the robot's start and goal by its task rule ([crowd] replay); remove it",
                );
            }
            (None, true) => Place::Point(Vec2::ZERO),
        };
    }
    let [start, goal] = places;
    if let (Place::Point(s), Place::Point(g)) = (&start, &goal)
        && !replaying
        && s.distance(*g) <= r.min_start_goal_distance
    {
        return cx.err(
            format!("{prefix}.min_start_goal_distance"),
            format!(
                "the fixed start and goal are {} m apart, not more than {}",
                s.distance(*g),
                r.min_start_goal_distance
            ),
        );
    }
    Ok(RobotSpec {
        radius,
        start,
        goal,
        min_start_goal_distance: r.min_start_goal_distance,
        kinematics: r.kinematics,
    })
}

fn group(
    cx: &Ctx,
    key: &str,
    g: &RawPedGroup,
    regions: &BTreeMap<String, Region>,
    free: &FreeCheck,
) -> Res<PedGroup> {
    let radius = cx.positive(&format!("{key}.radius"), g.radius)?;
    if !(g.speed.is_finite() && g.speed > 0.0) {
        return cx.err(
            format!("{key}.speed"),
            format!("must be a positive speed in m/s, got {}", g.speed),
        );
    }
    let count = match g.count {
        RawCount::Fixed(n) => (n as usize, n as usize),
        RawCount::Range([lo, hi]) if lo <= hi => (lo as usize, hi as usize),
        RawCount::Range([lo, hi]) => {
            return cx.err(
                format!("{key}.count"),
                format!("range [{lo}, {hi}] has lo > hi"),
            );
        }
    };
    let model: PedestrianModel = g
        .model
        .parse()
        .or_else(|e: String| cx.err(format!("{key}.model"), e))?;
    let on_goal = match g.on_goal.as_str() {
        "stop" => OnGoal::Stop,
        "respawn" => OnGoal::Respawn,
        "loop" => OnGoal::Loop,
        other => {
            return cx.err(
                format!("{key}.on_goal"),
                format!("is '{other}'; use \"stop\", \"respawn\" or \"loop\""),
            );
        }
    };
    let spawn = lookup(cx, &format!("{key}.spawn"), regions, &g.spawn.region)?.clone();
    free.region_has_room(&spawn, radius)
        .or_else(|e| cx.err(format!("{key}.spawn"), e))?;
    let target = match (&g.goal, &g.waypoints) {
        (Some(r), None) => {
            let k = format!("{key}.goal");
            let region = lookup(cx, &k, regions, &r.region)?.clone();
            free.region_has_room(&region, radius)
                .or_else(|e| cx.err(&k, e))?;
            Target::Region(region)
        }
        (None, Some(w)) => {
            let k = format!("{key}.waypoints");
            if w.is_empty() {
                return cx.err(k, "must list at least one [x, y]");
            }
            let mut pts = Vec::new();
            for (i, p) in w.iter().enumerate() {
                let ki = format!("{k}[{i}]");
                let p = cx.point(&ki, *p)?;
                free.point_fits(p, radius).or_else(|e| cx.err(&ki, e))?;
                pts.push(p);
            }
            Target::Waypoints(pts)
        }
        _ => {
            return cx.err(
                key,
                "give exactly one of goal = { region = … } or waypoints = [[x, y], …]",
            );
        }
    };
    Ok(PedGroup {
        name: g.name.clone(),
        count,
        model,
        spawn,
        target,
        on_goal,
        speed: g.speed,
        radius,
    })
}

/// `[crowd] params`: the parameter set read and checked (its path relative to the scenario
/// file's folder); the groups of its model take its desired-speed rule (a fixed v0 replaces
/// their speed, an `observed` factor multiplies it).
fn crowd_params(cx: &Ctx, p: &str, file: &mut ScenarioFile) -> Res<()> {
    let key = "crowd.params";
    let path = cx.path.parent().unwrap_or(Path::new("")).join(p);
    let params = load_crowd_params(&path).or_else(|e| cx.err(key, e.to_string()))?;
    let rule = params.speed_rule();
    for (i, g) in file.groups.iter_mut().enumerate() {
        if g.model != params.model() {
            continue;
        }
        let v = rule.speed(g.speed);
        if !(v.is_finite() && v > 0.0) {
            return cx.err(
                format!("ped_group[{i}].speed"),
                format!("{key} makes its desired speed {v}; it must stay positive"),
            );
        }
        g.speed = v;
    }
    file.crowd_params = Some(params);
    Ok(())
}

/// `[crowd] replay`: the recording read and checked (its path relative to the scenario file's
/// folder), the scale, the usable part inside the recording, the distance range.
fn replay(cx: &Ctx, r: &RawReplay, file: &ScenarioFile) -> Res<ReplaySpec> {
    let key = "crowd.replay";
    // the realism harness's range: below it a crowd collapses to a point, above it leaves
    // the finite numbers
    let (lo, hi) = (0.01, 100.0);
    if !(r.scale.is_finite() && r.scale >= lo && r.scale <= hi) {
        return cx.err(
            format!("{key}.scale"),
            format!(
                "must be a positive number of scene units per metre in [{lo}, {hi}] (the paper's is 0.5), got {}",
                r.scale
            ),
        );
    }
    let data = cx.path.parent().unwrap_or(Path::new("")).join(&r.file);
    let recording =
        load_recording(&data).or_else(|e| cx.err(format!("{key}.file"), e.to_string()))?;
    let end = recording.duration_s;
    let duration = r.duration.unwrap_or(end - r.t0);
    if !(r.t0.is_finite()
        && duration.is_finite()
        && r.t0 >= 0.0
        && duration > 0.0
        && r.t0 + duration <= end + 1e-9)
    {
        return cx.err(
            key,
            format!(
                "the window t0 = {} s, duration = {} s lies outside the recording {} (0–{end:.1} s)",
                r.t0, duration, recording.name
            ),
        );
    }
    let (lo, hi) = match r.distance {
        Some([lo, hi]) => (lo, hi),
        None => DEFAULT_DISTANCE,
    };
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && lo <= hi) {
        return cx.err(
            format!("{key}.distance"),
            format!("must be [lo, hi] with 0 < lo ≤ hi scene units, got [{lo}, {hi}]"),
        );
    }
    let longest = step_limit(hi) as f64 * WorldParams::default().dt;
    if longest > duration {
        return cx.err(
            key,
            format!("the longest episode ({longest:.1} s at distance {hi}) does not fit in the window of {duration} s"),
        );
    }
    if file.max_steps < step_limit(hi) {
        return cx.err(
            "max_steps",
            format!(
                "is {}; a replay's episodes take up to {} steps at distance {hi} (raise max_steps)",
                file.max_steps,
                step_limit(hi)
            ),
        );
    }
    let reactive = match &r.reactive {
        Some(x) => Some(reactive(cx, x)?),
        None => None,
    };
    let spec = ReplaySpec::new(Arc::new(recording), r.scale, r.t0, duration, (lo, hi))
        .with_reactive(reactive);
    if spec.slots == 0 {
        return cx.err(key, "no recorded pedestrian is in the window");
    }
    if spec.slots > MAX_FILE_PEDESTRIANS {
        return cx.err(
            key,
            format!("{} pedestrians are in the scene at once; at most {MAX_FILE_PEDESTRIANS} are supported", spec.slots),
        );
    }
    Ok(spec)
}

/// `[crowd] replay.reactive`: the model that takes over near the robot and its radius.
fn reactive(cx: &Ctx, r: &RawReactive) -> Res<ReactiveSpec> {
    let key = "crowd.replay.reactive";
    let model: PedestrianModel = r
        .model
        .parse()
        .or_else(|e: String| cx.err(format!("{key}.model"), e))?;
    let mode = match r.mode.as_deref() {
        None | Some("hand_over") => ReactiveMode::HandOver,
        Some("full") => ReactiveMode::Full,
        Some(other) => {
            return cx.err(
                format!("{key}.mode"),
                format!(
                    "'{}' is not a mode; use \"hand_over\" (with radius: those near the robot) or \"full\" (every pedestrian from its entry)",
                    other.escape_debug()
                ),
            );
        }
    };
    let radius = match (mode, r.radius) {
        (ReactiveMode::Full, None) => 0.0,
        (ReactiveMode::Full, Some(_)) => {
            return cx.err(
                format!("{key}.radius"),
                "a fully reactive replay steers every pedestrian from its entry; remove radius (it is the hand-over's)".to_string(),
            );
        }
        (ReactiveMode::HandOver, None) => {
            return cx.err(
                format!("{key}.radius"),
                "the hand-over needs its radius in scene units (e.g. radius = 1.0), or mode = \"full\" to steer everyone".to_string(),
            );
        }
        (ReactiveMode::HandOver, Some(radius)) => radius,
    };
    if !(radius.is_finite() && radius > 0.0) && mode == ReactiveMode::HandOver {
        return cx.err(
            format!("{key}.radius"),
            format!(
                "must be a positive hand-over distance in scene units (e.g. 1.0), got {radius}"
            ),
        );
    }
    Ok(ReactiveSpec {
        model,
        radius,
        mode,
    })
}

/// The first array of scalars that is not a pair (its key and length): every such array of
/// `throng.scenario/1` is a point, a size or a range; arrays of pairs and of tables are walked.
fn check_pairs(v: &toml::Value, key: &str) -> Result<(), (String, usize)> {
    let sub = |k: &str| {
        if key.is_empty() {
            k.to_string()
        } else {
            format!("{key}.{k}")
        }
    };
    match v {
        toml::Value::Table(t) => t.iter().try_for_each(|(k, x)| check_pairs(x, &sub(k))),
        toml::Value::Array(a) if a.iter().all(|x| x.is_table() || x.is_array()) => a
            .iter()
            .enumerate()
            .try_for_each(|(i, x)| check_pairs(x, &format!("{key}[{i}]"))),
        toml::Value::Array(a) if a.len() != 2 => Err((key.to_string(), a.len())),
        _ => Ok(()),
    }
}

/// A replay's task rule tried on [`TRIAL_SEEDS`] seeds, as the layouts of other files are.
fn trial_tasks(cx: &Ctx, file: &ScenarioFile) -> Res<()> {
    let Some(spec) = &file.replay else {
        return Ok(());
    };
    for seed in 0..TRIAL_SEEDS {
        if draw_file_task(file, spec, &mut FastRng::new(seed)).is_none() {
            let cover = largest_cover(file)
                .filter(|&(_, share)| share >= 0.25)
                .map(|(i, share)| {
                    format!(
                        "; obstacle {i} ([[obstacle]] number {}) covers {:.0} % of the arena",
                        i + 1,
                        100.0 * share
                    )
                })
                .unwrap_or_default();
            return cx.err(
                "crowd.replay",
                format!(
                    "the task rule found no free robot start within max_sampling_tries = {} (trial seed {seed}){cover}; shorten distance, shrink the obstacles or enlarge the arena",
                    file.max_sampling_tries
                ),
            );
        }
    }
    Ok(())
}

/// The obstacle that covers the largest share of the arena (index, share), from a 64 × 64 grid
/// of points; `None` without obstacles.
fn largest_cover(file: &ScenarioFile) -> Option<(usize, f64)> {
    const N: usize = 64;
    let obstacles = obstacle_bodies(&file.obstacles);
    let size = file.arena.max - file.arena.min;
    let mut counts = vec![0usize; obstacles.len()];
    for i in 0..N {
        for j in 0..N {
            let p = file.arena.min
                + size * glam::Vec2::new((i as f32 + 0.5) / N as f32, (j as f32 + 0.5) / N as f32);
            for (k, o) in obstacles.iter().enumerate() {
                counts[k] += usize::from(o.project(p).distance < 0.0);
            }
        }
    }
    counts
        .iter()
        .enumerate()
        .max_by_key(|&(_, c)| *c)
        .map(|(k, &c)| (k, c as f64 / (N * N) as f64))
}

/// Share of a replay's recorded rows above which an obstacle is said to stand on a walkway:
/// the shipped outlines hold at most 0.2 % (`tests/replay_outlines.rs`).
pub const WALKWAY_SHARE: f64 = 0.002;

/// A warning when more than [`WALKWAY_SHARE`] of the recording's rows lie inside the file's
/// obstacles: the recorded people walk through them (they are replayed, not steered), so the
/// outline is likely drawn over a walkway.
pub fn walkway_warning(file: &ScenarioFile) -> Option<String> {
    let spec = file.replay.as_ref()?;
    if file.obstacles.is_empty() {
        return None;
    }
    let obstacles = obstacle_bodies(&file.obstacles);
    let (mut rows, mut inside) = (0usize, vec![0usize; obstacles.len()]);
    for track in &spec.recording.tracks {
        for &p in &track.points {
            rows += 1;
            let q = spec.to_scene(p);
            if let Some(k) = obstacles.iter().position(|o| o.project(q).distance < 0.0) {
                inside[k] += 1;
            }
        }
    }
    let total: usize = inside.iter().sum();
    if rows == 0 || (total as f64) <= WALKWAY_SHARE * rows as f64 {
        return None;
    }
    let (k, &most) = inside.iter().enumerate().max_by_key(|&(_, c)| *c)?;
    Some(format!(
        "{total} of {rows} recorded rows ({:.1} %) lie inside obstacles, {most} inside obstacle {k} ([[obstacle]] number {}): the recorded people walk through it; check its outline (the shipped outlines hold at most {:.1} %)",
        100.0 * total as f64 / rows as f64,
        k + 1,
        100.0 * WALKWAY_SHARE
    ))
}

fn trial_sampling(cx: &Ctx, file: &ScenarioFile) -> Res<()> {
    for seed in 0..TRIAL_SEEDS {
        let mut rng = FastRng::new(seed);
        let Err(fail) = sample_placement(file, &mut rng) else {
            continue;
        };
        let tries = file.max_sampling_tries;
        let fix = "enlarge the region, lower the count or validation.spawn_clearance, or raise validation.max_sampling_tries";
        return match fail {
            SamplingFailure::Robot { what } => cx.err(
                format!("robot.{what}"),
                format!("no free {what} found within max_sampling_tries = {tries} (trial seed {seed}); {fix}"),
            ),
            SamplingFailure::Pedestrian { group, index, count, what } => {
                let g = &file.groups[group];
                let region = match (what, &g.target) {
                    ("goal", Target::Region(r)) => &r.name,
                    _ => &g.spawn.name,
                };
                cx.err(
                    format!("ped_group[{group}].{}", if what == "start" { "spawn" } else { "goal" }),
                    format!(
                        "could not place the {what} of pedestrian {} of {count} ('{}') in region '{region}' within max_sampling_tries = {tries} (trial seed {seed}); {fix}",
                        index + 1,
                        g.name
                    ),
                )
            }
        };
    }
    Ok(())
}
