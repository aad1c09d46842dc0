//! The `random` scenario (docs/reference-mode.md §4.1, `init_random_scenario`).

use super::placement::{Placement, uniform_point};
use crate::sim::math::norm_f32;
use crate::sim::rng::ScenarioRng;
use glam::Vec2;

/// Half-width of the spawn and goal box, m.
pub const SPAWN_RANGE: f64 = 1.1;
/// Minimum spawn separation, m (strict `>`; equals the contact distance).
pub const MIN_SEPARATION: f32 = 0.3;
/// Minimum start–goal distance, m (strict `>`).
pub const MIN_GOAL_DIST: f32 = 0.8;
/// Rejection-sampling attempts per spawn and per goal.
pub const MAX_ATTEMPTS: usize = 100;

/// Robot then pedestrians 1..N: rejection-sampled spawns `p ~ U(−1.1, 1.1)²` more than 0.3 from
/// every placed agent (fallback: last placed + U(−0.2, 0.2)², may overlap), then goals in the same
/// order more than 0.8 from their start (fallback: −p).
pub fn random_placement(active: usize, rng: &mut impl ScenarioRng) -> Placement {
    let n_agents = active + 1;
    let mut starts: Vec<Vec2> = Vec::with_capacity(n_agents);
    for _ in 0..n_agents {
        let mut placed = None;
        for _ in 0..MAX_ATTEMPTS {
            let cand = uniform_point(rng, -SPAWN_RANGE, SPAWN_RANGE);
            if starts.iter().all(|q| norm_f32(cand - *q) > MIN_SEPARATION) {
                placed = Some(cand);
                break;
            }
        }
        let p = placed.unwrap_or_else(|| {
            // REFERENCE: the fallback is computed in f64 from the f32 last spawn (docs/reference-mode.md §4.1).
            let last = starts.last().copied().unwrap_or(Vec2::ZERO).as_dvec2();
            let dx = rng.uniform(-0.2, 0.2);
            let dy = rng.uniform(-0.2, 0.2);
            Vec2::new((last.x + dx) as f32, (last.y + dy) as f32)
        });
        starts.push(p);
    }
    let goals: Vec<Vec2> = starts
        .iter()
        .map(|&p| {
            for _ in 0..MAX_ATTEMPTS {
                let g = uniform_point(rng, -SPAWN_RANGE, SPAWN_RANGE);
                if norm_f32(g - p) > MIN_GOAL_DIST {
                    return g;
                }
            }
            -p
        })
        .collect();
    Placement {
        robot_pos: starts[0],
        robot_goal: goals[0],
        ped_pos: starts[1..].to_vec(),
        ped_goal: goals[1..].to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::rng::FastRng;

    #[test]
    fn spawns_are_separated_and_goals_far() {
        let mut rng = FastRng::new(7);
        let l = random_placement(11, &mut rng);
        let all: Vec<Vec2> = std::iter::once(l.robot_pos)
            .chain(l.ped_pos.iter().copied())
            .collect();
        for (i, a) in all.iter().enumerate() {
            assert!(a.abs().max_element() <= 1.1);
            for b in &all[..i] {
                assert!(norm_f32(*a - *b) > MIN_SEPARATION);
            }
        }
        assert!(norm_f32(l.robot_goal - l.robot_pos) > MIN_GOAL_DIST);
    }
}
