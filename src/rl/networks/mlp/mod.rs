//! The actor-critic MLP of the paper (SB3 `MlpPolicy`: two 64×64 tanh trunks): its burn module
//! (`module`, what checkpoints and evaluation hold) and its forward and PPO backward passes
//! written out by hand over one flat parameter vector (`fused`, what training runs).

pub mod fused;
pub mod module;

pub use fused::MlpShape;
pub use module::{ARCH, ActorCritic, HIDDEN, Tanh};
