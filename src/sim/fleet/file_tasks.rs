//! Each extra robot's start and goal in a scenario file: robot k's `[[robots]]` rule
//! ([`ScenarioFile::robot_rule`]), drawn after the file's own layout (so robot 0 and the
//! pedestrians are drawn as for one robot), every start clear of the arena's edge, the
//! obstacles and every body placed before it.

use super::tasks::RobotTask;
use crate::sim::rng::ScenarioRng;
use crate::sim::scenario_files::{
    FilePlacement, Place, ScenarioFile, draw_free, goal_is_free, spawn_is_free,
};
use glam::Vec2;

/// Robot `robot`'s `what` (start or goal) found no free place within the file's
/// `max_sampling_tries` candidates.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FleetSamplingFailure {
    /// Robot index, 1..K.
    pub robot: usize,
    /// `start` or `goal`.
    pub what: &'static str,
}

/// The tasks of robots `1..robots` for the drawn layout `fl` (robot 0 and the pedestrians
/// already placed), with each robot's radius.
///
/// # Errors
/// A robot whose start or goal finds no free place.
pub fn sample_file_fleet(
    file: &ScenarioFile,
    fl: &FilePlacement,
    robots: usize,
    rng: &mut impl ScenarioRng,
) -> Result<Vec<(RobotTask, f32)>, FleetSamplingFailure> {
    let tries = file.max_sampling_tries;
    let mut placed: Vec<(Vec2, f32)> = std::iter::once((fl.layout.robot_pos, file.robot.radius))
        .chain(
            fl.layout
                .ped_pos
                .iter()
                .zip(&fl.peds)
                .map(|(&p, plan)| (p, plan.radius)),
        )
        .collect();
    let mut out = Vec::with_capacity(robots.saturating_sub(1));
    for robot in 1..robots {
        let rule = file.robot_rule(robot);
        let r = rule.radius;
        let fail = |what| FleetSamplingFailure { robot, what };
        let start = match &rule.start {
            Place::Point(p) if spawn_is_free(file, *p, r, &placed) => *p,
            Place::Point(_) => return Err(fail("start")),
            Place::Region(region) => {
                draw_free(region, tries, rng, |p| spawn_is_free(file, p, r, &placed))
                    .ok_or(fail("start"))?
            }
        };
        let goal = match &rule.goal {
            Place::Point(p) => *p,
            Place::Region(region) => draw_free(region, tries, rng, |p| {
                goal_is_free(file, p, r) && p.distance(start) > rule.min_start_goal_distance
            })
            .ok_or(fail("goal"))?,
        };
        placed.push((start, r));
        out.push((RobotTask { start, goal }, r));
    }
    Ok(out)
}
