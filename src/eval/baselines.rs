//! Oracle robot baselines (docs/reference-mode.md §11.1–§11.2): ORCA with RVO2 semantics and the reference SFM.
//! Both read privileged world state and send `2n − 1` (f32) for a native action n. On a
//! non-holonomic base the velocity each chooses is tracked by [`super::base_tracking`].

use super::base_tracking::tracking_action;
use super::mpc::MpcPolicy;
use super::policy::{Policy, PolicySpec};
use crate::env::CrowdEnv;
use crate::obs::Observation;
use crate::sim::obstacles::ObstacleShape;
use crate::sim::physics::{action_force, integrate_step};
use crate::sim::resources::{CrowdSnapshot, WorldParams};
use crate::sim::steering::{
    ObstacleForceParams, OrcaAgent, OrcaObstacles, OrcaParams, SfmAgent, SfmParams, clip_force,
    force_to_native_action, obstacles_force, orca_velocity, orca_velocity_with_obstacles,
    social_force, social_force_unclipped, velocity_to_native_action,
};
use glam::Vec2;

/// Pedestrians farther than this from the origin are ignored by the oracles (docs/reference-mode.md §11.1).
pub const ORACLE_IGNORE_RADIUS: f32 = 500.0;

/// The ORCA robot (docs/reference-mode.md §11.1): a fresh one-step RVO2 simulator every step with the robot and
/// every active pedestrian; the robot prefers the unit goal direction, pedestrians their current
/// velocity capped at max speed; the resulting velocity becomes a force with gain 2.
#[derive(Clone, Debug, Default)]
pub struct OrcaPolicy {
    /// Solver settings.
    pub params: OrcaParams,
    /// v_orca of the latest action (for recordings).
    last_velocity: Option<Vec2>,
    /// The scenario file's obstacles as RVO2 holds them, built once per file (the tree build
    /// costs more than a solve).
    obstacles: Option<(Vec<ObstacleShape>, OrcaObstacles)>,
}

impl Policy for OrcaPolicy {
    fn act(&mut self, env: &CrowdEnv, _obs: &Observation) -> [f32; 5] {
        self.act_on(env, env.snapshot())
    }

    fn act_in_view(
        &mut self,
        env: &CrowdEnv,
        view: &CrowdSnapshot,
        _obs: &Observation,
    ) -> [f32; 5] {
        self.act_on(env, view)
    }

    fn reset(&mut self) {
        self.last_velocity = None;
    }

    fn chosen_velocity(&self) -> Option<Vec2> {
        self.last_velocity
    }
}

impl OrcaPolicy {
    /// The action for the robot of snapshot `s` (the env's robot, or one of several).
    fn act_on(&mut self, env: &CrowdEnv, s: &CrowdSnapshot) -> [f32; 5] {
        let to_goal = s.goal - s.robot_pos;
        let d = to_goal.length();
        let pref = if d > 1e-5 {
            to_goal / d * self.params.max_speed
        } else {
            Vec2::ZERO
        };
        let mut agents = vec![OrcaAgent {
            pos: s.robot_pos,
            vel: s.robot_vel,
            pref_vel: pref,
        }];
        for j in 0..s.ped_pos.len() {
            if !s.ped_active[j] || s.ped_pos[j].length() > ORACLE_IGNORE_RADIUS {
                continue;
            }
            let v = s.ped_vel[j];
            let speed = v.length();
            let pref = if speed > self.params.max_speed {
                v / speed * self.params.max_speed
            } else {
                v
            };
            agents.push(OrcaAgent {
                pos: s.ped_pos[j],
                vel: v,
                pref_vel: pref,
            });
        }
        let v_orca = if let Some(file) = &env.config().file {
            // NOTE: file scenarios add RVO2's obstacles; the lone-robot shortcut of the
            // reference (no solve) would ignore them.
            if self
                .obstacles
                .as_ref()
                .is_none_or(|(shapes, _)| *shapes != file.obstacles)
            {
                let built = OrcaObstacles::from_shapes(&file.obstacles);
                self.obstacles = Some((file.obstacles.clone(), built));
            }
            let obstacles = &self.obstacles.as_ref().expect("built above").1;
            orca_velocity_with_obstacles(0, &agents, obstacles, &self.params)
        } else if agents.len() == 1 {
            pref
        } else {
            orca_velocity(0, &agents, &self.params)
        };
        self.last_velocity = Some(v_orca);
        if let Some(a) = tracking_action(env, v_orca.as_dvec2()) {
            return a;
        }
        let n = velocity_to_native_action(v_orca, s.robot_vel, self.params.force_gain);
        // REFERENCE: 2n − 1 in f64, sent as an f32 array (the CSV rows match only this way).
        n.map(|x| (2.0 * x - 1.0) as f32)
    }
}

/// The SFM robot (docs/reference-mode.md §11.2): the pedestrians' own social force on the robot with its real
/// goal; pedestrians' goals are irrelevant (set to their positions). In a file scenario it
/// uses that world's SFM constants (the ±1.5 soft wall off) and feels its obstacles as
/// pedestrians do; `params` then applies only to the built-in scenarios.
#[derive(Clone, Debug, Default)]
pub struct SfmPolicy {
    /// SFM constants (the pedestrians').
    pub params: SfmParams,
}

impl Policy for SfmPolicy {
    fn act(&mut self, env: &CrowdEnv, _obs: &Observation) -> [f32; 5] {
        self.act_on(env, env.snapshot())
    }

    fn act_in_view(
        &mut self,
        env: &CrowdEnv,
        view: &CrowdSnapshot,
        _obs: &Observation,
    ) -> [f32; 5] {
        self.act_on(env, view)
    }
}

impl SfmPolicy {
    /// The action for the robot of snapshot `s` (the env's robot, or one of several).
    fn act_on(&mut self, env: &CrowdEnv, s: &CrowdSnapshot) -> [f32; 5] {
        let mut agents = vec![SfmAgent {
            pos: s.robot_pos.as_dvec2(),
            vel: s.robot_vel.as_dvec2(),
            goal: s.goal.as_dvec2(),
        }];
        for j in 0..s.ped_pos.len() {
            if s.ped_active[j] && s.ped_pos[j].length() <= ORACLE_IGNORE_RADIUS {
                let p = s.ped_pos[j].as_dvec2();
                agents.push(SfmAgent {
                    pos: p,
                    vel: s.ped_vel[j].as_dvec2(),
                    goal: p,
                });
            }
        }
        if !env.obstacles().is_empty() || env.config().file.is_some() {
            let world = env.world();
            let params = world.resource::<SfmParams>();
            let op = world
                .get_resource::<ObstacleForceParams>()
                .cloned()
                .unwrap_or_default();
            let obstacles: Vec<_> = env.obstacles().iter().collect();
            let f = social_force_unclipped(0, &agents, params)
                + obstacles_force(agents[0].pos, &obstacles, &op);
            return drive(env, force_to_native_action(clip_force(f, params)));
        }
        let force = if agents.len() == 1 {
            let to_goal = agents[0].goal - agents[0].pos;
            let d = to_goal.length();
            (if d > 1e-6 { to_goal / d } else { to_goal }) * self.params.desired_speed
        } else {
            social_force(0, &agents, &self.params)
        };
        drive(env, force_to_native_action(force))
    }
}

/// The SFM robot's action for its native action `n`: `2n − 1` for the holonomic robot; on a
/// non-holonomic base, the tracking of the velocity the holonomic robot would reach with `n`
/// this step (MPE's damping and force, docs/reference-mode.md §1.2).
fn drive(env: &CrowdEnv, n: [f32; 5]) -> [f32; 5] {
    if env.robot_base().is_some() {
        let s = env.snapshot();
        let params = env.world().resource::<WorldParams>();
        let force = action_force(&n, params.sensitivity);
        let v = integrate_step(s.robot_pos, s.robot_vel, force, params).1;
        if let Some(a) = tracking_action(env, v.as_dvec2()) {
            return a;
        }
    }
    n.map(|x| 2.0 * x - 1.0)
}

/// Built-in baseline names for `--policy`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Baseline {
    /// [`OrcaPolicy`].
    Orca,
    /// [`SfmPolicy`].
    Sfm,
    /// [`MpcPolicy`]: beyond the paper, a sampling MPC with constant-velocity prediction.
    Mpc,
}

impl Baseline {
    /// Parses `orca` / `sfm` (case-insensitive).
    pub fn parse(s: &str) -> Option<Self> {
        match s.to_ascii_lowercase().as_str() {
            "orca" => Some(Self::Orca),
            "sfm" => Some(Self::Sfm),
            "mpc" => Some(Self::Mpc),
            _ => None,
        }
    }

    /// The `--policy` value that names this baseline (`orca`, `sfm`, `mpc`).
    pub fn key(self) -> &'static str {
        match self {
            Self::Orca => "orca",
            Self::Sfm => "sfm",
            Self::Mpc => "mpc",
        }
    }
}

/// A baseline with its CSV name.
#[derive(Clone, Debug)]
pub struct BaselineSpec {
    /// Which baseline.
    pub kind: Baseline,
    /// CSV agent name.
    pub name: String,
}

impl BaselineSpec {
    /// The baseline under the authors' name (`ORCA`, `SFM`).
    pub fn new(kind: Baseline) -> Self {
        let name = match kind {
            Baseline::Orca => "ORCA",
            Baseline::Sfm => "SFM",
            Baseline::Mpc => "MPC",
        };
        Self {
            kind,
            name: name.to_string(),
        }
    }
}

impl PolicySpec for BaselineSpec {
    fn name(&self) -> &str {
        &self.name
    }
    fn acts_among_robots(&self) -> bool {
        // ORCA and the SFM read the robot's own view; the MPC reads the single robot's world
        self.kind != Baseline::Mpc
    }
    fn build(&self) -> Box<dyn Policy> {
        match self.kind {
            Baseline::Orca => Box::new(OrcaPolicy::default()),
            Baseline::Sfm => Box::new(SfmPolicy::default()),
            Baseline::Mpc => Box::new(MpcPolicy::default()),
        }
    }
}
