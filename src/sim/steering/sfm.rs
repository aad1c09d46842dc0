//! The reference social force model (SPEC §3, `_sfm_core_numba`), used by every pedestrian and
//! by the SFM robot baseline.

use crate::sim::components::{
    Active, AgentIndex, Goal, NativeAction, Pedestrian, Position, Velocity,
};
use bevy_ecs::prelude::*;
use glam::DVec2;

/// SFM constants (SPEC §3; the defaults are the reference values).
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct SfmParams {
    /// v0, desired speed (`npc_speed`), m/s.
    pub desired_speed: f64,
    /// τ, relaxation time, s.
    pub tau: f64,
    /// A, agent repulsion amplitude (`sfm_k_rep`).
    pub repulsion: f64,
    /// B, agent repulsion length (`sfm_r_0`), m.
    pub repulsion_range: f64,
    /// W, soft wall position (`world_size`), m.
    pub wall: f64,
    /// m, distance from the wall at which its force starts, m.
    pub wall_margin: f64,
    /// A_w, wall amplitude (`sfm_k_obs`).
    pub wall_repulsion: f64,
    /// Wall length scale, m.
    pub wall_range: f64,
    /// Maximum force norm.
    pub force_clip: f64,
}

impl Default for SfmParams {
    fn default() -> Self {
        Self {
            desired_speed: 0.5,
            tau: 0.5,
            repulsion: 3.0,
            repulsion_range: 0.4,
            wall: 1.5,
            wall_margin: 0.3,
            wall_repulsion: 2.0,
            wall_range: 0.4,
            force_clip: 2.0,
        }
    }
}

/// One agent as the SFM sees it, in f64 (the reference copies the f32 state to f64).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SfmAgent {
    /// Position p, m.
    pub pos: DVec2,
    /// Velocity v, m/s.
    pub vel: DVec2,
    /// Goal g, m.
    pub goal: DVec2,
}

/// Social force on agent `i` from its goal, every other agent and the soft walls (SPEC §3):
/// ```text
/// e_i = (g_i − p_i)/|g_i − p_i|                          (or g_i − p_i when |g_i − p_i| ≤ 1e-6)
/// F_i = (v0·e_i − v_i)/τ + Σ_{j≠i, r_ij ≥ 1e-6} A·exp(−r_ij/B)·(p_i − p_j)/r_ij + F_wall
/// F_wall,x = −A_w·exp(−max(W − x, 1e-6)/B) if x > W − m;  +A_w·exp(−max(x + W, 1e-6)/B) if x < −W + m
/// |F_i| ≤ 2   (clipped by norm)
/// ```
/// `agents` holds every world agent in MPE order (robot, active and inactive pedestrians).
pub fn social_force(i: usize, agents: &[SfmAgent], params: &SfmParams) -> DVec2 {
    let me = agents[i];
    let to_goal = me.goal - me.pos;
    let dist = (to_goal.x * to_goal.x + to_goal.y * to_goal.y).sqrt();
    let dir = if dist > 1e-6 { to_goal / dist } else { to_goal };
    let mut f = (params.desired_speed * dir - me.vel) / params.tau;
    // NOTE: exp(−r/B) < 1e-26 beyond this range: too small to change an f64 sum of O(0.1) terms,
    // so parked slots (≥ 200 m away) are skipped exactly.
    let cutoff = 60.0 * params.repulsion_range;
    for (j, other) in agents.iter().enumerate() {
        if j == i {
            continue;
        }
        let r_vec = me.pos - other.pos;
        if r_vec.x.abs() > cutoff || r_vec.y.abs() > cutoff {
            continue;
        }
        let r = (r_vec.x * r_vec.x + r_vec.y * r_vec.y).sqrt();
        if r >= 1e-6 {
            let mag = params.repulsion * (-r / params.repulsion_range).exp();
            f += mag * r_vec / r;
        }
    }
    f.x += wall_force(me.pos.x, params);
    f.y += wall_force(me.pos.y, params);
    let norm = (f.x * f.x + f.y * f.y).sqrt();
    if norm > params.force_clip {
        f = params.force_clip * f / norm;
    }
    f
}

/// Soft-wall force along one axis at coordinate `x` (SPEC §3): active within `m` of `±W`.
fn wall_force(x: f64, p: &SfmParams) -> f64 {
    let mut f = 0.0;
    if x > p.wall - p.wall_margin {
        f -= p.wall_repulsion * (-(p.wall - x).max(1e-6) / p.wall_range).exp();
    }
    if x < -p.wall + p.wall_margin {
        f += p.wall_repulsion * (-(x + p.wall).max(1e-6) / p.wall_range).exp();
    }
    f
}

/// MPE native action of a force (SPEC §3), as the f32 array the reference returns:
/// ```text
/// n = [0, min(−Fx, 1)·[Fx < 0], min(Fx, 1)·[Fx ≥ 0], min(−Fy, 1)·[Fy < 0], min(Fy, 1)·[Fy ≥ 0]]
/// ```
pub fn force_to_native_action(f: DVec2) -> [f32; 5] {
    let split = |c: f64| -> (f32, f32) {
        if c < 0.0 {
            ((-c).min(1.0) as f32, 0.0)
        } else {
            (0.0, c.min(1.0) as f32)
        }
    };
    let (left, right) = split(f.x);
    let (down, up) = split(f.y);
    [0.0, left, right, down, up]
}

/// Sets every active pedestrian's native action from the social force on the pre-step state;
/// inactive pedestrians get the zero action (SPEC §3). The robot and parked slots take part in
/// the sums, as in the reference.
pub fn steer_pedestrians_sfm(
    params: Res<SfmParams>,
    agents: Query<(&AgentIndex, &Position, &Velocity, &Goal)>,
    goals: Query<&Position>,
    mut peds: Query<(&AgentIndex, &mut NativeAction, Has<Active>), With<Pedestrian>>,
    mut scratch: Local<Vec<SfmAgent>>,
) {
    scratch.clear();
    scratch.resize(agents.iter().len(), SfmAgent::default());
    for (idx, pos, vel, goal) in &agents {
        let goal = goals.get(goal.0).map(|g| g.0).unwrap_or(pos.0);
        scratch[idx.0] = SfmAgent {
            pos: finite_or_zero(pos.0).as_dvec2(),
            vel: finite_or_zero(vel.0).as_dvec2(),
            goal: goal.as_dvec2(),
        };
    }
    for (idx, mut action, active) in &mut peds {
        action.0 = if active {
            force_to_native_action(social_force(idx.0, &scratch, &params))
        } else {
            [0.0; 5]
        };
    }
}

/// REFERENCE: NaNs become 0 before the SFM (SPEC §3).
fn finite_or_zero(v: glam::Vec2) -> glam::Vec2 {
    if v.is_nan() { glam::Vec2::ZERO } else { v }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lone(pos: DVec2, vel: DVec2, goal: DVec2) -> Vec<SfmAgent> {
        vec![SfmAgent { pos, vel, goal }]
    }

    #[test]
    fn free_agent_accelerates_toward_goal() {
        let a = lone(DVec2::ZERO, DVec2::ZERO, DVec2::new(1.0, 0.0));
        let f = social_force(0, &a, &SfmParams::default());
        // (0.5·1 − 0)/0.5 = 1
        assert!((f - DVec2::new(1.0, 0.0)).length() < 1e-12);
        assert_eq!(force_to_native_action(f), [0.0, 0.0, 1.0, 0.0, 0.0]);
    }

    #[test]
    fn repulsion_follows_the_exponential() {
        let mut a = lone(DVec2::ZERO, DVec2::new(0.5, 0.0), DVec2::new(1.0, 0.0));
        a.push(SfmAgent {
            pos: DVec2::new(0.4, 0.0),
            ..Default::default()
        });
        let f = social_force(0, &a, &SfmParams::default());
        // goal term 0, repulsion 3·exp(−1) along −x
        assert!((f.x + 3.0 * (-1.0f64).exp()).abs() < 1e-12 && f.y == 0.0);
    }

    #[test]
    fn force_is_clipped_to_norm_two() {
        let a = lone(DVec2::ZERO, DVec2::new(-5.0, 0.0), DVec2::new(1.0, 0.0));
        let f = social_force(0, &a, &SfmParams::default());
        assert!((f.length() - 2.0).abs() < 1e-12);
    }

    #[test]
    fn wall_pushes_back_inside_its_margin_only() {
        let p = SfmParams::default();
        assert_eq!(wall_force(1.1, &p), 0.0);
        assert!((wall_force(1.4, &p) + 2.0 * (-0.1f64 / 0.4).exp()).abs() < 1e-12);
        assert!(wall_force(-1.4, &p) > 0.0);
    }
}
