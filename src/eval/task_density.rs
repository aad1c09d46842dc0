//! The crowd density of a task, the same for every agent that runs it (docs/scenario-files.md,
//! "Density"): how many people share the corridor of the straight start–goal segment, from what
//! the task holds before any robot acts.
//!
//! ```text
//! ρ_task = mean_t #{ i : dist(p_i(t), [S, G]) ≤ w } / (2·w·|G − S| + π·w²),   w = 1 scene unit
//! ```
//! - a replay: `p_i(t)` the **recorded** positions at every step time of the episode's window
//!   (start to start + step limit), whatever the robot does (a reactive hand-over changes the
//!   simulated crowd, not the recording);
//! - any other scenario: the pedestrians where the episode placed them (t = 0 only: an SFM or
//!   ORCA crowd reacts to the robot from the first step on).
//!
//! The robot-path density ([`super::metrics::EpisodeRecord::local_density`]) measures what the
//! robot met, which depends on where it went; this does not.

use crate::env::CrowdEnv;
use crate::sim::recorded_crowds::ReplayCrowd;
use glam::Vec2;

/// The corridor's half-width, scene units (the robot-path density's radius).
pub const CORRIDOR_HALF_WIDTH: f32 = 1.0;

/// Distance from `p` to the segment `[a, b]`.
pub fn segment_distance(p: Vec2, a: Vec2, b: Vec2) -> f32 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 == 0.0 {
        return p.distance(a);
    }
    let u = ((p - a).dot(ab) / len2).clamp(0.0, 1.0);
    p.distance(a + ab * u)
}

/// Area of the corridor of half-width `w` around a segment of length `len`: a rectangle with
/// two half-discs.
pub fn corridor_area(len: f32, w: f32) -> f64 {
    2.0 * f64::from(w) * f64::from(len) + std::f64::consts::PI * f64::from(w).powi(2)
}

/// The density of the task the env has just been reset to (call right after `reset`).
pub fn task_density(env: &CrowdEnv) -> f64 {
    let snap = env.snapshot();
    let (s, g) = (snap.robot_pos, snap.goal);
    let w = CORRIDOR_HALF_WIDTH;
    let area = corridor_area(s.distance(g), w);
    let inside = |p: Vec2| segment_distance(p, s, g) <= w;
    let Some(crowd) = env.world().get_resource::<ReplayCrowd>() else {
        let n = snap
            .ped_pos
            .iter()
            .zip(&snap.ped_active)
            .filter(|&(&p, &a)| a && inside(p))
            .count();
        return n as f64 / area;
    };
    let spec = &crowd.spec;
    let steps = env.episode_max_steps();
    let mut total = 0usize;
    for step in 0..=steps {
        let t = crowd.time_at(step);
        total += (0..spec.recording.tracks.len())
            .filter_map(|k| spec.scene_position(k, t))
            .filter(|&p| inside(p))
            .count();
    }
    total as f64 / f64::from(steps + 1) / area
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_corridor_is_a_rectangle_with_two_half_discs() {
        let (a, b) = (Vec2::ZERO, Vec2::new(2.0, 0.0));
        assert_eq!(segment_distance(Vec2::new(1.0, 0.5), a, b), 0.5);
        assert_eq!(segment_distance(Vec2::new(3.0, 0.0), a, b), 1.0);
        assert_eq!(segment_distance(Vec2::new(-0.6, 0.8), a, b), 1.0);
        assert!((corridor_area(2.0, 1.0) - (4.0 + std::f64::consts::PI)).abs() < 1e-12);
    }
}
