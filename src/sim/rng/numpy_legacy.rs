//! numpy's legacy `RandomState` (MT19937) for the two calls the reference makes.

use super::stream::ScenarioRng;
use rand_mt::Mt;

/// numpy-legacy global RNG: `np.random.seed(s)` is MT19937 `init_genrand(s)`.
#[derive(Clone, Debug)]
pub struct NumpyLegacyRng {
    mt: Mt,
    draws: u64,
}

impl NumpyLegacyRng {
    /// Equivalent of `np.random.seed(seed)` for an integer seed.
    pub fn new(seed: u32) -> Self {
        Self {
            mt: Mt::new(seed),
            draws: 0,
        }
    }

    /// 32-bit outputs drawn so far.
    pub fn draws(&self) -> u64 {
        self.draws
    }

    /// Skips `n` outputs (restores a stream to a saved position).
    pub fn discard(&mut self, n: u64) {
        for _ in 0..n {
            self.next_u32();
        }
    }

    fn next_u32(&mut self) -> u32 {
        self.draws += 1;
        self.mt.next_u32()
    }

    /// numpy's `random_double` (legacy `rk_double`):
    /// ```text
    /// u = ((x1 >> 5)·2^26 + (x2 >> 6)) / 2^53
    /// ```
    /// from two consecutive 32-bit outputs x1, x2 (docs/reference-mode.md Appendix B).
    pub fn next_double(&mut self) -> f64 {
        let a = (self.next_u32() >> 5) as f64;
        let b = (self.next_u32() >> 6) as f64;
        (a * 67_108_864.0 + b) / 9_007_199_254_740_992.0
    }
}

impl ScenarioRng for NumpyLegacyRng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_double()
    }

    /// Masked rejection on 32-bit draws, as numpy's `random_bounded_uint64` with
    /// `use_masked = True` for ranges below 2^32.
    fn randint(&mut self, lo: i64, hi: i64) -> i64 {
        debug_assert!(hi > lo, "invariant: randint needs lo < hi");
        let range = (hi - lo - 1) as u64;
        if range == 0 {
            return lo;
        }
        let mut mask = range;
        for shift in [1, 2, 4, 8, 16, 32] {
            mask |= mask >> shift;
        }
        loop {
            let x = (self.next_u32() as u64) & mask;
            if x <= range {
                return lo + x as i64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn randint_of_a_single_value_draws_nothing() {
        let mut a = NumpyLegacyRng::new(3);
        let mut b = NumpyLegacyRng::new(3);
        assert_eq!(a.randint(5, 6), 5);
        assert_eq!(a.next_double(), b.next_double());
    }

    #[test]
    fn uniform_stays_in_range() {
        let mut r = NumpyLegacyRng::new(1);
        for _ in 0..1000 {
            let u = r.uniform(-1.1, 1.1);
            assert!((-1.1..1.1).contains(&u));
        }
    }
}
