//! One robot's contacts on the post-step state of a several-robot world: with the active
//! pedestrians (as the single robot's, docs/reference-mode.md §5) and, counted apart, with
//! the other robots still in the episode.

use crate::sim::contact::contact_robot_pedestrian;
use crate::sim::math::norm_f32;
use glam::Vec2;

/// What one robot touches this step.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RobotContacts {
    /// Active pedestrians in contact (C_t of the single robot).
    pub pedestrians: usize,
    /// Their slots, ascending.
    pub touching: Vec<usize>,
    /// Smallest centre distance to an active pedestrian, m (+inf if none).
    pub min_dist: f32,
    /// Other robots in contact.
    pub robots: usize,
    /// Their robot indices, ascending.
    pub touching_robots: Vec<usize>,
    /// Smallest centre distance to another robot in the episode, m (+inf if none).
    pub min_robot_dist: f32,
}

/// The contacts of robot `me` (position `p`, radius `r`) with the active pedestrians
/// `(slot, position, radius)` and the robots `(index, position, radius)` still in the episode
/// (itself skipped). A protocol's collision distance `within` replaces the discs' overlap by a
/// centre distance below it, as for the single robot.
pub fn contacts_of_robot(
    me: usize,
    p: Vec2,
    r: f32,
    peds: &[(usize, Vec2, f32)],
    robots: &[(usize, Vec2, f32)],
    within: Option<f32>,
) -> RobotContacts {
    let touches = |q: Vec2, rq: f32, d: f32| match within {
        Some(limit) => d < limit,
        None => contact_robot_pedestrian(p, r, q, rq),
    };
    let mut c = RobotContacts {
        min_dist: f32::INFINITY,
        min_robot_dist: f32::INFINITY,
        ..Default::default()
    };
    for &(slot, q, rq) in peds {
        let d = norm_f32(q - p);
        c.min_dist = c.min_dist.min(d);
        if touches(q, rq, d) {
            c.pedestrians += 1;
            c.touching.push(slot);
        }
    }
    for &(index, q, rq) in robots {
        if index == me {
            continue;
        }
        let d = norm_f32(q - p);
        c.min_robot_dist = c.min_robot_dist.min(d);
        if touches(q, rq, d) {
            c.robots += 1;
            c.touching_robots.push(index);
        }
    }
    c.touching.sort_unstable();
    c.touching_robots.sort_unstable();
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robot_contacts_are_counted_apart_from_pedestrian_ones() {
        let o = Vec2::ZERO;
        let peds = [
            (0, Vec2::new(0.25, 0.0), 0.15),
            (1, Vec2::new(2.0, 0.0), 0.15),
        ];
        let robots = [
            (0, o, 0.15),
            (1, Vec2::new(0.0, 0.29), 0.15),
            (2, Vec2::new(0.0, -0.31), 0.15),
        ];
        let c = contacts_of_robot(0, o, 0.15, &peds, &robots, None);
        assert_eq!((c.pedestrians, c.touching.clone()), (1, vec![0]));
        assert_eq!((c.robots, c.touching_robots.clone()), (1, vec![1]));
        assert!((c.min_dist - 0.25).abs() < 1e-6);
        assert!((c.min_robot_dist - 0.29).abs() < 1e-6);
        // a protocol's collision distance of 0.35 m also counts robot 2
        let c = contacts_of_robot(0, o, 0.15, &peds, &robots, Some(0.35));
        assert_eq!(c.touching_robots, vec![1, 2]);
    }

    #[test]
    fn a_lone_robot_touches_no_robot() {
        let c = contacts_of_robot(0, Vec2::ZERO, 0.15, &[], &[(0, Vec2::ZERO, 0.15)], None);
        assert_eq!(c.robots, 0);
        assert_eq!(c.min_robot_dist, f32::INFINITY);
        assert_eq!(c.min_dist, f32::INFINITY);
    }
}
