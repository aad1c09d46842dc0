//! Soft contact between bodies and static obstacles: MPE's agent–agent law (docs/reference-mode.md §1.2 step 2)
//! with the obstacle's surface in place of the other body.

use super::soft_contact::logaddexp0;
use crate::sim::components::{Active, Force, Position, Radius};
use crate::sim::obstacles::Obstacle;
use crate::sim::resources::WorldParams;
use bevy_ecs::prelude::*;
use glam::Vec2;

/// Contact force on a disc of radius `r` whose centre lies `d` from an obstacle's surface
/// (signed, negative inside), along the outward `normal`, f32 like the agent law:
/// ```text
/// pen = k·logaddexp(0, −(d − r)/k),   f = c·n·pen
/// ```
/// `k` the margin (1e-3), `c` the stiffness (100). For two bodies the agent law uses the centre
/// distance against the radius sum; here the surface distance against the one radius.
pub fn obstacle_contact_force(d: f32, normal: Vec2, r: f32, k: f32, c: f32) -> Vec2 {
    let pen = logaddexp0(-(d - r) / k) * k;
    c * normal * pen
}

/// Adds every obstacle's contact force to every active body (the robot and active
/// pedestrians), obstacles in file order, each f32 force added to the f64 total.
pub fn apply_obstacle_contacts(
    params: Res<WorldParams>,
    obstacles: Query<&Obstacle>,
    mut bodies: Query<(&Position, &Radius, &mut Force), With<Active>>,
) {
    if obstacles.is_empty() {
        return;
    }
    let list: Vec<&Obstacle> = {
        let mut v: Vec<&Obstacle> = obstacles.iter().collect();
        v.sort_by_key(|o| o.index);
        v
    };
    // NOTE: beyond r + 110·k the softplus underflows f32 to 0 (as for agent pairs).
    let reach = 110.0 * params.contact_margin;
    for (pos, radius, mut force) in &mut bodies {
        for o in &list {
            if o.distance_lower_bound(pos.0) - radius.0 > reach {
                continue;
            }
            let pr = o.project(pos.0);
            if pr.distance - radius.0 > reach {
                continue;
            }
            let f = obstacle_contact_force(
                pr.distance,
                pr.normal,
                radius.0,
                params.contact_margin,
                params.contact_force,
            );
            force.0 += f.as_dvec2();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn penetration_pushes_out_like_an_agent_pair() {
        // 0.05 m into a disc of radius 0.15: pen ≈ 0.1, f ≈ 100·0.1 = 10 along the normal.
        let f = obstacle_contact_force(0.05, Vec2::Y, 0.15, 1e-3, 100.0);
        assert!((f.y - 10.0).abs() < 1e-3 && f.x == 0.0, "{f}");
        // the same as the agent law at centre distance 0.2 for radius sum 0.3
        let pair = super::super::contact_force_pair(Vec2::new(0.0, 0.2), 0.3, 1e-3, 100.0);
        assert!((f - pair).length() < 1e-4, "{f} {pair}");
    }

    #[test]
    fn one_centimetre_of_clearance_is_negligible() {
        let f = obstacle_contact_force(0.16, Vec2::X, 0.15, 1e-3, 100.0);
        assert!(f.x > 0.0 && f.x < 1e-5, "{f}");
    }
}
