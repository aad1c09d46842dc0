//! Bounded crowd summaries (docs/reference-mode.md §8, indices 103–114): computed in f64 from **all** active
//! neighbours, not only the K-cap written ones, and stored as f32.

use super::layout::{
    ACTIVE_FRACTION, ALIGNMENT, MAX_SLOTS, MEAN_REL_VEL, NEAREST, PRESSURE, RISK, ZONES,
};
use glam::DVec2;

/// Crowd pressure vector (docs/reference-mode.md §8, index 103):
/// ```text
/// F = Σ_{j : 1e-6 < d_j < 2}  2·exp((0.3 − d_j)/0.5)·(p − q_j)/d_j
/// ```
/// `away[j]` is p − q_j and `dist[j]` is d_j.
pub fn pressure_vector(away: &[DVec2], dist: &[f64]) -> DVec2 {
    away.iter()
        .zip(dist)
        .filter(|(_, d)| **d > 1e-6 && **d < 2.0)
        .fold(DVec2::ZERO, |f, (a, d)| {
            f + 2.0 * ((0.3 - d) / 0.5).exp() * *a / *d
        })
}

/// Pressure scalar `P = clip(log1p(|F|), 0, 10)`.
pub fn pressure(f: DVec2) -> f64 {
    f.length().ln_1p().clamp(0.0, 10.0)
}

/// Alignment of the robot's velocity with the pressure (index 104):
/// ```text
/// A = F·v/(|F||v|)  if |F| > 1e-3 and |v| > 1e-3, else 0;  clipped to [−1, 1]
/// ```
pub fn alignment(f: DVec2, v: DVec2) -> f64 {
    let (nf, nv) = (f.length(), v.length());
    if nf > 1e-3 && nv > 1e-3 {
        (f.dot(v) / (nf * nv)).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// Inverse distance `clip(1/(d + 0.1), 0, 10)`, the form of risk and J1..J3.
pub fn inverse_distance(d: f64) -> f64 {
    (1.0 / (d + 0.1)).clamp(0.0, 10.0)
}

/// Risk (index 105): `1/(d_min + 0.1)` with `d_min = min(10, min_j max(d_j, 1e-6))`.
pub fn risk(dist: &[f64]) -> f64 {
    let d_min = dist.iter().fold(10.0f64, |m, d| m.min(d.max(1e-6)));
    inverse_distance(d_min)
}

/// J1..J3 (106–108): inverse distances of the three nearest, padded with 10.
pub fn nearest_inverse_distances(dist: &[f64]) -> [f64; 3] {
    let mut three = [f64::INFINITY; 3];
    for &d in dist {
        if d < three[2] {
            three[2] = d;
            three.sort_by(|a, b| a.total_cmp(b));
        }
    }
    three.map(|d| {
        if d.is_finite() {
            inverse_distance(d)
        } else {
            10.0
        }
    })
}

/// Zone fraction L_r (109–111): `#{d_j < r}/24`, clipped to [0, 1].
pub fn zone_fraction(dist: &[f64], r: f64) -> f64 {
    (dist.iter().filter(|d| **d < r).count() as f64 / MAX_SLOTS as f64).clamp(0.0, 1.0)
}

/// Mean relative velocity (113–114): mean of `v_j − v` over `d_j < 1.5`, (0, 0) if none;
/// clipped to ±5. `rel_vel[j]` is v_j − v, unclipped.
pub fn mean_relative_velocity(rel_vel: &[DVec2], dist: &[f64]) -> DVec2 {
    let (sum, n) = rel_vel
        .iter()
        .zip(dist)
        .filter(|(_, d)| **d < 1.5)
        .fold((DVec2::ZERO, 0usize), |(s, n), (v, _)| (s + *v, n + 1));
    if n == 0 {
        DVec2::ZERO
    } else {
        (sum / n as f64).clamp(DVec2::splat(-5.0), DVec2::splat(5.0))
    }
}

/// Writes the 12 scalars. `away[j] = p − q_j`, `rel_vel[j] = v_j − v`, `dist[j] = d_j` over the
/// active neighbours; `v` is the robot velocity.
pub fn fill_crowd_summaries(
    out: &mut [f32],
    away: &[DVec2],
    rel_vel: &[DVec2],
    dist: &[f64],
    v: DVec2,
) {
    let f = pressure_vector(away, dist);
    out[PRESSURE] = pressure(f) as f32;
    out[ALIGNMENT] = alignment(f, v) as f32;
    out[RISK] = risk(dist) as f32;
    for (k, j) in nearest_inverse_distances(dist).into_iter().enumerate() {
        out[NEAREST + k] = j as f32;
    }
    for (k, r) in [0.3, 0.5, 1.0].into_iter().enumerate() {
        out[ZONES + k] = zone_fraction(dist, r) as f32;
    }
    out[ACTIVE_FRACTION] = (dist.len() as f64 / MAX_SLOTS as f64).clamp(0.0, 1.0) as f32;
    let m = mean_relative_velocity(rel_vel, dist);
    out[MEAN_REL_VEL] = m.x as f32;
    out[MEAN_REL_VEL + 1] = m.y as f32;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pressure_of_one_neighbour_at_contact_distance() {
        // d = 0.3: magnitude 2·exp(0) = 2, pointing away from the neighbour.
        let f = pressure_vector(&[DVec2::new(0.3, 0.0)], &[0.3]);
        assert!((f - DVec2::new(2.0, 0.0)).length() < 1e-12);
        assert!((pressure(f) - 3.0f64.ln()).abs() < 1e-12);
        // beyond 2 m nothing counts
        assert_eq!(
            pressure_vector(&[DVec2::new(2.5, 0.0)], &[2.5]),
            DVec2::ZERO
        );
    }

    #[test]
    fn alignment_is_cosine_or_zero_when_still() {
        let f = DVec2::new(2.0, 0.0);
        assert!((alignment(f, DVec2::new(-1.0, 0.0)) + 1.0).abs() < 1e-12);
        assert!((alignment(f, DVec2::new(1.0, 1.0)) - 0.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(alignment(f, DVec2::ZERO), 0.0);
    }

    #[test]
    fn risk_and_nearest_pad_for_small_crowds() {
        assert!((risk(&[]) - 1.0 / 10.1).abs() < 1e-12);
        assert!((risk(&[0.0]) - 1.0 / (1e-6 + 0.1)).abs() < 1e-12);
        let j = nearest_inverse_distances(&[0.9, 0.4]);
        assert!((j[0] - 2.0).abs() < 1e-12 && (j[1] - 1.0).abs() < 1e-12 && j[2] == 10.0);
    }

    #[test]
    fn zones_are_strict_and_over_24() {
        let d = [0.2, 0.3, 0.49, 0.99, 1.0];
        assert_eq!(zone_fraction(&d, 0.3), 1.0 / 24.0);
        assert_eq!(zone_fraction(&d, 0.5), 3.0 / 24.0);
        assert_eq!(zone_fraction(&d, 1.0), 4.0 / 24.0);
    }

    #[test]
    fn mean_relative_velocity_uses_the_1_5_m_disc() {
        let v = [
            DVec2::new(1.0, 0.0),
            DVec2::new(3.0, 2.0),
            DVec2::new(100.0, 0.0),
        ];
        let m = mean_relative_velocity(&v, &[0.5, 1.2, 1.6]);
        assert_eq!(m, DVec2::new(2.0, 1.0));
        assert_eq!(mean_relative_velocity(&v, &[2.0, 2.0, 2.0]), DVec2::ZERO);
    }
}
