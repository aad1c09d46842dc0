//! The field's social-navigation metrics per episode (docs/evaluation.md, "Social-navigation
//! metrics"): efficiency (SPL, path length ratio, goal-traversal ratio), safety (surface distance,
//! time-to-collision, proxemic intrusions, collisions split by who moved into whom) and comfort
//! (speed, acceleration and jerk of the robot's trajectory, path irregularity, heading change).
//!
//! Each metric is a small function with its equation; [`SocialRecorder`] feeds them from the
//! post-step [`CrowdSnapshot`] of every step.

use crate::sim::resources::{CrowdSnapshot, WorldParams};
use glam::{DVec2, Vec2};
use std::f64::consts::PI;

/// Hall's intimate-space radius for people, m (HuNavSim's zones).
pub const INTIMATE_SPACE_HUMAN: f64 = 0.45;
/// Hall's personal-space radius for people, m.
pub const PERSONAL_SPACE_HUMAN: f64 = 1.2;
/// Hall's social-space radius for people, m.
pub const SOCIAL_SPACE_HUMAN: f64 = 3.6;
/// Body radius of a person the zones are measured for, m: the scale's reference
/// (`src/sim/recorded_crowds/replay.rs` scales recorded humans of radius ≈ 0.3 m the same way).
pub const HUMAN_RADIUS: f64 = 0.3;
/// Shortest robot displacement per step that defines a heading, m (a frozen robot has none).
pub const MIN_HEADING_STEP: f64 = 1e-4;

/// Everything social-navigation measured over one episode (`None`: undefined, an empty CSV cell).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SocialMetrics {
    /// Success weighted by path length, S·ℓ/max(p, ℓ).
    pub spl: f64,
    /// Path length over the straight start–goal distance, p/ℓ (`None` when ℓ = 0).
    pub path_length_ratio: Option<f64>,
    /// 1 − d_T/d_0, the share of the start–goal distance closed by the end (`None` when d_0 = 0).
    pub goal_traversal_ratio: Option<f64>,
    /// min_t min_j (‖p_r − p_j‖ − r_r − r_j), m (+inf without pedestrians).
    pub min_surface_dist: f64,
    /// Minimum over steps and pedestrians of the positive time-to-collision, s (`None`: never
    /// on a collision course).
    pub min_ttc: Option<f64>,
    /// Share of steps whose closest pedestrian is in the scaled intimate zone.
    pub intimate_share: f64,
    /// Share of steps whose closest pedestrian is in the scaled personal zone (intimate excluded).
    pub personal_share: f64,
    /// Share of steps whose closest pedestrian is in the scaled social zone (inner zones excluded).
    pub social_share: f64,
    /// Contact-steps × pedestrians where the robot moved into the pedestrian.
    pub robot_on_ped_collisions: usize,
    /// Contact-steps × pedestrians where the pedestrian moved into the robot.
    pub ped_on_robot_collisions: usize,
    /// Robot speed over steps, m/s.
    pub speed: Stats,
    /// Robot acceleration magnitude, m/s².
    pub acceleration: Stats,
    /// Robot jerk magnitude, m/s³.
    pub jerk: Stats,
    /// Unnecessary turning per metre of path, rad/m (`None` for a zero-length path).
    pub path_irregularity: Option<f64>,
    /// Σ |Δθ| of the robot's heading of motion, rad.
    pub heading_change: f64,
    /// The robot's impact on the crowd against a run without it (`--counterfactual` only;
    /// `None` otherwise and for a crowd that does not react).
    pub impact: Option<ImpactMetrics>,
}

/// The robot's impact on the crowd in one episode (measured by `super::counterfactual`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImpactMetrics {
    /// Mean over the pedestrians of the extra path length they walked, m.
    pub extra_path: f64,
    /// Mean over the pedestrians of the extra time they took to reach their goal, s.
    pub delay: f64,
    /// HuNavSim's social work of the robot, integrated over the episode, N·s.
    pub social_work: f64,
}

/// Mean and maximum of a series (`None` for an empty one).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Stats {
    sum: f64,
    max: f64,
    count: usize,
}

impl Stats {
    /// Adds a sample.
    pub fn push(&mut self, x: f64) {
        self.max = if self.count == 0 { x } else { self.max.max(x) };
        self.sum += x;
        self.count += 1;
    }
    /// (1/n) Σ x.
    pub fn mean(&self) -> Option<f64> {
        (self.count > 0).then(|| self.sum / self.count as f64)
    }
    /// max x.
    pub fn max(&self) -> Option<f64> {
        (self.count > 0).then_some(self.max)
    }
}

/// SPL (Anderson et al. 2018, "On evaluation of embodied navigation agents"):
/// `S · ℓ / max(p, ℓ)` with `S` = 1 for a reached goal, `ℓ` the shortest (straight-line) path
/// and `p` the path taken. 0 for a failure; 1 for a straight success; 0 when both lengths are 0.
pub fn spl(success: bool, shortest: f64, path: f64) -> f64 {
    let denom = path.max(shortest);
    if !success || denom <= 0.0 {
        0.0
    } else {
        shortest / denom
    }
}

/// Path length ratio (SocNavBench's code, `metrics/cost_functions.py`): `p / ℓ` (≥ 1 for a path
/// ending at the goal; `None` when ℓ = 0).
pub fn path_length_ratio(path: f64, shortest: f64) -> Option<f64> {
    (shortest > 0.0).then(|| path / shortest)
}

/// Goal-traversal ratio: `1 − d_T / d_0`, with `d_0` and `d_T` the robot centre's distance to
/// the goal at the start and after the last step (1 at the goal, 0 where it started, negative
/// when it ends farther away; `None` when d_0 = 0).
pub fn goal_traversal_ratio(d0: f64, d_end: f64) -> Option<f64> {
    (d0 > 0.0).then(|| 1.0 - d_end / d0)
}

/// Time-to-collision of two discs under constant velocities: the smallest `t > 0` with
/// `‖Δp + Δv·t‖ = R` (Δp = p_j − p_r, Δv = v_j − v_r, R = r_r + r_j), i.e. the smaller root of
/// `‖Δv‖² t² + 2 (Δp·Δv) t + ‖Δp‖² − R² = 0`. `None` when already overlapping (a contact, counted
/// by the collision metrics), when the discs never touch, or when they are not closing.
pub fn time_to_collision(dp: DVec2, dv: DVec2, radius_sum: f64) -> Option<f64> {
    let a = dv.length_squared();
    let b = dp.dot(dv);
    let c = dp.length_squared() - radius_sum * radius_sum;
    if c <= 0.0 || a == 0.0 || b >= 0.0 {
        return None;
    }
    let disc = b * b - a * c;
    if disc < 0.0 {
        return None;
    }
    let t = (-b - disc.sqrt()) / a;
    (t > 0.0).then_some(t)
}

/// The proxemic zones' scale in a world whose bodies have radius `agent_radius`:
/// `s = agent_radius / 0.3` (the paper's world is half-scale: radius 0.15, s = 0.5).
pub fn zone_scale(agent_radius: f64) -> f64 {
    agent_radius / HUMAN_RADIUS
}

/// Proxemic zone of the closest pedestrian (HuNavSim's code: banded on the surface distance
/// `d`, clamped at 0): 0 intimate `d < 0.45 s`, 1 personal `0.45 s ≤ d < 1.2 s`, 2 social
/// `1.2 s ≤ d < 3.6 s`, `None` beyond.
pub fn proxemic_zone(surface_dist: f64, scale: f64) -> Option<usize> {
    let d = surface_dist.max(0.0);
    [
        INTIMATE_SPACE_HUMAN,
        PERSONAL_SPACE_HUMAN,
        SOCIAL_SPACE_HUMAN,
    ]
    .iter()
    .position(|&r| d < r * scale)
}

/// Who moved into a contact.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ContactKind {
    /// The robot's velocity points into the contact faster than the pedestrian's.
    RobotOnPedestrian,
    /// The pedestrian's velocity points into the contact faster than the robot's.
    PedestrianOnRobot,
    /// Neither velocity points into the contact.
    Neither,
}

/// Splits a contact by the approach speeds along `n` = (p_j − p_r)/‖p_j − p_r‖:
/// `u_r = v_r·n` (robot towards the pedestrian), `u_j = −v_j·n` (pedestrian towards the robot).
/// Robot-on-pedestrian when `u_r > 0` and `u_r ≥ u_j`; pedestrian-on-robot when `u_j > 0` and
/// `u_j > u_r`; neither otherwise (coincident centres: neither).
pub fn classify_contact(dp: DVec2, robot_vel: DVec2, ped_vel: DVec2) -> ContactKind {
    let Some(n) = dp.try_normalize() else {
        return ContactKind::Neither;
    };
    let u_r = robot_vel.dot(n);
    let u_j = -ped_vel.dot(n);
    if u_r > 0.0 && u_r >= u_j {
        ContactKind::RobotOnPedestrian
    } else if u_j > 0.0 && u_j > u_r {
        ContactKind::PedestrianOnRobot
    } else {
        ContactKind::Neither
    }
}

/// `θ` wrapped into (−π, π].
pub fn wrap_angle(theta: f64) -> f64 {
    let t = theta.rem_euclid(2.0 * PI);
    if t > PI { t - 2.0 * PI } else { t }
}

/// Path irregularity (Guzzi et al. 2013, as SocNavBench's paper defines it): the unnecessary
/// turning per metre, `(Σ_t |Δθ_t| − θ_min) / p` rad/m, with the robot's heading of motion θ
/// starting at the start→goal direction, so `turning` includes the first turn away from it, and
/// `θ_min` = 0 (the straight path turns not at all). `None` for p = 0.
pub fn path_irregularity(turning: f64, path: f64) -> Option<f64> {
    (path > 0.0).then(|| turning / path)
}

/// Accumulates [`SocialMetrics`] from the post-step snapshots of one episode.
#[derive(Clone, Debug)]
pub struct SocialRecorder {
    dt: f64,
    radius: f64,
    scale: f64,
    start: DVec2,
    goal: DVec2,
    last_robot: DVec2,
    last_peds: Vec<Vec2>,
    last_vel: Option<DVec2>,
    last_acc: Option<DVec2>,
    last_heading: Option<f64>,
    first_turn: f64,
    heading_change: f64,
    steps: usize,
    zone_steps: [usize; 3],
    min_surface_dist: f64,
    min_ttc: Option<f64>,
    robot_on_ped: usize,
    ped_on_robot: usize,
    speed: Stats,
    acceleration: Stats,
    jerk: Stats,
}

impl SocialRecorder {
    /// Starts from the initial snapshot (step 0) in a world with `params`' dt and radius.
    pub fn new(initial: &CrowdSnapshot, params: &WorldParams) -> Self {
        let radius = f64::from(params.agent_radius);
        Self {
            dt: params.dt,
            radius,
            scale: zone_scale(radius),
            start: initial.robot_pos.as_dvec2(),
            goal: initial.goal.as_dvec2(),
            last_robot: initial.robot_pos.as_dvec2(),
            last_peds: initial.ped_pos.clone(),
            last_vel: None,
            last_acc: None,
            last_heading: None,
            first_turn: 0.0,
            heading_change: 0.0,
            steps: 0,
            zone_steps: [0; 3],
            min_surface_dist: f64::INFINITY,
            min_ttc: None,
            robot_on_ped: 0,
            ped_on_robot: 0,
            speed: Stats::default(),
            acceleration: Stats::default(),
            jerk: Stats::default(),
        }
    }

    /// Adds one step from its post-step snapshot.
    pub fn record(&mut self, s: &CrowdSnapshot) {
        let dt = self.dt;
        let robot = s.robot_pos.as_dvec2();
        let disp = robot - self.last_robot;
        // Velocities that moved the bodies this step (explicit Euler: p ← p + v·dt first).
        let vel = disp / dt;
        self.speed.push(vel.length());
        if let Some(v0) = self.last_vel {
            let acc = (vel - v0) / dt;
            self.acceleration.push(acc.length());
            if let Some(a0) = self.last_acc {
                self.jerk.push(((acc - a0) / dt).length());
            }
            self.last_acc = Some(acc);
        }
        self.last_vel = Some(vel);
        if disp.length() >= MIN_HEADING_STEP {
            let theta = disp.y.atan2(disp.x);
            match self.last_heading {
                Some(prev) => self.heading_change += wrap_angle(theta - prev).abs(),
                None => {
                    let g = self.goal - self.start;
                    if g != DVec2::ZERO {
                        self.first_turn = wrap_angle(theta - g.y.atan2(g.x)).abs();
                    }
                }
            }
            self.last_heading = Some(theta);
        }

        let robot_vel_next = s.robot_vel.as_dvec2();
        let contact = 2.0 * self.radius;
        let mut closest = f64::INFINITY;
        for (j, (&p, &active)) in s.ped_pos.iter().zip(&s.ped_active).enumerate() {
            if !active {
                continue;
            }
            let dp = p.as_dvec2() - robot;
            let centre = dp.length();
            closest = closest.min(centre - contact);
            let ped_vel_next = s.ped_vel.get(j).copied().unwrap_or_default().as_dvec2();
            if let Some(t) = time_to_collision(dp, ped_vel_next - robot_vel_next, contact) {
                self.min_ttc = Some(self.min_ttc.map_or(t, |m: f64| m.min(t)));
            }
            if centre < contact {
                let ped_vel = self
                    .last_peds
                    .get(j)
                    .map_or(ped_vel_next, |&q| (p - q).as_dvec2() / dt);
                match classify_contact(dp, vel, ped_vel) {
                    ContactKind::RobotOnPedestrian => self.robot_on_ped += 1,
                    ContactKind::PedestrianOnRobot => self.ped_on_robot += 1,
                    ContactKind::Neither => {}
                }
            }
        }
        self.min_surface_dist = self.min_surface_dist.min(closest);
        if let Some(z) = proxemic_zone(closest, self.scale) {
            self.zone_steps[z] += 1;
        }
        self.steps += 1;
        self.last_robot = robot;
        self.last_peds.clone_from(&s.ped_pos);
    }

    /// The episode's metrics, given whether the goal was reached and the lengths the episode
    /// record measured (path `p`, straight line `ℓ`), so SPL agrees with its other columns.
    pub fn finish(&self, success: bool, path: f64, shortest: f64) -> SocialMetrics {
        let share = |k: usize| self.zone_steps[k] as f64 / self.steps.max(1) as f64;
        SocialMetrics {
            spl: spl(success, shortest, path),
            path_length_ratio: path_length_ratio(path, shortest),
            goal_traversal_ratio: goal_traversal_ratio(
                (self.goal - self.start).length(),
                (self.goal - self.last_robot).length(),
            ),
            min_surface_dist: self.min_surface_dist,
            min_ttc: self.min_ttc,
            intimate_share: share(0),
            personal_share: share(1),
            social_share: share(2),
            robot_on_ped_collisions: self.robot_on_ped,
            ped_on_robot_collisions: self.ped_on_robot,
            speed: self.speed,
            acceleration: self.acceleration,
            jerk: self.jerk,
            path_irregularity: path_irregularity(self.first_turn + self.heading_change, path),
            heading_change: self.heading_change,
            impact: None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Equal to rounding: the snapshots hold f32 positions, and jerk divides them by dt³.
    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-5 * b.abs().max(1.0)
    }

    #[test]
    fn spl_weights_success_by_path_length() {
        assert_eq!(spl(true, 2.0, 4.0), 0.5);
        // a path shorter than ℓ (ending inside the goal tolerance) caps at 1
        assert_eq!(spl(true, 2.0, 1.9), 1.0);
        assert_eq!(spl(false, 2.0, 2.0), 0.0);
        assert_eq!(spl(true, 0.0, 0.0), 0.0);
    }

    #[test]
    fn ratios() {
        assert_eq!(path_length_ratio(3.0, 2.0), Some(1.5));
        assert_eq!(path_length_ratio(3.0, 0.0), None);
        assert_eq!(goal_traversal_ratio(4.0, 1.0), Some(0.75));
        assert_eq!(goal_traversal_ratio(4.0, 6.0), Some(-0.5));
        assert_eq!(goal_traversal_ratio(0.0, 1.0), None);
    }

    #[test]
    fn ttc_of_a_head_on_approach() {
        // centres 2 m apart, closing at 1 m/s, contact at 0.3: (2 − 0.3)/1 = 1.7 s
        let t = time_to_collision(DVec2::new(2.0, 0.0), DVec2::new(-1.0, 0.0), 0.3).unwrap();
        assert!(close(t, 1.7));
        // offset by 0.2 sideways: ‖(2 − t, 0.2)‖ = 0.3 → t = 2 − √(0.09 − 0.04)
        let t = time_to_collision(DVec2::new(2.0, 0.2), DVec2::new(-1.0, 0.0), 0.3).unwrap();
        assert!(close(t, 2.0 - 0.05f64.sqrt()));
        // offset by 0.3: grazing at best → no root inside
        assert_eq!(
            time_to_collision(DVec2::new(2.0, 0.31), DVec2::new(-1.0, 0.0), 0.3),
            None
        );
        // receding, at rest, overlapping
        assert_eq!(
            time_to_collision(DVec2::new(2.0, 0.0), DVec2::new(1.0, 0.0), 0.3),
            None
        );
        assert_eq!(
            time_to_collision(DVec2::new(2.0, 0.0), DVec2::ZERO, 0.3),
            None
        );
        assert_eq!(
            time_to_collision(DVec2::new(0.2, 0.0), DVec2::new(-1.0, 0.0), 0.3),
            None
        );
    }

    #[test]
    fn zones_scale_with_the_world() {
        let s = zone_scale(0.15);
        assert!(close(s, 0.5));
        // half-scale bands: [0, 0.225), [0.225, 0.6), [0.6, 1.8)
        assert_eq!(proxemic_zone(-0.05, s), Some(0));
        assert_eq!(proxemic_zone(0.2, s), Some(0));
        assert_eq!(proxemic_zone(0.225, s), Some(1));
        assert_eq!(proxemic_zone(0.59, s), Some(1));
        assert_eq!(proxemic_zone(0.6, s), Some(2));
        assert_eq!(proxemic_zone(1.8, s), None);
        assert_eq!(proxemic_zone(f64::INFINITY, s), None);
        assert_eq!(proxemic_zone(1.0, 1.0), Some(1));
    }

    #[test]
    fn contacts_go_to_the_one_moving_in() {
        let dp = DVec2::new(0.25, 0.0);
        let x = |v: f64| DVec2::new(v, 0.0);
        assert_eq!(
            classify_contact(dp, x(1.0), x(0.0)),
            ContactKind::RobotOnPedestrian
        );
        assert_eq!(
            classify_contact(dp, x(0.0), x(-1.0)),
            ContactKind::PedestrianOnRobot
        );
        // both moving in: the faster one
        assert_eq!(
            classify_contact(dp, x(0.3), x(-0.5)),
            ContactKind::PedestrianOnRobot
        );
        // the pedestrian walks away slower than the robot follows: the robot ran into it
        assert_eq!(
            classify_contact(dp, x(1.0), x(0.5)),
            ContactKind::RobotOnPedestrian
        );
        // moving apart, or sideways
        assert_eq!(classify_contact(dp, x(-0.1), x(0.1)), ContactKind::Neither);
        assert_eq!(
            classify_contact(dp, DVec2::new(0.0, 1.0), DVec2::ZERO),
            ContactKind::Neither
        );
        assert_eq!(
            classify_contact(DVec2::ZERO, x(1.0), x(0.0)),
            ContactKind::Neither
        );
    }

    #[test]
    fn angles_wrap() {
        assert!(close(wrap_angle(1.5 * PI), -0.5 * PI));
        assert!(close(wrap_angle(-1.5 * PI), 0.5 * PI));
        assert!(close(wrap_angle(0.25), 0.25));
        assert_eq!(path_irregularity(1.0, 0.0), None);
        assert_eq!(path_irregularity(1.0, 2.0), Some(0.5));
    }

    #[test]
    fn stats() {
        let mut s = Stats::default();
        assert_eq!(s.mean(), None);
        assert_eq!(s.max(), None);
        for x in [1.0, 3.0, 2.0] {
            s.push(x);
        }
        assert_eq!(s.mean(), Some(2.0));
        assert_eq!(s.max(), Some(3.0));
    }

    /// A pedestrian: (position, velocity).
    type Ped = ((f32, f32), (f32, f32));

    fn snap(robot: (f32, f32), peds: &[Ped]) -> CrowdSnapshot {
        CrowdSnapshot {
            robot_pos: Vec2::new(robot.0, robot.1),
            robot_vel: Vec2::ZERO,
            goal: Vec2::new(1.0, 0.0),
            robot_base: None,
            ped_pos: peds.iter().map(|p| Vec2::new(p.0.0, p.0.1)).collect(),
            ped_vel: peds.iter().map(|p| Vec2::new(p.1.0, p.1.1)).collect(),
            ped_active: vec![true; peds.len()],
        }
    }

    /// A hand-computed trajectory, dt 0.1, radius 0.15 (zones 0.225 / 0.6 / 1.8):
    /// robot (0,0) → (0.1,0) → (0.1,0.1) → (0.3,0.1), goal (1, 0); one pedestrian
    /// standing at (0.5, 0.1), moving at (−1, 0) in the second snapshot.
    #[test]
    fn a_hand_computed_trajectory() {
        let params = WorldParams::default();
        let ped = (0.5, 0.1);
        let mut r = SocialRecorder::new(&snap((0.0, 0.0), &[(ped, (0.0, 0.0))]), &params);
        r.record(&snap((0.1, 0.0), &[(ped, (0.0, 0.0))]));
        r.record(&snap((0.1, 0.1), &[(ped, (-1.0, 0.0))]));
        r.record(&snap((0.3, 0.1), &[(ped, (0.0, 0.0))]));
        let path = 0.1 + 0.1 + 0.2;
        let m = r.finish(false, path, 1.0);
        // velocities (1,0), (0,1), (2,0) m/s: speeds 1, 1, 2
        assert!(close(m.speed.mean().unwrap(), 4.0 / 3.0));
        assert!(close(m.speed.max().unwrap(), 2.0));
        // accelerations (−10,10), (20,−10): |·| = √200, √500
        assert!(close(
            m.acceleration.mean().unwrap(),
            (200f64.sqrt() + 500f64.sqrt()) / 2.0
        ));
        assert!(close(m.acceleration.max().unwrap(), 500f64.sqrt()));
        // one jerk (300, −200)
        assert!(close(m.jerk.max().unwrap(), 130_000f64.sqrt()));
        assert!(close(m.jerk.mean().unwrap(), 130_000f64.sqrt()));
        // headings 0, π/2, 0: Σ|Δθ| = π; the first step points at the goal
        assert!(close(m.heading_change, PI));
        assert!(close(m.path_irregularity.unwrap(), PI / 0.4));
        assert_eq!(m.spl, 0.0);
        assert!(close(m.path_length_ratio.unwrap(), 0.4));
        // end (0.3, 0.1): d_T = √(0.49 + 0.01)
        assert!(close(m.goal_traversal_ratio.unwrap(), 1.0 - 0.5f64.sqrt()));
        // surface distances 0.4 − 0.3 ≈ 0.1120 (step 1), 0.1, −0.1 (contact, step 3)
        assert!(close(m.min_surface_dist, 0.2 - 0.3));
        // zones: 0.1120 and 0.1 intimate, the contact clamps to 0: intimate all three
        assert!(close(m.intimate_share, 1.0));
        assert_eq!((m.personal_share, m.social_share), (0.0, 0.0));
        // TTC at step 2 only (robot at rest per its snapshot velocity, pedestrian at −1 m/s,
        // centres 0.4 apart): (0.4 − 0.3)/1 = 0.1 s
        assert!(close(m.min_ttc.unwrap(), 0.1));
        // the step-3 contact: robot moved +x at 2 m/s, the pedestrian stood → robot on pedestrian
        assert_eq!(
            (m.robot_on_ped_collisions, m.ped_on_robot_collisions),
            (1, 0)
        );
    }

    #[test]
    fn a_pedestrian_walking_into_a_resting_robot() {
        let params = WorldParams::default();
        let mut r = SocialRecorder::new(&snap((0.0, 0.0), &[((1.0, 0.0), (0.0, 0.0))]), &params);
        r.record(&snap((0.0, 0.0), &[((0.6, 0.0), (-4.0, 0.0))]));
        r.record(&snap((0.0, 0.0), &[((0.2, 0.0), (0.0, 0.0))]));
        // an inactive slot is ignored
        let mut s = snap(
            (0.0, 0.0),
            &[((0.2, 0.0), (0.0, 0.0)), ((0.0, 0.0), (0.0, 0.0))],
        );
        s.ped_active[1] = false;
        let m0 = r.clone().finish(false, 0.0, 1.0);
        r.record(&s);
        let m = r.finish(false, 0.0, 1.0);
        assert_eq!(
            (m0.robot_on_ped_collisions, m0.ped_on_robot_collisions),
            (0, 1)
        );
        // third step: the pedestrian did not move → neither
        assert_eq!(
            (m.robot_on_ped_collisions, m.ped_on_robot_collisions),
            (0, 1)
        );
        // (0.6 − 0.3)/4 = 0.075 s at step 1
        assert!(close(m.min_ttc.unwrap(), 0.075));
        // zones: 0.3 personal (step 1), intimate (steps 2, 3)
        assert!(close(m.intimate_share, 2.0 / 3.0));
        assert!(close(m.personal_share, 1.0 / 3.0));
        // a robot at rest: no heading, no irregularity, goal not approached
        assert_eq!(m.heading_change, 0.0);
        assert_eq!(m.path_irregularity, None);
        assert_eq!(m.goal_traversal_ratio, Some(0.0));
        assert_eq!(m.speed.max(), Some(0.0));
    }
}
