//! A sampling-based model-predictive robot (`--policy mpc`), what a roboticist would pick
//! instead of a learned policy: every step it scores a fixed set of constant-velocity plans
//! over a short horizon against the pedestrians predicted at constant velocity, and tracks the
//! best plan's velocity for one step (docs/evaluation.md, "The MPC robot").
//!
//! Plan `v` (from [`candidates`]) at robot position `p`, pedestrian `j` at `q_j` moving `u_j`:
//! ```text
//! p_k = p + k·dt·v,   q_jk = q_j + k·dt·u_j,   k = 1 … H
//! J(v) = w_goal·min_k (|p_k − g| + c_time·k·dt)                    (progress: reach it, soon)
//!      + w_clear·Σ_k γ^k Σ_j max(0, d_comfort − |p_k − q_jk|)²     (clearance)
//!      + w_contact·Σ_k γ^k Σ_j [|p_k − q_jk| < d_contact]           (contact)
//!      + w_obstacle·Σ_k γ^k Σ_o max(0, r_robot + margin − dist_o(p_k))²
//!      + w_smooth·|v − v_prev|²                                     (smoothness)
//! ```
//! Deterministic: the candidates are a fixed grid, ties go to the first, so a seed gives one
//! trajectory. The robot's speed cap is the plan's; the chosen velocity is reached by the
//! ORCA robot's velocity-to-force law on the holonomic base and tracked on a non-holonomic one
//! ([`super::base_tracking`]).

use super::base_tracking::tracking_action;
use super::policy::Policy;
use crate::env::CrowdEnv;
use crate::obs::Observation;
use crate::sim::steering::velocity_to_native_action;
use glam::Vec2;

/// The MPC robot's settings; the defaults are documented in docs/evaluation.md.
#[derive(Clone, Debug, PartialEq)]
pub struct MpcParams {
    /// Plan length, steps of the world's dt (20 × 0.1 s = 2 s).
    pub horizon: usize,
    /// Step of a plan, s (the world's).
    pub dt: f32,
    /// Largest plan speed, scene units/s (the ORCA robot's cap).
    pub max_speed: f32,
    /// Plan speeds, as fractions of `max_speed`.
    pub speeds: Vec<f32>,
    /// Plan headings: this many directions spread evenly around the circle, the first toward
    /// the goal.
    pub headings: usize,
    /// Weight of the plan's best goal distance (its closest approach, see `time_cost`).
    pub w_goal: f32,
    /// Cost of each second before the closest approach, scene units/s: a plan that reaches
    /// the goal sooner wins, and one that would overshoot it is not punished for the overshoot.
    pub time_cost: f32,
    /// Weight of the squared intrusion into `d_comfort`.
    pub w_clear: f32,
    /// Weight of each predicted contact step.
    pub w_contact: f32,
    /// Weight of the squared intrusion into an obstacle's margin.
    pub w_obstacle: f32,
    /// Weight of the squared change of velocity from the last plan.
    pub w_smooth: f32,
    /// Discount of later plan steps (predictions grow less reliable).
    pub discount: f32,
    /// Centre distance below which clearance costs, scene units.
    pub d_comfort: f32,
    /// Centre distance of a contact (the env's 0.3), scene units.
    pub d_contact: f32,
    /// The robot's radius, scene units (obstacle clearance).
    pub robot_radius: f32,
    /// Extra clearance kept from obstacles, scene units.
    pub obstacle_margin: f32,
    /// Velocity → native force gain of the executed step (the ORCA robot's 2.0).
    pub force_gain: f64,
}

impl Default for MpcParams {
    fn default() -> Self {
        Self {
            horizon: 20,
            dt: 0.1,
            max_speed: 1.0,
            speeds: vec![0.0, 0.25, 0.5, 0.75, 1.0],
            headings: 16,
            w_goal: 1.0,
            time_cost: 0.05,
            w_clear: 20.0,
            w_contact: 5.0,
            w_obstacle: 50.0,
            w_smooth: 0.05,
            discount: 0.95,
            d_comfort: 0.6,
            d_contact: 0.3,
            robot_radius: 0.15,
            obstacle_margin: 0.05,
            force_gain: 2.0,
        }
    }
}

/// The plans: every speed × heading (one zero-speed plan), the first heading toward `to_goal`.
pub fn candidates(p: &MpcParams, to_goal: Vec2) -> Vec<Vec2> {
    let base = if to_goal.length_squared() > 1e-12 {
        to_goal.y.atan2(to_goal.x)
    } else {
        0.0
    };
    let mut out = vec![Vec2::ZERO];
    for &s in p.speeds.iter().filter(|&&s| s > 0.0) {
        for h in 0..p.headings {
            let a = base + std::f32::consts::TAU * h as f32 / p.headings as f32;
            out.push(Vec2::new(a.cos(), a.sin()) * s * p.max_speed);
        }
    }
    out
}

/// What a plan is scored against: the robot, its goal, the pedestrians (position, velocity)
/// and a distance to the nearest obstacle surface.
pub struct Scene<'a> {
    /// Robot position.
    pub robot: Vec2,
    /// Goal.
    pub goal: Vec2,
    /// Active pedestrians: (position, velocity).
    pub peds: &'a [(Vec2, Vec2)],
    /// Signed distance from a point to the nearest obstacle surface (`None`: no obstacles).
    pub obstacle_distance: Option<&'a dyn Fn(Vec2) -> f32>,
}

/// `J(v)` of the module docs.
pub fn plan_cost(p: &MpcParams, scene: &Scene<'_>, v: Vec2, v_prev: Vec2) -> f32 {
    let mut cost = p.w_smooth * (v - v_prev).length_squared();
    let mut weight = 1.0;
    let mut progress = scene.robot.distance(scene.goal);
    for k in 1..=p.horizon {
        weight *= p.discount;
        let t = k as f32 * p.dt;
        let pos = scene.robot + v * t;
        progress = progress.min(pos.distance(scene.goal) + p.time_cost * t);
        for &(q, u) in scene.peds {
            let d = pos.distance(q + u * t);
            if d < p.d_comfort {
                cost += weight * p.w_clear * (p.d_comfort - d).powi(2);
            }
            if d < p.d_contact {
                cost += weight * p.w_contact;
            }
        }
        if let Some(dist) = scene.obstacle_distance {
            let gap = p.robot_radius + p.obstacle_margin - dist(pos);
            if gap > 0.0 {
                cost += weight * p.w_obstacle * gap * gap;
            }
        }
    }
    cost + p.w_goal * progress
}

/// The plan of least cost (the first of equal ones).
pub fn best_plan(p: &MpcParams, scene: &Scene<'_>, v_prev: Vec2) -> Vec2 {
    let mut best = (f32::INFINITY, Vec2::ZERO);
    for v in candidates(p, scene.goal - scene.robot) {
        let c = plan_cost(p, scene, v, v_prev);
        if c < best.0 {
            best = (c, v);
        }
    }
    best.1
}

/// The MPC robot as a policy.
#[derive(Clone, Debug, Default)]
pub struct MpcPolicy {
    /// Settings.
    pub params: MpcParams,
    /// The last plan's velocity.
    last: Option<Vec2>,
}

impl Policy for MpcPolicy {
    fn reset(&mut self) {
        self.last = None;
    }

    fn act(&mut self, env: &CrowdEnv, _obs: &Observation) -> [f32; 5] {
        let s = env.snapshot();
        let peds: Vec<(Vec2, Vec2)> = (0..s.ped_pos.len())
            .filter(|&j| s.ped_active[j])
            .map(|j| (s.ped_pos[j], s.ped_vel[j]))
            .collect();
        let obstacles = env.obstacles();
        let nearest = |x: Vec2| {
            obstacles
                .iter()
                .map(|o| o.project(x).distance)
                .fold(f32::INFINITY, f32::min)
        };
        let scene = Scene {
            robot: s.robot_pos,
            goal: s.goal,
            peds: &peds,
            obstacle_distance: (!obstacles.is_empty()).then_some(&nearest as &dyn Fn(Vec2) -> f32),
        };
        let v = best_plan(&self.params, &scene, self.last.unwrap_or(s.robot_vel));
        self.last = Some(v);
        if let Some(a) = tracking_action(env, v.as_dvec2()) {
            return a;
        }
        velocity_to_native_action(v, s.robot_vel, self.params.force_gain)
            .map(|x| (2.0 * x - 1.0) as f32)
    }

    fn chosen_velocity(&self) -> Option<Vec2> {
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Steps a plan-following robot (it moves at the chosen velocity) for `steps`, the
    /// pedestrians at constant velocity; the closest approach and the robot's path.
    fn follow(peds: &[(Vec2, Vec2)], goal: Vec2, steps: usize) -> (f32, Vec<Vec2>) {
        let p = MpcParams::default();
        let (mut robot, mut v) = (Vec2::new(-1.5, 0.0), Vec2::ZERO);
        let mut closest = f32::INFINITY;
        let mut path = Vec::new();
        for k in 0..steps {
            let t = k as f32 * p.dt;
            let now: Vec<(Vec2, Vec2)> = peds.iter().map(|&(q, u)| (q + u * t, u)).collect();
            let scene = Scene {
                robot,
                goal,
                peds: &now,
                obstacle_distance: None,
            };
            v = best_plan(&p, &scene, v);
            robot += v * p.dt;
            path.push(robot);
            for &(q, _) in &now {
                closest = closest.min(robot.distance(q));
            }
        }
        (closest, path)
    }

    #[test]
    fn a_standing_pedestrian_on_the_line_is_passed_with_clearance() {
        let goal = Vec2::new(1.5, 0.0);
        let (closest, path) = follow(&[(Vec2::ZERO, Vec2::ZERO)], goal, 60);
        assert!(closest > 0.3, "it touched: {closest}");
        assert!(closest > 0.45, "it passed too close: {closest}");
        assert!(
            path.last().unwrap().distance(goal) < 0.2,
            "{:?}",
            path.last()
        );
    }

    #[test]
    fn a_crossing_walker_is_avoided() {
        // a walker crossing the robot's line at its midpoint, timed to meet it there
        let walker = (Vec2::new(0.0, -1.5), Vec2::new(0.0, 1.0));
        let goal = Vec2::new(1.5, 0.0);
        let (closest, path) = follow(&[walker], goal, 60);
        assert!(closest > 0.3, "it collided: {closest}");
        assert!(
            path.last().unwrap().distance(goal) < 0.2,
            "{:?}",
            path.last()
        );
        // without the walker it drives straight
        let (_, straight) = follow(&[], goal, 60);
        assert!(straight.iter().all(|q| q.y.abs() < 1e-6), "{straight:?}");
    }

    #[test]
    fn the_same_scene_gives_the_same_plan() {
        let peds = [(Vec2::new(0.3, 0.1), Vec2::new(-0.2, 0.0))];
        let (a, pa) = follow(&peds, Vec2::new(1.5, 0.3), 40);
        let (b, pb) = follow(&peds, Vec2::new(1.5, 0.3), 40);
        assert_eq!(a.to_bits(), b.to_bits());
        assert_eq!(pa, pb);
    }
}
