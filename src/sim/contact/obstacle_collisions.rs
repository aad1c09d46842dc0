//! Robot–obstacle contacts on the post-step state: their own collision kind,
//! `obstacle_collisions`, beside the pedestrian contacts of [`super::collisions`].

use crate::sim::components::{Position, Radius, Robot};
use crate::sim::obstacles::Obstacle;
use crate::sim::resources::ObstacleReport;
use bevy_ecs::prelude::*;

/// Counts the obstacles whose surface lies closer to the robot's centre than its radius
/// (parry2d point projection; strict, as the pedestrian contact), and the smallest surface
/// clearance. Counted per step per obstacle, like pedestrian contacts.
pub fn detect_obstacle_collisions(
    robot: Query<(&Position, &Radius), With<Robot>>,
    obstacles: Query<&Obstacle>,
    mut report: ResMut<ObstacleReport>,
) {
    *report = ObstacleReport::default();
    let Ok((pos, radius)) = robot.single() else {
        return;
    };
    for o in &obstacles {
        let clearance = o.clearance(pos.0, radius.0);
        report.min_clearance = report.min_clearance.min(clearance);
        if clearance < 0.0 {
            report.collisions += 1;
        }
    }
}
