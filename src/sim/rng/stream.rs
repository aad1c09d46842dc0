//! The two random modes and the draws scenario code needs, named after the numpy calls they
//! mirror.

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
