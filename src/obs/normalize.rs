//! Observation normalisation as SB3's `VecNormalize` (docs/reference-mode.md §9): running mean and variance with
//! the parallel (Chan) update, frozen at evaluation.

use super::layout::OBS_DIM;
use serde::{Deserialize, Serialize};

/// Running statistics and the normalisation rule.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObsNormalizer {
    /// Running mean per feature.
    pub mean: Vec<f64>,
    /// Running (population) variance per feature.
    pub var: Vec<f64>,
    /// Samples seen (starts at ε = 1e-4).
    pub count: f64,
    /// ε inside the square root.
    pub epsilon: f64,
    /// Clip of the normalised value.
    pub clip: f64,
}

impl Default for ObsNormalizer {
    /// SB3's initial state for the paper's 115 values.
    fn default() -> Self {
        Self::new(OBS_DIM)
    }
}

impl ObsNormalizer {
    /// SB3's initial state for `dim` values (115 + lidar rays): mean 0, var 1, count 1e-4,
    /// ε 1e-8, clip 10.
    pub fn new(dim: usize) -> Self {
        Self {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 1e-4,
            epsilon: 1e-8,
            clip: 10.0,
        }
    }

    /// Whether these statistics can normalise `dim`-long observations: `dim` finite means,
    /// `dim` finite variances ≥ 0 with `var + ε > 0`, finite count and ε ≥ 0, clip > 0. Read
    /// statistics come from files, and one NaN turns every action into NaN.
    ///
    /// # Errors
    /// The first problem, e.g. `var[7] is NaN, expected a finite variance ≥ 0`.
    pub fn check(&self, dim: usize) -> Result<(), String> {
        if self.mean.len() != dim || self.var.len() != dim {
            return Err(format!(
                "{} means and {} variances, expected {dim} of each",
                self.mean.len(),
                self.var.len()
            ));
        }
        if !(self.epsilon.is_finite() && self.epsilon >= 0.0) {
            return Err(format!(
                "epsilon is {}, expected a finite ε ≥ 0",
                self.epsilon
            ));
        }
        if !(self.count.is_finite() && self.count >= 0.0) {
            return Err(format!(
                "count is {}, expected a finite count ≥ 0",
                self.count
            ));
        }
        // NOTE: clamp(−c, c) panics for a NaN or negative c.
        if self.clip.is_nan() || self.clip <= 0.0 {
            return Err(format!("clip is {}, expected a clip > 0", self.clip));
        }
        if let Some((i, m)) = self.mean.iter().enumerate().find(|(_, m)| !m.is_finite()) {
            return Err(format!("mean[{i}] is {m}, expected a finite mean"));
        }
        for (i, v) in self.var.iter().enumerate() {
            if !(v.is_finite() && *v >= 0.0) {
                return Err(format!("var[{i}] is {v}, expected a finite variance ≥ 0"));
            }
            if *v + self.epsilon <= 0.0 {
                return Err(format!("var[{i}] + epsilon is 0: nothing to divide by"));
            }
        }
        Ok(())
    }

    /// Normalises one observation (docs/reference-mode.md §9), in f64 and cast to f32:
    /// ```text
    /// o_n = clip((o − μ) / sqrt(σ² + ε), −c, c)
    /// ```
    pub fn normalize(&self, obs: &[f32]) -> Vec<f32> {
        self.normalize_batch(&[obs])
    }

    /// Normalises a batch of observations into one row-major `[B, dim]` buffer.
    pub fn normalize_batch(&self, raw: &[impl AsRef<[f32]>]) -> Vec<f32> {
        let mut out = Vec::with_capacity(raw.len() * self.mean.len());
        self.normalize_into(raw, &mut out);
        out
    }

    /// [`ObsNormalizer::normalize_batch`] appended to `out` (no allocation once `out` has room).
    pub fn normalize_into(&self, raw: &[impl AsRef<[f32]>], out: &mut Vec<f32>) {
        // NOTE: √(σ² + ε) once per dimension per batch: the same values as per element.
        let std: Vec<f64> = self.var.iter().map(|v| (v + self.epsilon).sqrt()).collect();
        for o in raw {
            out.extend(
                o.as_ref()
                    .iter()
                    .zip(self.mean.iter().zip(&std))
                    .map(|(o, (m, s))| ((*o as f64 - m) / s).clamp(-self.clip, self.clip) as f32),
            );
        }
    }

    /// Chan's parallel update with a batch's mean and population variance (SB3
    /// `RunningMeanStd.update_from_moments`):
    /// ```text
    /// δ = μ_b − μ,  n = n_a + n_b,  μ' = μ + δ·n_b/n,
    /// σ'² = (σ²·n_a + σ_b²·n_b + δ²·n_a·n_b/n) / n
    /// ```
    pub fn update(&mut self, batch: &[impl AsRef<[f32]>]) {
        let n_b = batch.len();
        if n_b == 0 {
            return;
        }
        let dim = self.mean.len();
        let mut b_mean = vec![0.0f64; dim];
        for row in batch {
            for (m, x) in b_mean.iter_mut().zip(row.as_ref()) {
                *m += *x as f64;
            }
        }
        b_mean.iter_mut().for_each(|m| *m /= n_b as f64);
        let mut b_var = vec![0.0f64; dim];
        for row in batch {
            for ((v, x), m) in b_var.iter_mut().zip(row.as_ref()).zip(&b_mean) {
                *v += (*x as f64 - m).powi(2);
            }
        }
        b_var.iter_mut().for_each(|v| *v /= n_b as f64);
        let (n_a, n_b) = (self.count, n_b as f64);
        let total = n_a + n_b;
        for i in 0..dim {
            let delta = b_mean[i] - self.mean[i];
            let m2 = self.var[i] * n_a + b_var[i] * n_b + delta * delta * n_a * n_b / total;
            self.mean[i] += delta * n_b / total;
            self.var[i] = m2 / total;
        }
        self.count = total;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chan_update_matches_hand_computation() {
        let mut n = ObsNormalizer {
            mean: vec![0.0],
            var: vec![1.0],
            count: 1e-4,
            ..Default::default()
        };
        n.update(&[[1.0f32], [3.0]]);
        // batch mean 2, var 1; n = 2.0001; μ = 2·2/2.0001; σ² = (1e-4 + 2 + 4·1e-4·2/2.0001)/2.0001
        let total = 2.0001;
        assert!((n.mean[0] - 4.0 / total).abs() < 1e-12);
        assert!((n.var[0] - (1e-4 + 2.0 + 4.0 * 1e-4 * 2.0 / total) / total).abs() < 1e-12);
        assert_eq!(n.count, total);
    }

    #[test]
    fn statistics_that_cannot_normalise_are_named() {
        assert_eq!(ObsNormalizer::default().check(OBS_DIM), Ok(()));
        let bad = |edit: fn(&mut ObsNormalizer)| {
            let mut n = ObsNormalizer::default();
            edit(&mut n);
            n.check(OBS_DIM).unwrap_err()
        };
        assert!(bad(|n| n.var[2] = f64::NAN).starts_with("var[2] is NaN"));
        assert!(bad(|n| n.var[2] = -1e-3).starts_with("var[2] is -0.001"));
        assert!(bad(|n| n.mean[9] = f64::NEG_INFINITY).starts_with("mean[9] is -inf"));
        assert!(bad(|n| n.clip = f64::NAN).starts_with("clip is NaN"));
        assert!(bad(|n| n.epsilon = -1.0).starts_with("epsilon is -1"));
        assert!(bad(|n| n.count = f64::NAN).starts_with("count is NaN"));
        assert!(bad(|n| n.var.pop().map_or((), drop)).starts_with("115 means and 114"));
        assert!(
            bad(|n| {
                n.var[0] = 0.0;
                n.epsilon = 0.0
            })
            .starts_with("var[0] + epsilon is 0")
        );
    }

    #[test]
    fn normalisation_clips_at_ten() {
        let n = ObsNormalizer {
            mean: vec![10.0, 0.0],
            var: vec![1.2e-9, 4.0],
            count: 1.0,
            ..Default::default()
        };
        let o = n.normalize(&[10.0, 2.0]);
        assert_eq!(o[0], 0.0);
        assert!((o[1] - 1.0).abs() < 1e-6);
        assert_eq!(n.normalize(&[11.0, 0.0])[0], 10.0);
    }
}
