//! The `circle` scenario (docs/reference-mode.md §4.2, `init_circle_scenario`).

use super::placement::Placement;
use crate::sim::rng::ScenarioRng;
use glam::Vec2;
use std::f64::consts::PI;

/// Circle radius, m.
pub const CIRCLE_RADIUS: f64 = 1.0;

/// M = N + 1 agents at `θ_k = 2πk/M + U(−0.05, 0.05)` (one vector of M draws); the robot on
/// radius 1, pedestrian k on `1 + U(−0.05, 0.05)` (one draw each, in order); every goal at the
/// antipode on radius 1.
pub fn circle_placement(active: usize, rng: &mut impl ScenarioRng) -> Placement {
    let m = active + 1;
    let theta: Vec<f64> = (0..m)
        .map(|k| 2.0 * PI * k as f64 / m as f64 + rng.uniform(-0.05, 0.05))
        .collect();
    let on_circle = |r: f64, th: f64| Vec2::new((r * th.cos()) as f32, (r * th.sin()) as f32);
    let mut layout = Placement {
        robot_pos: on_circle(CIRCLE_RADIUS, theta[0]),
        robot_goal: on_circle(CIRCLE_RADIUS, theta[0] + PI),
        ..Placement::default()
    };
    for &th in &theta[1..] {
        let r = CIRCLE_RADIUS + rng.uniform(-0.05, 0.05);
        layout.ped_pos.push(on_circle(r, th));
        layout.ped_goal.push(on_circle(CIRCLE_RADIUS, th + PI));
    }
    layout
}
