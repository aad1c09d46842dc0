//! `throng bench env`: env-steps/s on one thread and for a VecEnv on all cores; `bench eval`:
//! one policy's paper sweep; `bench train`: a few PPO updates timed; `bench record`: recording
//! an episode against simulating it; `bench replay`: a recorded crowd against an SFM one; `bench
//! stats`: the stratified bootstrap's cost; `bench realism`: the realism harness per model; `bench robots`: several
//! robots in one crowd against the single robot. One
//! file per bench; [`dispatch`] picks one.

mod dispatch;
mod env;
mod eval;
mod realism;
mod record;
mod replay;
mod robots;
mod stats;
mod thread_pool;
mod train;

pub use dispatch::run;
