//! Adam over one flat parameter vector, as `torch.optim.Adam` (SB3's optimiser) computes it,
//! with the global gradient-norm clipping of `torch.nn.utils.clip_grad_norm_` [PPO-2, PPO-8].
//! One pass over contiguous memory instead of a few tensor ops per parameter.

use crate::rl::ops::kernels::multiversion;
use std::path::Path;

/// Adam's first and second moments and step count.
#[derive(Clone, Debug, PartialEq)]
pub struct Adam {
    /// Learning rate.
    pub lr: f32,
    /// β1, β2.
    pub betas: (f32, f32),
    /// ε (SB3: 1e-5).
    pub eps: f32,
    /// Steps taken.
    pub step: u64,
    m: Vec<f32>,
    v: Vec<f32>,
}

/// The Adam state file could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum AdamFileError {
    /// I/O.
    #[error("{}: {cause}", .path.display())]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// Why.
        cause: std::io::Error,
    },
    /// Not an Adam state of this network.
    #[error("{}: {reason}; resume from a periodic/ checkpoint written by this version of throng", .path.display())]
    Format {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        reason: String,
    },
}

const MAGIC: &[u8; 16] = b"throng-adam-v1\n\0";

impl Adam {
    /// Zero moments for `n` parameters.
    pub fn new(n: usize, lr: f32, eps: f32) -> Self {
        Self {
            lr,
            betas: (0.9, 0.999),
            eps,
            step: 0,
            m: vec![0.0; n],
            v: vec![0.0; n],
        }
    }

    /// One step: `params ← params − lr/(1 − β1ᵗ) · m / (√v/√(1 − β2ᵗ) + ε)` with
    /// `m ← m + (1 − β1)(g − m)` and `v ← β2·v + (1 − β2)·g²` (torch's `_single_tensor_adam`).
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert_eq!(params.len(), self.m.len(), "Adam: parameter count changed");
        assert_eq!(grads.len(), self.m.len(), "Adam: gradient count differs");
        self.step += 1;
        let (b1, b2) = self.betas;
        // NOTE: torch computes the bias corrections as Python floats (f64).
        let t = self.step as i32;
        let bc1 = 1.0 - f64::from(b1).powi(t);
        let bc2_sqrt = (1.0 - f64::from(b2).powi(t)).sqrt() as f32;
        let step_size = (f64::from(self.lr) / bc1) as f32;
        adam_update(
            params,
            grads,
            &mut self.m,
            &mut self.v,
            [b1, b2, step_size, bc2_sqrt, self.eps],
        );
    }

    /// Saves the moments and step count (little-endian binary).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn save(&self, path: &Path) -> Result<(), AdamFileError> {
        let mut buf = Vec::with_capacity(40 + 8 * self.m.len());
        buf.extend_from_slice(MAGIC);
        buf.extend_from_slice(&self.step.to_le_bytes());
        buf.extend_from_slice(&(self.m.len() as u64).to_le_bytes());
        for x in self.m.iter().chain(&self.v) {
            buf.extend_from_slice(&x.to_le_bytes());
        }
        std::fs::write(path, buf).map_err(|cause| AdamFileError::Io {
            path: path.to_path_buf(),
            cause,
        })
    }

    /// Restores the state saved by [`Adam::save`] into an optimiser for the same parameters.
    ///
    /// # Errors
    /// Unreadable, not an Adam state, another parameter count, or non-finite moments.
    pub fn load(&mut self, path: &Path) -> Result<(), AdamFileError> {
        let format = |reason: String| AdamFileError::Format {
            path: path.to_path_buf(),
            reason,
        };
        let bytes = std::fs::read(path).map_err(|cause| AdamFileError::Io {
            path: path.to_path_buf(),
            cause,
        })?;
        let n = self.m.len();
        let want = MAGIC.len() + 16 + 8 * n;
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(format("not a throng Adam state".into()));
        }
        if bytes.len() != want {
            return Err(format(format!(
                "{} bytes, expected {want} for {n} parameters",
                bytes.len()
            )));
        }
        let u64_at = |o: usize| {
            let mut b = [0u8; 8];
            b.copy_from_slice(&bytes[o..o + 8]);
            u64::from_le_bytes(b)
        };
        let step = u64_at(MAGIC.len());
        if u64_at(MAGIC.len() + 8) != n as u64 {
            return Err(format(format!(
                "holds {} parameters, the network has {n}",
                u64_at(MAGIC.len() + 8)
            )));
        }
        let floats: Vec<f32> = bytes[MAGIC.len() + 16..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        let (m, v) = floats.split_at(n);
        if m.iter().any(|x| !x.is_finite()) || v.iter().any(|x| !x.is_finite() || *x < 0.0) {
            return Err(format("non-finite or negative moments".into()));
        }
        self.step = step;
        self.m.copy_from_slice(m);
        self.v.copy_from_slice(v);
        Ok(())
    }
}

multiversion! {
    /// The element-wise part of [`Adam::step`]; `k` = [β1, β2, lr/(1 − β1ᵗ), √(1 − β2ᵗ), ε].
    fn adam_update(p: &mut [f32], g: &[f32], m: &mut [f32], v: &mut [f32], k: [f32; 5]) {
        let [b1, b2, step_size, bc2_sqrt, eps] = k;
        for (((p, g), m), v) in p.iter_mut().zip(g).zip(m.iter_mut()).zip(v.iter_mut()) {
            *m += (*g - *m) * (1.0 - b1);
            *v = *v * b2 + *g * *g * (1.0 - b2);
            let denom = v.sqrt() / bc2_sqrt + eps;
            *p -= step_size * *m / denom;
        }
    }
}

/// Scales `grads` so their global L2 norm is at most `max_norm`:
/// `coef = max_norm / (‖g‖ + 1e-6)`, applied when below 1 (`clip_grad_norm_`). Returns ‖g‖.
pub fn clip_global_norm(grads: &mut [f32], max_norm: f64) -> f64 {
    let norm = grads
        .iter()
        .map(|g| f64::from(*g) * f64::from(*g))
        .sum::<f64>()
        .sqrt();
    let coef = max_norm / (norm + 1e-6);
    if coef < 1.0 {
        let c = coef as f32;
        grads.iter_mut().for_each(|g| *g *= c);
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_adam_steps_by_hand() {
        // step 1: m = 0.1·g, v = 0.001·g², bias-corrected m̂ = g, v̂ = g² → Δ = lr·g/(|g| + ε)
        let mut a = Adam::new(2, 0.1, 1e-8);
        let mut p = [1.0f32, -1.0];
        a.step(&mut p, &[2.0, -0.5]);
        assert!(
            (p[0] - 0.9).abs() < 1e-6 && (p[1] + 0.9).abs() < 1e-6,
            "{p:?}"
        );
        // step 2 with g = 0 on the first parameter: m = 0.9·0.2 = 0.18, v = 0.999·0.004
        a.step(&mut p, &[0.0, -0.5]);
        let m_hat = 0.18f64 / (1.0 - 0.81);
        let v_hat = 0.999f64 * 0.004 / (1.0 - 0.998_001);
        let want = 0.9 - 0.1 * m_hat / (v_hat.sqrt() + 1e-8);
        assert!((f64::from(p[0]) - want).abs() < 1e-6, "{} vs {want}", p[0]);
    }

    #[test]
    fn clipping_scales_to_the_max_norm_and_leaves_small_gradients() {
        let mut g = [3.0f32, 4.0];
        assert_eq!(clip_global_norm(&mut g, 0.5), 5.0);
        let n = ((g[0] * g[0] + g[1] * g[1]) as f64).sqrt();
        assert!((n - 0.5).abs() < 1e-6, "{n}");
        let mut small = [0.1f32, 0.0];
        clip_global_norm(&mut small, 0.5);
        assert_eq!(small, [0.1, 0.0]);
    }

    #[test]
    fn state_round_trips_and_rejects_other_networks() {
        let dir = std::env::temp_dir().join(format!("throng-adam-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("adam.bin");
        let mut a = Adam::new(3, 3e-4, 1e-5);
        let mut p = [0.5f32, 1.0, -2.0];
        a.step(&mut p, &[0.1, -0.2, 0.3]);
        a.save(&path).unwrap();
        let mut b = Adam::new(3, 3e-4, 1e-5);
        b.load(&path).unwrap();
        assert_eq!(a, b);
        let mut other = Adam::new(4, 3e-4, 1e-5);
        let e = other.load(&path).unwrap_err().to_string();
        assert!(e.contains("expected"), "{e}");
        std::fs::write(&path, b"nope").unwrap();
        assert!(
            b.load(&path)
                .unwrap_err()
                .to_string()
                .contains("not a throng Adam state")
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
