//! Scenarios: where the robot, the pedestrians and their goals start (docs/reference-mode.md §4).
//!
//! Each scenario is a pure function of a [`ScenarioRng`] stream returning a [`Layout`]; the
//! draw order is the reference's (docs/reference-mode.md Appendix B), so the `reference` RNG replays the
//! authors' episodes layout for layout.

mod circle;
mod corridor;
mod intersection;
mod random;

pub use circle::circle_layout;
pub use corridor::corridor_layout;
pub use intersection::intersection_layout;
pub use random::random_layout;

use crate::sim::rng::ScenarioRng;
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// Most pedestrians the observation layout supports (`MAX_NPCS`, docs/reference-mode.md §4.4).
pub const MAX_PEDESTRIANS: usize = 24;

/// A named scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scenario {
    /// Uniform spawns and goals in ±1.1 (evaluation, half of training).
    Random,
    /// Agents on a unit circle heading to the antipode (half of training).
    Circle,
    /// Pedestrians walking against the robot down a corridor.
    Corridor,
    /// Pedestrians crossing the robot's path.
    Intersection,
}

impl Scenario {
    /// All scenarios, for help texts.
    pub const ALL: [Scenario; 4] = [
        Scenario::Random,
        Scenario::Circle,
        Scenario::Corridor,
        Scenario::Intersection,
    ];

    /// The reference's name.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Random => "random",
            Scenario::Circle => "circle",
            Scenario::Corridor => "corridor",
            Scenario::Intersection => "intersection",
        }
    }

    /// Whether the scenario is defined without pedestrians (only `random` is).
    pub fn allows_empty_crowd(self) -> bool {
        matches!(self, Scenario::Random)
    }

    /// Draws the layout of `active` pedestrians from `rng`.
    pub fn layout(self, active: usize, rng: &mut impl ScenarioRng) -> Layout {
        match self {
            Scenario::Random => random_layout(active, rng),
            Scenario::Circle => circle_layout(active, rng),
            Scenario::Corridor => corridor_layout(active, rng),
            Scenario::Intersection => intersection_layout(active, rng),
        }
    }
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Scenario {
    type Err = String;
    /// Unlike the reference, which silently falls back to corridor, an unknown name is an error.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Scenario::ALL
            .into_iter()
            .find(|sc| sc.name() == s)
            .ok_or_else(|| {
                format!("unknown scenario '{s}'; use one of random, circle, corridor, intersection")
            })
    }
}

/// Start positions and goals of the robot and the active pedestrians (f32, as stored by the
/// reference), pedestrians in slot order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Layout {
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
    fn unknown_scenario_is_an_error_not_corridor() {
        let err = "crossing".parse::<Scenario>().unwrap_err();
        assert!(err.contains("unknown scenario 'crossing'"), "{err}");
        assert_eq!("circle".parse::<Scenario>(), Ok(Scenario::Circle));
    }

    #[test]
    fn linspace_matches_numpy() {
        assert_eq!(
            linspace(-0.8, 0.8, 5),
            vec![-0.8, -0.4, 0.0, 0.40000000000000013, 0.8]
        );
        assert_eq!(linspace(-0.5, 0.5, 1), vec![-0.5]);
    }
}
