//! Wrapper post-processing of the step (docs/reference-mode.md §1.3): NaN guard and the hard ±2 clamp.

use crate::sim::components::{Active, Position, Velocity};
use crate::sim::resources::{ArenaBounds, WorldParams};
use bevy_ecs::prelude::*;

/// REFERENCE: a position or velocity with any NaN component becomes zero (docs/reference-mode.md §1.3 step 1).
pub fn guard_non_finite(mut bodies: Query<(&mut Position, &mut Velocity)>) {
    for (mut pos, mut vel) in &mut bodies {
        if pos.0.is_nan() {
            pos.0 = glam::Vec2::ZERO;
        }
        if vel.0.is_nan() {
            vel.0 = glam::Vec2::ZERO;
        }
    }
}

/// Clamps one axis to `[−limit, limit]`; returns the clamped position and velocity, the
/// velocity zeroed when the position was outside.
pub fn clamp_axis(p: f32, v: f32, limit: f32) -> (f32, f32) {
    let c = p.clamp(-limit, limit);
    if c != p { (c, 0.0) } else { (p, v) }
}

/// Clamps one axis to `[lo, hi]` (a scenario file's arena), zeroing the velocity when the
/// position was outside, as [`clamp_axis`] does for the reference's symmetric square.
pub fn clamp_axis_to(p: f32, v: f32, lo: f32, hi: f32) -> (f32, f32) {
    let c = p.clamp(lo, hi);
    if c != p { (c, 0.0) } else { (p, v) }
}

/// Clamps active agents (robot and active pedestrians) to the arena (docs/reference-mode.md §1.3 step 2): the
/// file's [`ArenaBounds`] when present, else `±arena_clamp`. Parked inactive slots are left
/// alone.
pub fn clamp_to_arena(
    params: Res<WorldParams>,
    bounds: Option<Res<ArenaBounds>>,
    mut bodies: Query<(&mut Position, &mut Velocity), With<Active>>,
) {
    if let Some(b) = bounds {
        for (mut pos, mut vel) in &mut bodies {
            let (px, vx) = clamp_axis_to(pos.0.x, vel.0.x, b.min.x, b.max.x);
            let (py, vy) = clamp_axis_to(pos.0.y, vel.0.y, b.min.y, b.max.y);
            pos.0 = glam::Vec2::new(px, py);
            vel.0 = glam::Vec2::new(vx, vy);
        }
        return;
    }
    let limit = params.arena_clamp;
    for (mut pos, mut vel) in &mut bodies {
        let (px, vx) = clamp_axis(pos.0.x, vel.0.x, limit);
        let (py, vy) = clamp_axis(pos.0.y, vel.0.y, limit);
        pos.0 = glam::Vec2::new(px, py);
        vel.0 = glam::Vec2::new(vx, vy);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamp_zeroes_only_the_clipped_axis() {
        assert_eq!(clamp_axis(2.5, 1.0, 2.0), (2.0, 0.0));
        assert_eq!(clamp_axis(-2.0, -1.0, 2.0), (-2.0, -1.0));
        assert_eq!(clamp_axis(0.3, 1.0, 2.0), (0.3, 1.0));
        assert_eq!(clamp_axis_to(-3.5, -1.0, -3.0, 1.0), (-3.0, 0.0));
        assert_eq!(clamp_axis_to(0.5, 1.0, -3.0, 1.0), (0.5, 1.0));
    }
}
