//! Where a scenario puts the robot, the pedestrians and their goals, and the draws the
//! scenarios share.

use crate::sim::rng::ScenarioRng;
use glam::Vec2;

/// Start positions and goals of the robot and the active pedestrians (f32, as stored by the
/// reference), pedestrians in slot order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Placement {
    /// Robot start, m.
    pub robot_pos: Vec2,
    /// Robot goal, m.
    pub robot_goal: Vec2,
    /// Pedestrian starts, m.
    pub ped_pos: Vec<Vec2>,
    /// Pedestrian goals, m.
    pub ped_goal: Vec<Vec2>,
}

/// Parking spot of inactive slot `slot` (docs/reference-mode.md §4.4):
/// ```text
/// p = (100 + 10·i + U(−0.1, 0.1), 100 + 10·i + U(−0.1, 0.1))
/// ```
/// two draws per slot, x then y.
pub fn parking_spot(slot: usize, rng: &mut impl ScenarioRng) -> Vec2 {
    let base = 100.0 + 10.0 * slot as f64;
    let x = base + rng.uniform(-0.1, 0.1);
    let y = base + rng.uniform(-0.1, 0.1);
    Vec2::new(x as f32, y as f32)
}

/// numpy's `linspace(start, stop, n)`: `start + k·step` with the last point set to `stop`.
pub fn linspace(start: f64, stop: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![start],
        _ => {
            let step = (stop - start) / (n - 1) as f64;
            let mut v: Vec<f64> = (0..n).map(|k| start + k as f64 * step).collect();
            v[n - 1] = stop;
            v
        }
    }
}

/// Two uniform draws (x then y) as one f32 point, like `uniform(lo, hi, size=2).astype(f32)`.
pub(crate) fn uniform_point(rng: &mut impl ScenarioRng, lo: f64, hi: f64) -> Vec2 {
    let x = rng.uniform(lo, hi);
    let y = rng.uniform(lo, hi);
    Vec2::new(x as f32, y as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linspace_matches_numpy() {
        assert_eq!(
            linspace(-0.8, 0.8, 5),
            vec![-0.8, -0.4, 0.0, 0.40000000000000013, 0.8]
        );
        assert_eq!(linspace(-0.5, 0.5, 1), vec![-0.5]);
    }
}
