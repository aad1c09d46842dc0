//! The named built-in scenarios and the draw each makes.

use super::circle::circle_placement;
use super::corridor::corridor_placement;
use super::intersection::intersection_placement;
use super::placement::Placement;
use super::random::random_placement;
use crate::sim::rng::ScenarioRng;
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
    pub fn placement(self, active: usize, rng: &mut impl ScenarioRng) -> Placement {
        match self {
            Scenario::Random => random_placement(active, rng),
            Scenario::Circle => circle_placement(active, rng),
            Scenario::Corridor => corridor_placement(active, rng),
            Scenario::Intersection => intersection_placement(active, rng),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_scenario_is_an_error_not_corridor() {
        let err = "crossing".parse::<Scenario>().unwrap_err();
        assert!(err.contains("unknown scenario 'crossing'"), "{err}");
        assert_eq!("circle".parse::<Scenario>(), Ok(Scenario::Circle));
    }
}
