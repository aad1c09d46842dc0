//! Whole-crowd statistics of a set of tracks on a recording's rows, and the distance between a
//! recorded and a simulated crowd's distributions (docs/realism.md §3): walking speed,
//! nearest-neighbour distance, the time-to-collision interaction energy of Karamouzas, Skinner
//! & Guy (PRL 113, 238701, 2014), and the speed–density relation (fundamental diagram).

use crate::sim::recorded_crowds::{RECORDED_BODY_RADIUS_M, Track};
use glam::DVec2;

/// Truncation time τ0 of the interaction energy, s (Karamouzas et al. 2014 fit τ0 ≈ 3 s).
pub const ENERGY_TAU0_S: f64 = 3.0;
/// Longest time to collision counted, s.
pub const TTC_MAX_S: f64 = 10.0;
/// Radius of the disc in which the local density is counted, m.
pub const DENSITY_RADIUS_M: f64 = 2.0;
/// Width of a density bin of the fundamental diagram, pedestrians/m².
pub const DENSITY_BIN: f64 = 0.1;
/// Fewest samples a density bin needs to be drawn.
pub const MIN_BIN_SAMPLES: usize = 20;

/// One pedestrian on one row: position and, when it was also on the row before, velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Sample {
    pos: DVec2,
    vel: Option<DVec2>,
}

/// Samples by row index k (time k·period).
fn rows(tracks: &[Track], period: f64) -> Vec<Vec<Sample>> {
    let mut out: Vec<Vec<Sample>> = Vec::new();
    for tr in tracks {
        for i in 0..tr.times.len() {
            let k = (tr.times[i] / period).round();
            if k.is_nan() || k < 0.0 {
                continue;
            }
            let k = k as usize;
            if out.len() <= k {
                out.resize(k + 1, Vec::new());
            }
            let vel = (i > 0 && ((tr.times[i] - tr.times[i - 1]) - period).abs() < 1e-6 * period)
                .then(|| (tr.points[i] - tr.points[i - 1]) / period);
            out[k].push(Sample {
                pos: tr.points[i],
                vel,
            });
        }
    }
    out
}

/// The crowd statistics of a set of tracks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CrowdStats {
    /// Speeds between consecutive rows, m/s.
    pub speed: Vec<f64>,
    /// Distance of each pedestrian to its nearest neighbour on each row with two or more, m.
    pub nearest: Vec<f64>,
    /// Interaction energy E(τ) of every approaching pair with 0 < τ ≤ [`TTC_MAX_S`].
    pub energy: Vec<f64>,
    /// (local density /m², speed m/s) of every sample with a velocity.
    pub density_speed: Vec<(f64, f64)>,
}

/// Time to collision of two discs of combined radius `r` at relative position `x` (of the
/// other from me) and relative velocity `v`: the least τ ≥ 0 with |x + v·τ| = r,
/// ```text
/// τ = (−x·v − √((x·v)² − |v|²(|x|² − r²))) / |v|²
/// ```
/// `None` when they do not meet, or already overlap.
pub fn time_to_collision(x: DVec2, v: DVec2, r: f64) -> Option<f64> {
    let a = v.length_squared();
    let b = x.dot(v);
    let c = x.length_squared() - r * r;
    if c <= 0.0 || b >= 0.0 || a <= 0.0 {
        return None;
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    Some((-b - disc.sqrt()) / a)
}

/// The time-to-collision interaction energy of Karamouzas et al. (2014), unit amplitude:
/// ```text
/// E(τ) = τ⁻² · exp(−τ/τ0)
/// ```
pub fn interaction_energy(tau: f64) -> f64 {
    tau.powi(-2) * (-tau / ENERGY_TAU0_S).exp()
}

/// The statistics of `tracks` on rows `period` apart (bodies of radius
/// [`RECORDED_BODY_RADIUS_M`]).
pub fn crowd_stats(tracks: &[Track], period: f64) -> CrowdStats {
    let mut s = CrowdStats::default();
    let r = 2.0 * RECORDED_BODY_RADIUS_M;
    let r_density_sq = DENSITY_RADIUS_M * DENSITY_RADIUS_M;
    let area = std::f64::consts::PI * r_density_sq;
    for row in rows(tracks, period) {
        for (i, a) in row.iter().enumerate() {
            let mut nearest = f64::INFINITY;
            let mut around = 0usize;
            for (j, b) in row.iter().enumerate() {
                if i == j {
                    continue;
                }
                let d2 = a.pos.distance_squared(b.pos);
                nearest = nearest.min(d2);
                if d2 < r_density_sq {
                    around += 1;
                }
                if j > i
                    && let (Some(va), Some(vb)) = (a.vel, b.vel)
                    && let Some(tau) = time_to_collision(b.pos - a.pos, vb - va, r)
                    && tau > 0.0
                    && tau <= TTC_MAX_S
                {
                    s.energy.push(interaction_energy(tau));
                }
            }
            if nearest.is_finite() {
                s.nearest.push(nearest.sqrt());
            }
            if let Some(v) = a.vel {
                s.speed.push(v.length());
                s.density_speed.push((around as f64 / area, v.length()));
            }
        }
    }
    s
}

/// 1-Wasserstein distance between two samples' distributions, the area between their
/// empirical CDFs:
/// ```text
/// W1(a, b) = ∫ |F_a(x) − F_b(x)| dx
/// ```
/// 0 when either is empty.
pub fn wasserstein_1(a: &[f64], b: &[f64]) -> f64 {
    cdf_walk(a, b).0
}

/// Kolmogorov–Smirnov distance, sup |F_a − F_b|; 0 when either is empty.
pub fn kolmogorov_smirnov(a: &[f64], b: &[f64]) -> f64 {
    cdf_walk(a, b).1
}

/// (W1, KS) in one merge of the sorted samples. Non-finite samples are left out (a NaN compares
/// false with every step of the walk, so kept it would never be passed).
fn cdf_walk(a: &[f64], b: &[f64]) -> (f64, f64) {
    let sorted = |v: &[f64]| {
        let mut v: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        v.sort_by(f64::total_cmp);
        v
    };
    let (a, b) = (sorted(a), sorted(b));
    if a.is_empty() || b.is_empty() {
        return (0.0, 0.0);
    }
    let (na, nb) = (a.len() as f64, b.len() as f64);
    let (mut i, mut j) = (0usize, 0usize);
    let (mut w1, mut ks) = (0.0f64, 0.0f64);
    let mut x = a[0].min(b[0]);
    while i < a.len() || j < b.len() {
        let next = match (a.get(i), b.get(j)) {
            (Some(&p), Some(&q)) => p.min(q),
            (Some(&p), None) => p,
            (None, Some(&q)) => q,
            (None, None) => break,
        };
        let gap = (i as f64 / na - j as f64 / nb).abs();
        w1 += gap * (next - x);
        ks = ks.max(gap);
        x = next;
        while i < a.len() && a[i] <= x {
            i += 1;
        }
        while j < b.len() && b[j] <= x {
            j += 1;
        }
    }
    (w1, ks.max((i as f64 / na - j as f64 / nb).abs()))
}

/// The fundamental diagram: mean speed per density bin of width [`DENSITY_BIN`], bins with at
/// least [`MIN_BIN_SAMPLES`] samples, as (bin centre /m², mean m/s, std m/s).
pub fn fundamental_diagram(density_speed: &[(f64, f64)]) -> Vec<(f64, f64, f64)> {
    let mut bins: Vec<Vec<f64>> = Vec::new();
    for &(d, v) in density_speed {
        let k = (d / DENSITY_BIN).floor() as usize;
        if bins.len() <= k {
            bins.resize(k + 1, Vec::new());
        }
        bins[k].push(v);
    }
    bins.iter()
        .enumerate()
        .filter(|(_, b)| b.len() >= MIN_BIN_SAMPLES)
        .map(|(k, b)| {
            let n = b.len() as f64;
            let m = b.iter().sum::<f64>() / n;
            let var = b.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n;
            ((k as f64 + 0.5) * DENSITY_BIN, m, var.sqrt())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_samples_end_the_walk_instead_of_hanging_it() {
        let a = [0.0, f64::NAN, 1.0, f64::INFINITY];
        let b = [0.5, f64::NAN, f64::NEG_INFINITY];
        assert_eq!(wasserstein_1(&a, &b), wasserstein_1(&[0.0, 1.0], &[0.5]));
        assert_eq!(kolmogorov_smirnov(&[f64::NAN], &[f64::NAN]), 0.0);
    }

    #[test]
    fn wasserstein_of_a_shift_is_the_shift() {
        let a = [0.0, 1.0, 2.0, 3.0];
        let b = [0.5, 1.5, 2.5, 3.5];
        assert!((wasserstein_1(&a, &b) - 0.5).abs() < 1e-12);
        assert!((kolmogorov_smirnov(&a, &b) - 0.25).abs() < 1e-12);
        assert_eq!(wasserstein_1(&a, &a), 0.0);
        // unequal sizes: {0} against {0, 1} differ by 1/2 over [0, 1]
        assert!((wasserstein_1(&[0.0], &[0.0, 1.0]) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn head_on_walkers_meet_when_the_gap_closes() {
        // 3 m apart, closing at 2 m/s, discs of 0.6 m: τ = (3 − 0.6)/2 = 1.2 s
        let tau = time_to_collision(DVec2::new(3.0, 0.0), DVec2::new(-2.0, 0.0), 0.6).unwrap();
        assert!((tau - 1.2).abs() < 1e-12);
        assert!(time_to_collision(DVec2::new(3.0, 0.0), DVec2::new(2.0, 0.0), 0.6).is_none());
        assert!(time_to_collision(DVec2::new(3.0, 0.0), DVec2::new(0.0, 2.0), 0.6).is_none());
        assert!((interaction_energy(3.0) - (-1.0f64).exp() / 9.0).abs() < 1e-12);
    }
}
