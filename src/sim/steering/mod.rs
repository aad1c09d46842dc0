//! Pedestrian steering models: each turns the pre-step state into native actions.

pub mod orca;
pub mod sfm;

pub use orca::{
    OrcaAgent, OrcaParams, PedestrianModel, orca_velocity, steer_pedestrians_orca,
    velocity_to_native_action,
};
pub use sfm::{SfmAgent, SfmParams, force_to_native_action, social_force, steer_pedestrians_sfm};
