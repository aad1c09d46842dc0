//! Each robot's start and goal in a built-in scenario: the scenario draws its layout for the
//! pedestrians and K − 1 more agents, and robots 1..K take the last K − 1 of them, so every
//! extra robot follows the scenario's pedestrian rule (in the corridor it walks against robot
//! 0, in the circle to its antipode) and is spaced from the others as the scenario spaces
//! its agents.

use crate::sim::builtin_scenarios::Placement;
use glam::Vec2;

/// One robot's episode task.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotTask {
    /// Start, m.
    pub start: Vec2,
    /// Goal, m.
    pub goal: Vec2,
}

/// Splits a layout drawn for `active + robots − 1` pedestrians into the pedestrians' layout
/// (the first `active`) and the tasks of robots `0..robots` (robot 0 the layout's robot,
/// robot k the pedestrian drawn `active + k − 1`).
///
/// # Panics
/// Never for a layout drawn as documented; `expect("invariant: …")` guards the count.
pub fn split_robot_tasks(mut layout: Placement, robots: usize) -> (Placement, Vec<RobotTask>) {
    let extra = robots.saturating_sub(1);
    let active = layout
        .ped_pos
        .len()
        .checked_sub(extra)
        .expect("invariant: the layout was drawn with the extra robots");
    let mut tasks = vec![RobotTask {
        start: layout.robot_pos,
        goal: layout.robot_goal,
    }];
    tasks.extend(
        layout.ped_pos[active..]
            .iter()
            .zip(&layout.ped_goal[active..])
            .map(|(&start, &goal)| RobotTask { start, goal }),
    );
    layout.ped_pos.truncate(active);
    layout.ped_goal.truncate(active);
    (layout, tasks)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_last_drawn_agents_become_robots_one_and_up() {
        let p = |x: f32| Vec2::new(x, 0.0);
        let layout = Placement {
            robot_pos: p(0.0),
            robot_goal: p(10.0),
            ped_pos: vec![p(1.0), p(2.0), p(3.0)],
            ped_goal: vec![p(11.0), p(12.0), p(13.0)],
        };
        let (peds, tasks) = split_robot_tasks(layout.clone(), 3);
        assert_eq!(peds.ped_pos, vec![p(1.0)]);
        assert_eq!(peds.ped_goal, vec![p(11.0)]);
        assert_eq!(
            tasks,
            vec![
                RobotTask {
                    start: p(0.0),
                    goal: p(10.0)
                },
                RobotTask {
                    start: p(2.0),
                    goal: p(12.0)
                },
                RobotTask {
                    start: p(3.0),
                    goal: p(13.0)
                },
            ]
        );
        // one robot: the layout unchanged
        let (same, one) = split_robot_tasks(layout.clone(), 1);
        assert_eq!(same, layout);
        assert_eq!(one.len(), 1);
    }
}
