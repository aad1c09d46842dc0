//! **throng** — robot navigation in dense crowds: a faithful ECS re-implementation of the
//! PSS-Social reference environment ("Don't Freeze, Don't Crash"), with training, evaluation and
//! visual debugging built on it.
//!
//! Layers, each using only those before it:
//! ```text
//! sim (ECS world: components, scenarios, steering, physics, contact)
//!   → obs, reward (observation vector; r_env, Φ, r_pss, β3)
//!     → env (CrowdEnv, VecEnv)
//!       → eval (policies, the sweep, metrics), viz (Rerun recordings; also uses eval)
//!         → cli
//! ```
//! `tests/layering.rs` checks the `use crate::` lines against this map: `viz` may use `eval`
//! (it records the sweep's own episodes), `eval` never uses `viz`.

pub mod cli;
pub mod env;
pub mod eval;
pub mod obs;
pub mod reward;
pub mod rl;
pub mod sim;
pub mod viz;
