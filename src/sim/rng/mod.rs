//! Random number streams for scenario layouts.
//!
//! Two modes (see [`RngMode`]): `reference` replays numpy's legacy global RNG draw for draw
//! (docs/reference-mode.md Appendix B), `fast` is a seeded `rand` stream for training. Both sit behind
//! [`ScenarioRng`], so scenario code is written once.

mod fast;
mod numpy_legacy;

pub use fast::FastRng;
pub use numpy_legacy::NumpyLegacyRng;

use serde::{Deserialize, Serialize};

/// Which random stream drives scenario layouts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RngMode {
    /// numpy-legacy MT19937 with the reference draw order: replays the authors' episodes.
    #[default]
    Reference,
    /// `rand`'s Xoshiro256++ seeded from the episode seed; same draw order, different numbers.
    Fast,
}

impl std::str::FromStr for RngMode {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "reference" => Ok(Self::Reference),
            "fast" => Ok(Self::Fast),
            other => Err(format!(
                "unknown RNG mode '{other}'; use 'reference' or 'fast'"
            )),
        }
    }
}

/// The draws scenario code needs, named after the numpy calls they mirror.
pub trait ScenarioRng {
    /// One `np.random.uniform(lo, hi)` double: `lo + (hi − lo)·u`, u ∈ [0, 1).
    fn uniform(&mut self, lo: f64, hi: f64) -> f64;
    /// One `np.random.randint(lo, hi)` integer in [lo, hi).
    fn randint(&mut self, lo: i64, hi: i64) -> i64;
}

/// The stream of one environment: either mode, chosen at run time.
#[derive(Clone, Debug)]
pub enum EnvRng {
    /// numpy-legacy MT19937 (boxed: its state is 2.5 kB).
    Reference(Box<NumpyLegacyRng>),
    /// Xoshiro256++.
    Fast(FastRng),
}

/// Where a stream stands: enough to rebuild it exactly.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RngPosition {
    /// Mode.
    pub mode: RngMode,
    /// Seed it was created with.
    pub seed: u64,
    /// Raw outputs drawn since.
    pub draws: u64,
}

impl EnvRng {
    /// A stream of `mode` seeded with `seed` (numpy's `np.random.seed(seed)` in reference mode,
    /// which takes the low 32 bits as numpy would reject larger seeds).
    pub fn new(mode: RngMode, seed: u64) -> Self {
        match mode {
            RngMode::Reference => Self::Reference(Box::new(NumpyLegacyRng::new(seed as u32))),
            RngMode::Fast => Self::Fast(FastRng::new(seed)),
        }
    }

    /// Raw outputs drawn so far.
    pub fn draws(&self) -> u64 {
        match self {
            Self::Reference(r) => r.draws(),
            Self::Fast(r) => r.draws(),
        }
    }

    /// Rebuilds the stream at `pos`.
    pub fn at(pos: RngPosition) -> Self {
        let mut rng = Self::new(pos.mode, pos.seed);
        match &mut rng {
            Self::Reference(r) => r.discard(pos.draws),
            Self::Fast(r) => r.discard(pos.draws),
        }
        rng
    }
}

impl ScenarioRng for EnvRng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        match self {
            Self::Reference(r) => r.uniform(lo, hi),
            Self::Fast(r) => r.uniform(lo, hi),
        }
    }
    fn randint(&mut self, lo: i64, hi: i64) -> i64 {
        match self {
            Self::Reference(r) => r.randint(lo, hi),
            Self::Fast(r) => r.randint(lo, hi),
        }
    }
}
