//! MPE's soft contact force (docs/reference-mode.md §1.2 step 2, `World.get_collision_force`).

use crate::sim::components::{AgentIndex, Force, Position, Radius};
use crate::sim::math::norm_f32;
use crate::sim::resources::WorldParams;
use bevy_ecs::prelude::*;
use glam::{DVec2, Vec2};

/// numpy's `logaddexp(0, x)` in f32 (`npy_logaddexpf`): a numerically stable softplus.
pub fn logaddexp0(x: f32) -> f32 {
    if x == 0.0 {
        std::f32::consts::LN_2
    } else if x < 0.0 {
        (x.exp()).ln_1p()
    } else {
        x + (-x).exp().ln_1p()
    }
}

/// Contact force on body a from body b, f32 as the reference (docs/reference-mode.md §1.2):
/// ```text
/// pen = k·logaddexp(0, −(d − d_min)/k),   f = c·Δ/d·pen,   Δ = p_a − p_b, d = |Δ|
/// ```
/// `delta` is Δ, `d_min` the sum of radii (0.3), `k` the margin (1e-3), `c` the stiffness (100).
/// Body b receives −f. At d = 0 this is NaN, as in the reference (the NaN guard resets it).
pub fn contact_force_pair(delta: Vec2, d_min: f32, k: f32, c: f32) -> Vec2 {
    let d = norm_f32(delta);
    let pen = logaddexp0(-(d - d_min) / k) * k;
    c * delta / d * pen
}

/// Adds the pairwise contact force to every agent, pairs (a, b), a < b, in MPE order, each f32
/// force added to the f64 total (docs/reference-mode.md §1.4). `d_min` is the pair's radius sum, 0.3 for the
/// reference's equal radii (`0.15 + 0.15` is the same f32 as `2·0.15`).
pub fn apply_soft_contacts(
    params: Res<WorldParams>,
    mut bodies: Query<(&AgentIndex, &Position, &Radius, &mut Force)>,
    mut pos: Local<Vec<Vec2>>,
    mut rad: Local<Vec<f32>>,
    mut acc: Local<Vec<DVec2>>,
) {
    let n = bodies.iter().len();
    pos.clear();
    pos.resize(n, Vec2::ZERO);
    rad.clear();
    rad.resize(n, params.agent_radius);
    acc.clear();
    acc.resize(n, DVec2::ZERO);
    for (idx, p, r, f) in &bodies {
        pos[idx.0] = p.0;
        rad[idx.0] = r.0;
        acc[idx.0] = f.0;
    }
    let r_max = rad.iter().copied().fold(0.0f32, f32::max);
    // NOTE: beyond d_min + 0.11 the softplus exp(−110) underflows f32 to exactly 0, so skipping
    // these pairs changes no bit. NaN positions still go through, as in the reference.
    let reach = 2.0 * r_max + 110.0 * params.contact_margin;
    for a in 0..n {
        for b in (a + 1)..n {
            let delta = pos[a] - pos[b];
            if delta.x.abs() > reach || delta.y.abs() > reach {
                continue;
            }
            let d_min = rad[a] + rad[b];
            let f = contact_force_pair(delta, d_min, params.contact_margin, params.contact_force);
            acc[a] = f.as_dvec2() + acc[a];
            acc[b] = (-f).as_dvec2() + acc[b];
        }
    }
    for (idx, _, _, mut f) in &mut bodies {
        f.0 = acc[idx.0];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn softplus_matches_closed_form() {
        assert_eq!(logaddexp0(0.0), std::f32::consts::LN_2);
        assert!((logaddexp0(2.0) - (1.0f32 + 2.0f32.exp()).ln()).abs() < 1e-6);
        assert!((logaddexp0(-2.0) - (1.0f32 + (-2.0f32).exp()).ln()).abs() < 1e-7);
        assert_eq!(logaddexp0(-200.0), 0.0);
    }

    #[test]
    fn overlapping_bodies_are_pushed_apart() {
        // d = 0.2, pen ≈ k·(0.1/k) = 0.1, f ≈ 100·0.1 = 10 along +x for a.
        let f = contact_force_pair(Vec2::new(0.2, 0.0), 0.3, 1e-3, 100.0);
        assert!((f.x - 10.0).abs() < 1e-3 && f.y == 0.0, "{f}");
    }

    #[test]
    fn force_is_negligible_at_one_centimetre_of_clearance() {
        let f = contact_force_pair(Vec2::new(0.31, 0.0), 0.3, 1e-3, 100.0);
        assert!(f.x > 0.0 && f.x < 1e-5, "{f}");
    }
}
