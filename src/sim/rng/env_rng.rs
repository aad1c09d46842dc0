//! One environment's stream, either mode chosen at run time, and where it stands (for exact
//! resumes).

use super::fast::FastRng;
use super::numpy_legacy::NumpyLegacyRng;
use super::stream::{RngMode, ScenarioRng};
use serde::{Deserialize, Serialize};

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
