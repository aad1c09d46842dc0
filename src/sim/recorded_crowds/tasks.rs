//! The robot's episodes in a recorded crowd, drawn by one seeded rule.
//!
//! Draw order per episode (from the env's layout stream): the start–goal distance
//! `d ~ U(lo, hi)`, the window start `t_s ~ U(t0, t0 + duration − T)` with `T = steps(d)·dt`;
//! the window's busiest point `c` (the most recorded pedestrians within [`BUSY_RADIUS`],
//! summed over the window every [`BUSY_SAMPLE_S`], on a [`BUSY_GRID`] grid of points far
//! enough inside the arena that any heading fits); then headings `θ ~ U(0, 2π)` until the start
//! `c − (d/2)·u(θ)` is free (no recorded pedestrian within contact distance plus
//! [`START_CLEARANCE`] at `t_s`, clear of obstacles) and the goal `c + (d/2)·u(θ)` clear of
//! obstacles. A window without a free heading in `tries` draws is redrawn from its distance.

use super::spec::ReplaySpec;
use crate::sim::rng::ScenarioRng;
use glam::Vec2;

/// Steps per scene unit of start–goal distance: the paper's 100 steps for the 2.2-unit side of
/// its spawn square (docs/reference-mode.md §4.1, §5).
pub const STEPS_PER_UNIT: f64 = 100.0 / 2.2;

/// Default start–goal distance range, scene units: around the 2.2-unit side of the paper's
/// spawn square.
pub const DEFAULT_DISTANCE: (f32, f32) = (1.8, 2.6);

/// Radius of the neighbourhood whose pedestrians make a point busy, scene units.
pub const BUSY_RADIUS: f32 = 0.75;

/// Spacing of the candidate busiest points, scene units.
pub const BUSY_GRID: f32 = 0.25;

/// Sampling interval of the window when counting, s.
pub const BUSY_SAMPLE_S: f64 = 1.0;

/// Free space between the robot's start and any recorded pedestrian, scene units.
pub const START_CLEARANCE: f32 = 0.1;

/// The step limit of a task of straight-line distance `d` (scene units):
/// ```text
/// steps = ⌈STEPS_PER_UNIT · d⌉
/// ```
pub fn step_limit(d: f32) -> u32 {
    (STEPS_PER_UNIT * d as f64).ceil() as u32
}

/// One episode of the robot in a recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayTask {
    /// Recording time of the first state, s.
    pub start_time: f64,
    /// Robot start, scene units.
    pub start: Vec2,
    /// Robot goal, scene units.
    pub goal: Vec2,
    /// Step limit ([`step_limit`] of the distance).
    pub max_steps: u32,
    /// The window's busiest point, scene units.
    pub busiest: Vec2,
}

/// The arena and the robot the rule places, and the obstacles it avoids.
pub struct TaskArea<'a> {
    /// Arena lower-left, scene units.
    pub min: Vec2,
    /// Arena upper-right.
    pub max: Vec2,
    /// Robot radius.
    pub robot_radius: f32,
    /// Whether a disc of the robot's radius at a point is clear of obstacles.
    pub clear: &'a dyn Fn(Vec2) -> bool,
}

/// The point of the window with the most recorded pedestrians within [`BUSY_RADIUS`] (summed
/// over samples every [`BUSY_SAMPLE_S`]; ties: the first in grid order, rows bottom to top),
/// among grid points at least `margin` inside the arena. `None`: no such point, or nobody.
pub fn busiest_point(
    spec: &ReplaySpec,
    area: &TaskArea,
    margin: f32,
    window: (f64, f64),
) -> Option<Vec2> {
    let lo = area.min + Vec2::splat(margin);
    let hi = area.max - Vec2::splat(margin);
    if lo.x > hi.x || lo.y > hi.y {
        return None;
    }
    let samples = ((window.1 - window.0) / BUSY_SAMPLE_S).floor() as usize + 1;
    let mut people: Vec<Vec2> = Vec::new();
    for i in 0..samples {
        let t = window.0 + i as f64 * BUSY_SAMPLE_S;
        people.extend((0..spec.recording.tracks.len()).filter_map(|k| spec.scene_position(k, t)));
    }
    let nx = ((hi.x - lo.x) / BUSY_GRID).floor() as usize + 1;
    let ny = ((hi.y - lo.y) / BUSY_GRID).floor() as usize + 1;
    let r2 = BUSY_RADIUS * BUSY_RADIUS;
    let mut best: Option<(usize, Vec2)> = None;
    for j in 0..ny {
        for i in 0..nx {
            let c = lo + Vec2::new(i as f32, j as f32) * BUSY_GRID;
            let n = people
                .iter()
                .filter(|p| p.distance_squared(c) <= r2)
                .count();
            if n > 0 && best.is_none_or(|(m, _)| n > m) {
                best = Some((n, c));
            }
        }
    }
    best.map(|(_, c)| c)
}

/// Draws one task (module docs), at most `tries` windows of `tries` headings each.
pub fn draw_task(
    spec: &ReplaySpec,
    area: &TaskArea,
    dt: f64,
    tries: usize,
    rng: &mut impl ScenarioRng,
) -> Option<ReplayTask> {
    let contact = area.robot_radius + spec.body_radius() + START_CLEARANCE;
    for _ in 0..tries {
        let d = rng.uniform(spec.distance.0 as f64, spec.distance.1 as f64) as f32;
        let max_steps = step_limit(d);
        let length = max_steps as f64 * dt;
        let latest = spec.t0 + spec.duration - length;
        let start_time = if latest > spec.t0 {
            rng.uniform(spec.t0, latest)
        } else {
            spec.t0
        };
        let margin = d / 2.0 + area.robot_radius;
        let Some(c) = busiest_point(spec, area, margin, (start_time, start_time + length)) else {
            continue;
        };
        let crowd: Vec<Vec2> = (0..spec.recording.tracks.len())
            .filter_map(|k| spec.scene_position(k, start_time))
            .collect();
        for _ in 0..tries {
            let theta = rng.uniform(0.0, std::f64::consts::TAU) as f32;
            let u = Vec2::new(theta.cos(), theta.sin()) * (d / 2.0);
            let (start, goal) = (c - u, c + u);
            if (area.clear)(start)
                && (area.clear)(goal)
                && crowd.iter().all(|p| p.distance(start) > contact)
            {
                return Some(ReplayTask {
                    start_time,
                    start,
                    goal,
                    max_steps,
                    busiest: c,
                });
            }
        }
    }
    None
}
