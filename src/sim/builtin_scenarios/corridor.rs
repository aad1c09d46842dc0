//! The `corridor` scenario (docs/reference-mode.md §4.3; a code default, unused by the shipped runs).

use super::placement::{Placement, linspace};
use crate::sim::rng::ScenarioRng;
use glam::Vec2;

/// Robot (−1.2, 0) → (1.2, 0); pedestrian i starts at `(1.0 + x_noise_i, y_i + y_noise_i)` with
/// `y_i = linspace(−0.8, 0.8, N)[i]` and walks to `(−1.2, y_i)`. Draws: N y-noises, then N x-noises.
pub fn corridor_placement(active: usize, rng: &mut impl ScenarioRng) -> Placement {
    let ys = linspace(-0.8, 0.8, active);
    let (x_noise, y_noise) = noise_pair(active, rng);
    Placement {
        robot_pos: Vec2::new(-1.2, 0.0),
        robot_goal: Vec2::new(1.2, 0.0),
        ped_pos: (0..active)
            .map(|i| Vec2::new((1.0 + x_noise[i]) as f32, (ys[i] + y_noise[i]) as f32))
            .collect(),
        ped_goal: ys.iter().map(|&y| Vec2::new(-1.2, y as f32)).collect(),
    }
}

/// `y_noise = U(−0.1, 0.1)^N` then `x_noise = U(−0.1, 0.1)^N`, returned as (x, y).
pub(super) fn noise_pair(n: usize, rng: &mut impl ScenarioRng) -> (Vec<f64>, Vec<f64>) {
    let y: Vec<f64> = (0..n).map(|_| rng.uniform(-0.1, 0.1)).collect();
    let x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.1, 0.1)).collect();
    (x, y)
}
