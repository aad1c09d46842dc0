//! A fast seeded stream for training: same draws as the reference, other numbers.

use super::ScenarioRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};

/// Xoshiro256++ seeded with `seed_from_u64`: a fixed algorithm, so results do not change when
/// `rand` changes its default generator.
#[derive(Clone, Debug)]
pub struct FastRng {
    rng: Xoshiro256PlusPlus,
}

impl FastRng {
    /// A stream seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
        }
    }
}

impl ScenarioRng for FastRng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.rng.random::<f64>()
    }
    fn randint(&mut self, lo: i64, hi: i64) -> i64 {
        self.rng.random_range(lo..hi)
    }
}
