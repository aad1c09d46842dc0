//! Contact detection between the robot and the crowd, and between the robot and static
//! obstacles, with parry2d queries.

pub mod collisions;
pub mod obstacle_collisions;

pub use collisions::{contact_robot_pedestrian, detect_collisions};
pub use obstacle_collisions::detect_obstacle_collisions;
