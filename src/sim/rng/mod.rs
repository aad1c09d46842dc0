//! Random number streams for scenario layouts.
//!
//! Two modes (see [`RngMode`]): `reference` replays numpy's legacy global RNG draw for draw
//! (docs/reference-mode.md Appendix B), `fast` is a seeded `rand` stream for training. Both sit behind
//! [`ScenarioRng`], so scenario code is written once.

mod env_rng;
mod fast;
mod numpy_legacy;
mod stream;

pub use env_rng::{EnvRng, RngPosition};
pub use fast::FastRng;
pub use numpy_legacy::NumpyLegacyRng;
pub use stream::{RngMode, ScenarioRng};
