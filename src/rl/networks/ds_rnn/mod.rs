//! DS-RNN (4-head ego-to-slot attention, one shared extractor): its burn module (`module`) and
//! its hand-written forward and PPO backward passes (`fused`).

pub mod fused;
pub mod module;

pub use module::{ARCH, DsRnn, FORWARD_FLOPS};
