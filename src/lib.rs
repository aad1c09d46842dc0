//! **throng** — robot navigation in dense crowds: a faithful ECS re-implementation of the
//! PSS-Social reference environment ("Don't Freeze, Don't Crash"), with training, evaluation and
//! visual debugging built on it.
//!
//! Layers, each using only those before it:
//! ```text
//! sim (ECS world: components, scenarios, steering, physics, contact, kinematics, recorded crowds)
//!   → obs, reward (observation vector; r_env, Φ, r_pss, β3)
//!     → env (CrowdEnv, VecEnv)
//!       → rl (networks, PPO, checkpoints), eval (oracles, the sweep, metrics, realism,
//!         calibration, statistics), viz (Rerun recordings; also uses eval)
//!         → agents (a named agent: a checkpoint folder or an oracle, loaded and checked)
//!           → cli (argument parsing, and calls into the library)
//! ```
//! `tests/layering.rs` checks the `use crate::` lines against this map: `viz` may use `eval`
//! (it records the sweep's own episodes), `eval` never uses `viz`.

pub mod agents;
pub mod cli;
pub mod env;
pub mod eval;
pub mod obs;
pub mod reward;
pub mod rl;
pub mod sim;
pub mod viz;
