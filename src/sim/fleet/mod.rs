//! Several robots in one crowd (docs/multi-robot.md): robot 0 is the world's
//! [`Robot`](crate::sim::components::Robot) entity, robots 1..K are [`FleetRobot`] bodies that
//! move as the holonomic robot does (their [`NativeAction`](crate::sim::components::NativeAction)
//! set before the step, its force the MPE action force) and that the pedestrians' steering,
//! the soft contacts and the arena clamp see as any other agent.
//!
//! Where things are: [`robots`] (the marker, spawning, placing and parking a body),
//! [`tasks`] (each robot's start and goal from a built-in scenario's draw), [`file_tasks`]
//! (from a scenario file's `[[robots]]` rules), [`contacts`]
//! (one robot's contacts with pedestrians and with the other robots).

pub mod contacts;
pub mod file_tasks;
pub mod robots;
pub mod tasks;

pub use contacts::{RobotContacts, contacts_of_robot};
pub use file_tasks::{FleetSamplingFailure, sample_file_fleet};
pub use robots::{
    FleetBody, FleetRobot, MAX_ROBOTS, park_body, parked_robot_spot, place_body, spawn_fleet,
};
pub use tasks::{RobotTask, split_robot_tasks};
