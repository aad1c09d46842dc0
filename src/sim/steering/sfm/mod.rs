//! The social force model (docs/reference-mode.md §3): the forces ([`forces`], each an equation
//! of §3) and the world's system that steers pedestrians with them ([`steer`]).

pub mod forces;
pub mod steer;

pub use forces::{
    ObstacleForceParams, SfmAgent, SfmParams, clip_force, force_to_native_action, obstacle_force,
    obstacles_force, pedestrian_force, social_force, social_force_unclipped,
};
pub use steer::steer_pedestrians_sfm;
