//! The authors' Stable-Baselines3 checkpoints: reading the zip (`data` JSON, `policy.pth`) and
//! the VecNormalize pickle (`read`), and importing them as throng checkpoints (`import`).

pub mod import;
pub mod read;

pub use import::import_sb3;
pub use read::{Sb3Meta, read_sb3_zip, read_vecnormalize, vecnorm_beside};
