//! The ECS crowd world: one `bevy_ecs::World` per environment, stepped by one [`Schedule`].
//!
//! Knows nothing of observations, rewards or learning. One step runs, in order (docs/reference-mode.md §10.3,
//! Appendix A):
//! 1. [`SimSystems::Steer`]: pedestrian steering on the pre-step state ([`steering`]: SFM, docs/reference-mode.md §3, or the
//!    ORCA option);
//! 2. [`SimSystems::Act`]: the robot's command becomes its native action;
//! 3. [`SimSystems::Forces`]: action forces, then soft contact forces (docs/reference-mode.md §1.2), then
//!    obstacle contact forces (file scenarios);
//! 4. [`SimSystems::Integrate`]: explicit Euler, position first; a non-holonomic robot moves
//!    along the exact arc of its limited (v, ω) instead ([`kinematics`]);
//! 5. [`SimSystems::Boundaries`]: NaN guard, then the ±2 clamp of active agents (docs/reference-mode.md §1.3),
//!    then a recorded crowd's positions at the new time (replay scenarios);
//! 6. [`SimSystems::Contact`]: robot–pedestrian, then robot–obstacle contacts via parry2d;
//! 7. [`SimSystems::Bookkeeping`]: step count, termination flags, pedestrian routes (file
//!    scenarios), the post-step snapshot.
//!
//! Systems for file scenarios (obstacles, routes, replays) find nothing to do in the reference
//! scenarios, so the reference's arithmetic and draw order are untouched.

//! Where things are: [`schedule`] (the stages above), [`components`] and [`resources`] (the
//! ECS data), [`physics`], [`contact`], [`steering`] (SFM, ORCA), [`crowd_params`] (parameter
//! sets for the pedestrian models), [`kinematics`] (the robot's base), [`builtin_scenarios`]
//! (the paper's random, circle, corridor and intersection), [`scenario_files`] (TOML
//! scenarios), [`recorded_crowds`] (ETH/UCY trajectories replayed as a crowd), [`protocol`]
//! (the rules an episode is judged by: the paper's, or a profile's), [`rng`].

mod bookkeeping;
pub mod builtin_scenarios;
pub mod components;
pub mod contact;
pub mod crowd_params;
mod defaults;
mod file_world;
pub mod fleet;
pub mod kinematics;
pub mod math;
pub mod obstacles;
pub mod pedestrian_model;
pub mod physics;
pub mod protocol;
pub mod read_file;
pub mod recorded_crowds;
pub mod resources;
pub mod rng;
pub mod routes;
pub mod scenario_files;
pub mod schedule;
pub mod steering;
mod world;

pub use bookkeeping::{advance_clock, snapshot_crowd, update_episode_status};
pub use defaults::insert_default_resources;
pub use file_world::{build_file_world, sample_file_placement, sample_replay_task};
pub use schedule::{
    SimSystems, build_observe_schedule, build_step_schedule, strict_build_settings,
};
pub use steering::apply_builtin_crowd;
pub use world::{SimEntities, WorldState, apply_placement, read_state, spawn_crowd, write_state};
