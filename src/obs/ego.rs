//! Ego features: the robot's own state in the world frame (docs/reference-mode.md §8, indices 0–6).

use super::layout::{GOAL_DIR, GOAL_DIST, POS, VEL};
use crate::sim::math::norm_f32;
use glam::Vec2;

/// Unit goal direction and distance, f32:
/// ```text
/// dir = (g − p)/|g − p|  (or (0, 0) when |g − p| ≤ 1e-6),   dist = |g − p|
/// ```
pub fn goal_direction(p: Vec2, g: Vec2) -> (Vec2, f32) {
    let d = g - p;
    let dist = norm_f32(d);
    let dir = if dist > 1e-6 { d / dist } else { Vec2::ZERO };
    (dir, dist)
}

/// Writes v, p, goal direction and goal distance, unclipped.
pub fn fill_ego(out: &mut [f32], p: Vec2, v: Vec2, g: Vec2) {
    let (dir, dist) = goal_direction(p, g);
    out[VEL..VEL + 2].copy_from_slice(&v.to_array());
    out[POS..POS + 2].copy_from_slice(&p.to_array());
    out[GOAL_DIR..GOAL_DIR + 2].copy_from_slice(&dir.to_array());
    out[GOAL_DIST] = dist;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goal_direction_is_unit_or_zero_at_the_goal() {
        let (dir, dist) = goal_direction(Vec2::ZERO, Vec2::new(3.0, 4.0));
        assert_eq!((dir, dist), (Vec2::new(0.6, 0.8), 5.0));
        assert_eq!(goal_direction(Vec2::ONE, Vec2::ONE), (Vec2::ZERO, 0.0));
    }
}
