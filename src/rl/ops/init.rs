//! Orthogonal initialisation (SB3 `ortho_init`, docs/reference-mode.md §10.1), seeded and deterministic.

use crate::rl::ops::gaussian::standard_normal;

/// A `rows × cols` matrix (row-major) with orthonormal rows or columns, scaled by `gain`, as
/// `torch.nn.init.orthogonal_`: QR (Gram–Schmidt) of a Gaussian matrix.
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut impl rand::Rng) -> Vec<f32> {
    // Orthonormalise the vectors of the larger dimension's transpose: work on k = min vectors
    // of length n = max.
    let (k, n, transpose) = if rows <= cols {
        (rows, cols, false)
    } else {
        (cols, rows, true)
    };
    let mut q: Vec<Vec<f64>> = Vec::with_capacity(k);
    while q.len() < k {
        let mut v: Vec<f64> = (0..n).map(|_| standard_normal(rng)).collect();
        for u in &q {
            let d: f64 = v.iter().zip(u).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(u).for_each(|(a, b)| *a -= d * b);
        }
        let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt();
        if norm > 1e-9 {
            v.iter_mut().for_each(|a| *a /= norm);
            q.push(v);
        }
    }
    let mut out = vec![0.0f32; rows * cols];
    for r in 0..rows {
        for c in 0..cols {
            let x = if transpose { q[c][r] } else { q[r][c] };
            out[r * cols + c] = (gain * x) as f32;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn rows_are_orthonormal_times_gain() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
        let w = orthogonal(5, 64, 2.0, &mut rng);
        for i in 0..5 {
            for j in 0..5 {
                let d: f32 = (0..64).map(|c| w[i * 64 + c] * w[j * 64 + c]).sum();
                let want = if i == j { 4.0 } else { 0.0 };
                assert!((d - want).abs() < 1e-4, "{i} {j} {d}");
            }
        }
        // tall matrices have orthonormal columns
        let w = orthogonal(64, 5, 1.0, &mut rng);
        let d: f32 = (0..64).map(|r| w[r * 5] * w[r * 5 + 1]).sum();
        assert!(d.abs() < 1e-5);
    }
}
