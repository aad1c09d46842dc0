//! Several robots in one crowd (docs/multi-robot.md): [`MultiCrowdEnv`] steps K robots at once
//! in one world, each with its own observation, reward, termination and truncation.
//!
//! Where things are: [`multi_env`] (reset and step), [`robot_view`] (what one robot observes
//! and is rewarded for: the pedestrians and the other robots as agents), [`robot_step`] (one
//! robot's step and the step of them all), [`robot_actions`] (a step's actions, checked).

pub mod multi_env;
pub mod robot_actions;
pub mod robot_step;
pub mod robot_view;

pub use multi_env::MultiCrowdEnv;
pub use robot_actions::check_robot_actions;
pub use robot_step::{MultiStep, RobotStep};
pub use robot_view::{RobotBody, robot_outcome, robot_view};
