//! The diagonal Gaussian policy head (SB3 `DiagGaussianDistribution`, state-independent σ).

use rand::RngExt;

/// ½·ln(2π).
pub const HALF_LN_2PI: f64 = 0.918_938_533_204_672_7;

/// Log-density of `a` under N(μ, diag(σ²)), σ = exp(log_std), summed over dimensions:
/// ```text
/// log π(a) = Σ_k [ −(a_k − μ_k)²/(2σ_k²) − log σ_k − ½·ln 2π ]
/// ```
pub fn log_prob(a: &[f32], mu: &[f32], log_std: &[f32]) -> f64 {
    a.iter()
        .zip(mu)
        .zip(log_std)
        .map(|((a, m), ls)| {
            let ls = *ls as f64;
            let z = (*a as f64 - *m as f64) / ls.exp();
            -0.5 * z * z - ls - HALF_LN_2PI
        })
        .sum()
}

/// Differential entropy of N(μ, diag(σ²)):
/// ```text
/// H = Σ_k (½ + ½·ln 2π + log σ_k)
/// ```
pub fn entropy(log_std: &[f32]) -> f64 {
    log_std
        .iter()
        .map(|ls| 0.5 + HALF_LN_2PI + *ls as f64)
        .sum()
}

/// One standard normal draw (Box–Muller on two uniform draws in (0, 1]).
pub fn standard_normal(rng: &mut impl rand::Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>();
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A sample `a = μ + σ·ε`, ε ~ N(0, I).
pub fn sample(mu: &[f32], log_std: &[f32], rng: &mut impl rand::Rng) -> Vec<f32> {
    mu.iter()
        .zip(log_std)
        .map(|(m, ls)| (*m as f64 + (*ls as f64).exp() * standard_normal(rng)) as f32)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn log_prob_matches_the_closed_form() {
        // one dim, σ = 1, at the mean: −½ ln 2π
        assert!((log_prob(&[0.0], &[0.0], &[0.0]) + HALF_LN_2PI).abs() < 1e-12);
        // σ = e, one σ away: −½ − 1 − ½ ln 2π
        let e = std::f32::consts::E;
        assert!((log_prob(&[e], &[0.0], &[1.0]) - (-0.5 - 1.0 - HALF_LN_2PI)).abs() < 1e-6);
        // dims add up
        let two = log_prob(&[0.0, e], &[0.0, 0.0], &[0.0, 1.0]);
        assert!((two - (-HALF_LN_2PI - 1.5 - HALF_LN_2PI)).abs() < 1e-6);
    }

    #[test]
    fn entropy_of_unit_gaussians() {
        assert!((entropy(&[0.0; 5]) - 5.0 * (0.5 + HALF_LN_2PI)).abs() < 1e-12);
        assert!((entropy(&[1.0]) - (1.5 + HALF_LN_2PI)).abs() < 1e-12);
    }

    #[test]
    fn samples_have_the_right_moments() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
        let xs: Vec<f64> = (0..20000)
            .map(|_| sample(&[1.0], &[(2.0f32).ln()], &mut rng)[0] as f64)
            .collect();
        let m = xs.iter().sum::<f64>() / xs.len() as f64;
        let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!((m - 1.0).abs() < 0.05 && (v - 4.0).abs() < 0.15, "{m} {v}");
    }
}
