//! A fast seeded stream for training: same draws as the reference, other numbers.

use super::stream::ScenarioRng;
use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng, SeedableRng};

/// Xoshiro256++ seeded with `seed_from_u64`: a fixed algorithm, so results do not change when
/// `rand` changes its default generator. Draws are counted so a stream can be restored exactly
/// (`seed` + number of 64-bit draws) for `--resume`.
#[derive(Clone, Debug)]
pub struct FastRng {
    rng: Xoshiro256PlusPlus,
    draws: u64,
}

impl FastRng {
    /// A stream seeded with `seed`.
    pub fn new(seed: u64) -> Self {
        Self {
            rng: Xoshiro256PlusPlus::seed_from_u64(seed),
            draws: 0,
        }
    }

    /// 64-bit outputs drawn so far.
    pub fn draws(&self) -> u64 {
        self.draws
    }

    /// Skips `n` outputs (restores a stream to a saved position).
    pub fn discard(&mut self, n: u64) {
        for _ in 0..n {
            self.next();
        }
    }

    fn next(&mut self) -> u64 {
        self.draws += 1;
        self.rng.next_u64()
    }
}

impl ScenarioRng for FastRng {
    /// `lo + (hi − lo)·u` with u from the top 53 bits of one draw.
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
        lo + (hi - lo) * u
    }
    /// Unbiased by rejection of the incomplete top zone.
    fn randint(&mut self, lo: i64, hi: i64) -> i64 {
        let range = (hi - lo) as u64;
        if range <= 1 {
            return lo;
        }
        let zone = (u64::MAX / range) * range;
        loop {
            let x = self.next();
            if x < zone {
                return lo + (x % range) as i64;
            }
        }
    }
}
