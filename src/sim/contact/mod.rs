//! Contact detection between the robot and the crowd, with parry2d queries.

pub mod collisions;

pub use collisions::{contact_robot_pedestrian, detect_collisions};
