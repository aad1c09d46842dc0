//! CMA-ES, the (μ/μ_w, λ) evolution strategy with covariance matrix adaptation, as Hansen's
//! tutorial states it ("The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772, Fig. 6 /
//! Table 1 defaults), for the few dimensions of a pedestrian model. Written here rather than
//! taken from the `cmaes` crate: that crate's nalgebra/statrs tree turns on new features of
//! crates throng already builds (matrixmultiply, getrandom), which would rebuild the whole
//! learning stack. Seeded (Xoshiro256++ with Box–Muller normals) and sequential, so one seed
//! gives one result.

use crate::sim::rng::{FastRng, ScenarioRng};

/// A point and its objective value.
#[derive(Clone, Debug, PartialEq)]
pub struct Candidate {
    /// The point.
    pub x: Vec<f64>,
    /// f(x).
    pub value: f64,
}

/// What a run found.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// The best point evaluated.
    pub best: Candidate,
    /// Objective evaluations.
    pub evaluations: usize,
}

/// A standard normal draw (Box–Muller on two uniforms in (0, 1]).
fn normal(rng: &mut FastRng) -> f64 {
    let u1 = 1.0 - rng.uniform(0.0, 1.0);
    let u2 = rng.uniform(0.0, 1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Eigen-decomposition of a symmetric matrix by cyclic Jacobi rotations: `(values, vectors)`
/// with `a = V·diag(values)·Vᵀ`, eigenvectors as the columns of `V` (row-major `n×n`).
pub fn symmetric_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let mut a = a.to_vec();
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    for _sweep in 0..100 {
        let off: f64 = (0..n)
            .flat_map(|i| (0..n).filter(move |&j| j != i).map(move |j| (i, j)))
            .map(|(i, j)| a[i * n + j] * a[i * n + j])
            .sum();
        if off < 1e-30 {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq.abs() < 1e-300 {
                    continue;
                }
                let theta = (a[q * n + q] - a[p * n + p]) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                for k in 0..n {
                    let akp = a[k * n + p];
                    let akq = a[k * n + q];
                    a[k * n + p] = c * akp - s * akq;
                    a[k * n + q] = s * akp + c * akq;
                }
                for k in 0..n {
                    let apk = a[p * n + k];
                    let aqk = a[q * n + k];
                    a[p * n + k] = c * apk - s * aqk;
                    a[q * n + k] = s * apk + c * aqk;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    ((0..n).map(|i| a[i * n + i]).collect(), v)
}

/// Minimises `f` from `mean` with step size `sigma`: `population` candidates a generation
/// (at least 2), `generations` generations, draws from `seed`. Ties in f keep the sampling
/// order.
pub fn minimise(
    mut f: impl FnMut(&[f64]) -> f64,
    mean: &[f64],
    sigma: f64,
    population: usize,
    generations: usize,
    seed: u64,
) -> Outcome {
    let n = mean.len();
    let nf = n as f64;
    let lambda = population.max(2);
    let mu = lambda / 2;
    let raw: Vec<f64> = (0..mu)
        .map(|i| (mu as f64 + 0.5).ln() - ((i + 1) as f64).ln())
        .collect();
    let total: f64 = raw.iter().sum();
    let w: Vec<f64> = raw.iter().map(|x| x / total).collect();
    let mu_eff = 1.0 / w.iter().map(|x| x * x).sum::<f64>();
    let c_sigma = (mu_eff + 2.0) / (nf + mu_eff + 5.0);
    let d_sigma = 1.0 + 2.0 * (((mu_eff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + c_sigma;
    let c_c = (4.0 + mu_eff / nf) / (nf + 4.0 + 2.0 * mu_eff / nf);
    let c_1 = 2.0 / ((nf + 1.3).powi(2) + mu_eff);
    let c_mu = (1.0 - c_1).min(2.0 * (mu_eff - 2.0 + 1.0 / mu_eff) / ((nf + 2.0).powi(2) + mu_eff));
    let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));

    let mut rng = FastRng::new(seed);
    let mut m = mean.to_vec();
    let mut sigma = sigma;
    let mut c = vec![0.0; n * n];
    for i in 0..n {
        c[i * n + i] = 1.0;
    }
    let mut p_sigma = vec![0.0; n];
    let mut p_c = vec![0.0; n];
    let mut best = Candidate {
        x: m.clone(),
        value: f64::INFINITY,
    };
    let mut evaluations = 0;
    for g in 0..generations {
        let (values, b) = symmetric_eigen(&c, n);
        let d: Vec<f64> = values.iter().map(|v| v.max(1e-20).sqrt()).collect();
        // y_k = B·D·z_k, x_k = m + σ·y_k
        let mut pop: Vec<(Vec<f64>, Vec<f64>, f64)> = Vec::with_capacity(lambda);
        for _ in 0..lambda {
            let z: Vec<f64> = (0..n).map(|_| normal(&mut rng)).collect();
            let y: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| b[i * n + j] * d[j] * z[j]).sum())
                .collect();
            let x: Vec<f64> = (0..n).map(|i| m[i] + sigma * y[i]).collect();
            let v = f(&x);
            evaluations += 1;
            let v = if v.is_nan() { f64::INFINITY } else { v };
            if v < best.value {
                best = Candidate {
                    x: x.clone(),
                    value: v,
                };
            }
            pop.push((x, y, v));
        }
        pop.sort_by(|a, b| a.2.total_cmp(&b.2));
        let y_w: Vec<f64> = (0..n)
            .map(|i| (0..mu).map(|k| w[k] * pop[k].1[i]).sum())
            .collect();
        for i in 0..n {
            m[i] += sigma * y_w[i];
        }
        // C^{-1/2}·y_w = B·D⁻¹·Bᵀ·y_w
        let bt_y: Vec<f64> = (0..n)
            .map(|j| (0..n).map(|i| b[i * n + j] * y_w[i]).sum())
            .collect();
        let inv_sqrt_y: Vec<f64> = (0..n)
            .map(|i| (0..n).map(|j| b[i * n + j] * bt_y[j] / d[j]).sum())
            .collect();
        let k_sigma = (c_sigma * (2.0 - c_sigma) * mu_eff).sqrt();
        for i in 0..n {
            p_sigma[i] = (1.0 - c_sigma) * p_sigma[i] + k_sigma * inv_sqrt_y[i];
        }
        let ps_norm = p_sigma.iter().map(|x| x * x).sum::<f64>().sqrt();
        let h_sigma = ps_norm / (1.0 - (1.0 - c_sigma).powi(2 * (g as i32 + 1))).sqrt()
            < (1.4 + 2.0 / (nf + 1.0)) * chi_n;
        let h = if h_sigma { 1.0 } else { 0.0 };
        let k_c = (c_c * (2.0 - c_c) * mu_eff).sqrt();
        for i in 0..n {
            p_c[i] = (1.0 - c_c) * p_c[i] + h * k_c * y_w[i];
        }
        let delta_h = (1.0 - h) * c_c * (2.0 - c_c);
        for i in 0..n {
            for j in 0..n {
                let rank_mu: f64 = (0..mu).map(|k| w[k] * pop[k].1[i] * pop[k].1[j]).sum();
                c[i * n + j] = (1.0 - c_1 - c_mu) * c[i * n + j]
                    + c_1 * (p_c[i] * p_c[j] + delta_h * c[i * n + j])
                    + c_mu * rank_mu;
            }
        }
        sigma *= ((c_sigma / d_sigma) * (ps_norm / chi_n - 1.0)).exp();
    }
    Outcome { best, evaluations }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eigen_decomposition_rebuilds_the_matrix() {
        let a = [4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0];
        let (vals, v) = symmetric_eigen(&a, 3);
        for i in 0..3 {
            for j in 0..3 {
                let r: f64 = (0..3).map(|k| v[i * 3 + k] * vals[k] * v[j * 3 + k]).sum();
                assert!((r - a[i * 3 + j]).abs() < 1e-10, "{i} {j}");
            }
        }
    }

    #[test]
    fn finds_the_minimum_of_a_shifted_ellipsoid_and_repeats_itself() {
        let f =
            |x: &[f64]| (x[0] - 1.0).powi(2) + 10.0 * (x[1] + 2.0).powi(2) + (x[2] - 0.5).powi(2);
        let a = minimise(f, &[0.0; 3], 1.0, 10, 80, 7);
        assert!(a.best.value < 1e-8, "{a:?}");
        assert!((a.best.x[1] + 2.0).abs() < 1e-4);
        assert_eq!(a, minimise(f, &[0.0; 3], 1.0, 10, 80, 7));
        assert_ne!(a, minimise(f, &[0.0; 3], 1.0, 10, 80, 8));
        assert_eq!(a.evaluations, 800);
    }
}
