//! Float widths and the only glam ↔ parry2d conversions.
//!
//! State is f32 (parry2d's `Real`), forces f64, as the reference (docs/reference-mode.md §1.4).

use glam::Vec2;
use parry2d::math::Pose;

/// Relative pose of body 2 seen from body 1, for parry's pairwise kernels: a pure translation,
/// computed as `p2 − p1` in f32.
pub fn pose12(p1: Vec2, p2: Vec2) -> Pose {
    Pose::from_translation(p2 - p1)
}

/// Euclidean norm in f32 as numpy computes it for a 2-vector: `sqrt(x² + y²)`.
pub fn norm_f32(v: Vec2) -> f32 {
    (v.x * v.x + v.y * v.y).sqrt()
}
