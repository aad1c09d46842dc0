//! What one step reports for each robot of a several-robot env.

use crate::env::episode::Step;

/// One robot's step: the single robot's [`Step`] (its `info.collisions` counts pedestrians
/// only), then its contacts with the other robots, counted apart.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotStep {
    /// Robot index, 0..K.
    pub robot: usize,
    /// Its position after the step (before a finished robot is parked), m.
    pub pos: glam::Vec2,
    /// Observation, reward terms, termination, truncation and the pedestrian facts. The reward
    /// terms' `collisions` (the collision penalty's count) holds pedestrians and robots.
    pub step: Step,
    /// Other robots in contact this step.
    pub robot_collisions: usize,
    /// Their indices, ascending.
    pub touching_robots: Vec<usize>,
    /// Smallest centre distance to another robot in the episode, m (+inf if none).
    pub min_robot_dist: f32,
    /// Σ robot contacts so far this episode.
    pub episode_robot_collisions: usize,
}

impl RobotStep {
    /// `terminated || truncated`: the robot is parked after this step.
    pub fn done(&self) -> bool {
        self.step.done()
    }
}

/// One step of every robot still in the episode, by robot index.
#[derive(Clone, Debug, PartialEq)]
pub struct MultiStep {
    /// The robots that acted this step, ascending; those that finished before are absent.
    pub robots: Vec<RobotStep>,
    /// Every robot has finished (the episode is over).
    pub all_done: bool,
}
