//! The `intersection` scenario (docs/reference-mode.md §4.3; a code default, unused by the shipped runs).

use super::corridor::noise_pair;
use super::placement::{Placement, linspace};
use crate::sim::rng::ScenarioRng;
use glam::Vec2;

/// Robot (0, −1.2) → (0, 1.2); pedestrian i starts at `(−1.2 + x_noise_i, y_i + y_noise_i)` with
/// `y_i = linspace(−0.5, 0.5, N)[i]` and crosses to `(1.2, y_i)`. Same draw order as corridor.
pub fn intersection_placement(active: usize, rng: &mut impl ScenarioRng) -> Placement {
    let ys = linspace(-0.5, 0.5, active);
    let (x_noise, y_noise) = noise_pair(active, rng);
    Placement {
        robot_pos: Vec2::new(0.0, -1.2),
        robot_goal: Vec2::new(0.0, 1.2),
        ped_pos: (0..active)
            .map(|i| Vec2::new((-1.2 + x_noise[i]) as f32, (ys[i] + y_noise[i]) as f32))
            .collect(),
        ped_goal: ys.iter().map(|&y| Vec2::new(1.2, y as f32)).collect(),
    }
}
