//! The anticipatory pedestrian model of Karamouzas, Skinner & Guy, "Universal power law
//! governing pedestrian interactions", Phys. Rev. Lett. 113, 238701 (2014): each pair's
//! interaction energy is a power law in their time to collision (docs/realism.md §8).
//! - [`forces`]: the paper's equations (time to collision, energy, its force, the driving force);
//! - [`steer`]: the world's system that steers the model's pedestrians with them.

pub mod forces;
pub mod steer;

pub use forces::{
    TtcAgent, TtcParams, avoidance_force, driving_force, interaction_energy,
    obstacle_avoidance_force, time_to_collision, ttc_acceleration, ttc_acceleration_among,
};
pub use steer::{acceleration_to_native_action, steer_pedestrians_ttc, surface_points};
