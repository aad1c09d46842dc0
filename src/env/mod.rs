//! The environment API: [`CrowdEnv`] (reset/step, docs/reference-mode.md §5) and [`VecEnv`] (parallel, SB3
//! semantics). Composes the simulation, observation and reward layers into one schedule.

pub mod config;
pub mod episode;
pub mod error;
pub mod multi;
pub mod single;
pub mod vectorised;

pub use config::{EnvConfig, MixScenario, scenario_mix, training_mix};
pub use episode::{Outcome, Step, StepInfo};
pub use error::EnvError;
pub use multi::{MultiCrowdEnv, MultiStep, RobotStep};
pub use single::{CrowdEnv, EnvSnapshot, EnvSystems, native_action};
pub use vectorised::{VecEnv, VecStep, policy_rows_into};
