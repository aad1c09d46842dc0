//! The built-in scenarios (random, circle, corridor, intersection): where the robot, the
//! pedestrians and their goals start (docs/reference-mode.md §4).
//!
//! Each scenario is a pure function of a [`ScenarioRng`](crate::sim::rng::ScenarioRng) stream returning a [`Placement`]; the
//! draw order is the reference's (docs/reference-mode.md Appendix B), so the `reference` RNG replays the
//! authors' episodes layout for layout.

mod circle;
mod corridor;
mod intersection;
pub mod placement;
mod random;
pub mod scenario;

pub use circle::circle_placement;
pub use corridor::corridor_placement;
pub use intersection::intersection_placement;
pub use placement::{Placement, linspace, parking_spot};
pub use random::random_placement;
pub use scenario::{MAX_PEDESTRIANS, Scenario};
