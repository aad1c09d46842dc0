//! SARL (gated pairwise attention over the neighbour slots, one shared extractor): its burn
//! module (`module`) and its hand-written forward and PPO backward passes (`fused`).

pub mod fused;
pub mod module;

pub use module::{ARCH, BUFFERS, FORWARD_FLOPS, Sarl};
