//! One crowd environment: a `bevy_ecs` world, its step schedule and its layout stream.

use super::config::EnvConfig;
use super::episode::{Step, StepInfo};
use super::error::EnvError;
use crate::obs::{self, CurrentLidar, CurrentObservation, Observation};
use crate::reward::{self, PssState, RewardTerms};
use crate::sim::builtin_scenarios::parking_spot;
use crate::sim::components::BaseState;
use crate::sim::physics::action_force;
use crate::sim::resources::{
    ContactReport, EpisodeParams, EpisodeStatus, ObstacleReport, RobotCommand, WorldParams,
};
use crate::sim::rng::{EnvRng, RngPosition, ScenarioRng};
use crate::sim::{self, SimEntities, SimSystems, WorldState};
use bevy_ecs::prelude::*;

/// Stages the environment adds after the simulation's.
#[derive(SystemSet, Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum EnvSystems {
    /// Observation and rewards on the post-step snapshot.
    Observe,
}

/// Policy action in [−1, 1]⁵ to MPE native action (docs/reference-mode.md §2), f32:
/// ```text
/// n = clip((a + 1)/2, 0, 1)
/// ```
pub fn native_action(a: &[f32; 5]) -> [f32; 5] {
    a.map(|x| ((x + 1.0) / 2.0).clamp(0.0, 1.0))
}

/// Where [`CrowdEnv::park_robot`] parks the robot, m: ≥ 140 m from the arena and from every
/// parked pedestrian slot (`(100 + 10·i, 100 + 10·i)`, docs/reference-mode.md §4.4).
pub const PARKED_ROBOT: glam::Vec2 = glam::Vec2::new(-100.0, -100.0);

/// A single crowd-navigation environment (docs/reference-mode.md §1–§8).
pub struct CrowdEnv {
    pub(super) world: World,
    pub(super) step_schedule: Schedule,
    pub(super) observe_schedule: Schedule,
    pub(super) entities: SimEntities,
    pub(super) config: EnvConfig,
    pub(super) rng: EnvRng,
    pub(super) rng_seed: u64,
    pub(super) active: usize,
    pub(super) episode_collisions: usize,
    pub(super) episode_obstacle_collisions: usize,
    pub(super) replay_task: Option<sim::recorded_crowds::ReplayTask>,
    /// Replay episodes started since the last seeded reset (a task list's row index).
    pub(super) task_index: usize,
}

/// Everything that defines a [`CrowdEnv`] mid-episode, for exact checkpoints (`--resume`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct EnvSnapshot {
    /// Layout stream position.
    pub rng: RngPosition,
    /// Positions of every agent (robot first), m.
    pub pos: Vec<[f32; 2]>,
    /// Velocities, m/s.
    pub vel: Vec<[f32; 2]>,
    /// Goals, m.
    pub goal: Vec<[f32; 2]>,
    /// Active pedestrians (slots `0..active`).
    pub active: usize,
    /// Steps taken this episode.
    pub step: u32,
    /// Σ C_t this episode.
    pub episode_collisions: usize,
    /// Φ of the last step (`None` right after reset).
    pub last_phi: Option<f64>,
    /// File scenarios: obstacle contact steps this episode.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub episode_obstacle_collisions: usize,
    /// File scenarios: the pedestrians' routes and the route stream (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub routes: Option<sim::routes::RouteSnapshot>,
    /// Replay scenarios: the episode's task and the recorded crowd's slots (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replay: Option<sim::recorded_crowds::ReplaySnapshot>,
    /// A non-holonomic robot's heading and (v, ω) (absent for the holonomic robot).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base: Option<BaseState>,
    /// Replay episodes started since the last seeded reset (a task list's next row; absent: 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub task_index: usize,
    /// Under a protocol profile, this episode's step limit (absent: the config's, the paper's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u32>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

impl CrowdEnv {
    /// Builds the world; the layout stream is seeded with `seed` (numpy's `np.random.seed` in
    /// reference mode). Call [`CrowdEnv::reset`] before stepping.
    ///
    /// # Errors
    /// The configuration is invalid (see [`EnvConfig::validate`]).
    pub fn new(config: EnvConfig, seed: u64) -> Result<Self, EnvError> {
        config.validate()?;
        let mut world = World::new();
        sim::insert_default_resources(&mut world);
        let rules = config.protocol_rules();
        world.insert_resource(EpisodeParams {
            max_steps: config.max_steps,
            goal_tolerance: rules.goal_tolerance,
            ..EpisodeParams::default()
        });
        world.insert_resource(rules);
        world.insert_resource(config.obs);
        world.insert_resource(config.pedestrians);
        world.insert_resource(config.reward.clone());
        world.insert_resource(CurrentObservation::default());
        world.insert_resource(CurrentLidar::default());
        world.insert_resource(RewardTerms::default());
        world.insert_resource(PssState::default());
        let entities = sim::spawn_crowd(&mut world, config.n_slots);
        sim::kinematics::mount_base(&mut world, entities.robot, config.kinematics);
        if let Some(crowd) = &config.crowd {
            sim::apply_builtin_crowd(&mut world, crowd);
        }
        if let Some(file) = &config.file {
            sim::build_file_world(&mut world, &entities, file);
        }

        let mut step_schedule = sim::build_step_schedule();
        step_schedule.configure_sets(EnvSystems::Observe.after(SimSystems::Bookkeeping));
        step_schedule.add_systems(
            (
                obs::build_observation,
                obs::lidar::build_lidar,
                reward::compute_rewards,
            )
                .in_set(EnvSystems::Observe),
        );
        let mut observe_schedule = sim::build_observe_schedule();
        observe_schedule.configure_sets(EnvSystems::Observe.after(SimSystems::Bookkeeping));
        observe_schedule.add_systems(
            (obs::build_observation, obs::lidar::build_lidar).in_set(EnvSystems::Observe),
        );

        Ok(Self {
            world,
            step_schedule,
            observe_schedule,
            entities,
            rng: EnvRng::new(config.rng, seed),
            rng_seed: seed,
            config,
            active: 0,
            episode_collisions: 0,
            episode_obstacle_collisions: 0,
            replay_task: None,
            task_index: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The lidar reading of the current state, one value per ray (empty without a lidar).
    /// It belongs after the 115 values of the observation: see [`CrowdEnv::obs_dim`].
    pub fn lidar(&self) -> &[f32] {
        &self.world.resource::<CurrentLidar>().0
    }

    /// Length of this env's observation: 115, then the base state of a non-holonomic robot,
    /// then the lidar's rays ([`EnvConfig::obs_dim`]).
    pub fn obs_dim(&self) -> usize {
        self.config.obs_dim()
    }

    /// The values a policy reads after the 115 of the current observation: the robot base's
    /// (cos θ, sin θ, v, ω) when it is not holonomic ([`obs::base_state_values_in`], the heading
    /// from the goal direction in the ego frame), then the
    /// lidar reading. Empty (no allocation) for the reference's robot without a lidar.
    pub fn appended(&self) -> Vec<f32> {
        let lidar = self.lidar();
        let snap = self.snapshot();
        match snap.robot_base {
            Some(base) => {
                let rot = obs::FrameRotation::of(self.config.obs.frame, snap.robot_pos, snap.goal);
                [&obs::base_state_values_in(&base, rot)[..], lidar].concat()
            }
            None => lidar.to_vec(),
        }
    }

    /// The robot base's heading and (v, ω) after the latest step or reset (`None` for the
    /// holonomic robot).
    pub fn robot_base(&self) -> Option<BaseState> {
        self.world.get::<BaseState>(self.entities.robot).copied()
    }

    /// What the latest action commanded the base, before its acceleration limits (m/s,
    /// rad/s; `None` for the holonomic robot).
    pub fn base_command(&self) -> Option<sim::components::BaseCommand> {
        self.world
            .get::<sim::components::BaseCommand>(self.entities.robot)
            .copied()
    }

    /// The layout seed the env was made with (or last reset with).
    pub fn layout_seed(&self) -> u64 {
        self.rng_seed
    }

    /// Starts an episode and returns its first observation. `Some(seed)` reseeds the layout
    /// stream first; `None` continues it, as consecutive resets of the reference do.
    /// Draw order (docs/reference-mode.md Appendix B): active count (if randomised), scenario, parking spots.
    pub fn reset(&mut self, seed: Option<u64>) -> Observation {
        if let Some(seed) = seed {
            self.rng = EnvRng::new(self.config.rng, seed);
            self.rng_seed = seed;
            self.task_index = 0;
        }
        let n_slots = self.config.n_slots;
        if let Some(file) = self.config.file.clone() {
            if let Some(spec) = file.replay.clone() {
                return self.reset_replay(&file, &spec);
            }
            let fl = sim::sample_file_placement(&file, &mut self.rng);
            let active = fl.layout.ped_pos.len();
            let parked: Vec<_> = (active..n_slots)
                .map(|slot| parking_spot(slot, &mut self.rng))
                .collect();
            sim::apply_placement(&mut self.world, &self.entities, &fl.layout, &parked);
            self.apply_time_limit(
                self.config.max_steps,
                fl.layout.robot_pos,
                fl.layout.robot_goal,
            );
            let radius = self.world.resource::<WorldParams>().agent_radius;
            sim::routes::apply_routes(&mut self.world, &self.entities, &fl, radius);
            return self.start_episode(active);
        }
        let active = self.draw_active_count();
        let layout = self.config.scenario.placement(active, &mut self.rng);
        let parked: Vec<_> = (active..n_slots)
            .map(|slot| parking_spot(slot, &mut self.rng))
            .collect();
        sim::apply_placement(&mut self.world, &self.entities, &layout, &parked);
        self.apply_time_limit(self.config.max_steps, layout.robot_pos, layout.robot_goal);
        self.start_episode(active)
    }

    /// The episode's active pedestrian count: drawn from the density range when there is one
    /// (one draw), else every slot.
    pub(super) fn draw_active_count(&mut self) -> usize {
        let n_slots = self.config.n_slots;
        match self.config.density {
            Some((min, max)) => {
                let lo = min.max(1) as i64;
                let hi = max.min(n_slots) as i64 + 1;
                self.rng.randint(lo, hi) as usize
            }
            None => n_slots,
        }
    }

    /// A protocol's time limit for an episode of its own limit `own` steps from `start` to
    /// `goal` (`--protocol`; without one, or with the task's limit, `own`: the paper's).
    pub(super) fn apply_time_limit(
        &mut self,
        own: u32,
        start: glam::Vec2,
        goal: glam::Vec2,
    ) -> u32 {
        let steps = match &self.config.protocol {
            None => own,
            Some(_) => {
                let dt = self.world.resource::<WorldParams>().dt;
                let rules = *self.world.resource::<sim::protocol::ProtocolRules>();
                rules.max_steps(own, start.distance(goal), dt)
            }
        };
        self.world.resource_mut::<EpisodeParams>().max_steps = steps;
        steps
    }

    /// A replay scenario's episode: the task rule's robot start, goal, step limit and window
    /// (one draw sequence of the layout stream, `recorded_crowds::tasks`), or the task list's
    /// next row (no draws), every slot parked (no draws), then the recorded crowd as it is at
    /// the window's start.
    fn reset_replay(
        &mut self,
        file: &sim::scenario_files::ScenarioFile,
        spec: &sim::recorded_crowds::ReplaySpec,
    ) -> Observation {
        let listed = self
            .config
            .tasks
            .as_ref()
            .and_then(|list| list.task(self.task_index));
        let mut task = match listed {
            Some(task) => {
                self.task_index += 1;
                task
            }
            None => sim::sample_replay_task(file, spec, &mut self.rng),
        };
        let layout = sim::builtin_scenarios::Placement {
            robot_pos: task.start,
            robot_goal: task.goal,
            ..Default::default()
        };
        let parked: Vec<_> = (0..self.config.n_slots)
            .map(sim::recorded_crowds::replay::parked_spot)
            .collect();
        sim::apply_placement(&mut self.world, &self.entities, &layout, &parked);
        task.max_steps = self.apply_time_limit(task.max_steps, task.start, task.goal);
        sim::recorded_crowds::start_replay(&mut self.world, task.start_time, task.max_steps);
        self.replay_task = Some(task);
        let active = self
            .world
            .get_resource::<sim::recorded_crowds::ReplayCrowd>()
            .map_or(0, |c| c.present_count());
        self.start_episode(active)
    }

    /// The robot's task of this episode in a replay scenario (`None` otherwise).
    pub fn replay_task(&self) -> Option<sim::recorded_crowds::ReplayTask> {
        self.replay_task
    }

    /// This episode's step limit (a replay's task sets its own).
    pub fn episode_max_steps(&self) -> u32 {
        self.world.resource::<EpisodeParams>().max_steps
    }

    /// Starts an episode from a recorded state of every agent (robot first) with `active`
    /// active pedestrians, as a replay of a trace does (a robot base at rest facing its goal).
    pub fn reset_to_state(&mut self, state: &WorldState, active: usize) -> Observation {
        self.reset_to_state_with_base(state, active, None)
    }

    /// [`CrowdEnv::reset_to_state`], then the robot base's saved state, if any.
    fn reset_to_state_with_base(
        &mut self,
        state: &WorldState,
        active: usize,
        base: Option<BaseState>,
    ) -> Observation {
        let active = active.min(self.config.n_slots);
        let n = self.config.n_slots;
        let layout = sim::builtin_scenarios::Placement {
            robot_pos: state.pos[0],
            robot_goal: state.goal[0],
            ped_pos: state.pos[1..=active].to_vec(),
            ped_goal: state.goal[1..=active].to_vec(),
        };
        let parked: Vec<_> = (active..n)
            .map(|s| state.pos.get(s + 1).copied().unwrap_or_default())
            .collect();
        sim::apply_placement(&mut self.world, &self.entities, &layout, &parked);
        sim::write_state(&mut self.world, &self.entities, state);
        if let Some(base) = base
            && let Some(mut b) = self.world.get_mut::<BaseState>(self.entities.robot)
        {
            *b = base;
        }
        self.start_episode(active)
    }

    pub(super) fn start_episode(&mut self, active: usize) -> Observation {
        self.active = active;
        self.episode_collisions = 0;
        self.episode_obstacle_collisions = 0;
        self.world.insert_resource(PssState::default());
        self.observe_schedule.run(&mut self.world);
        self.world.resource::<CurrentObservation>().0
    }

    /// Steps with a policy action in [−1, 1]⁵ (f32, as the reference's policies send; values
    /// outside are clipped by the native mapping), read in the observation's frame: in the
    /// paper's frame the world's, bit for bit; in the ego frame (docs/training.md "The ego
    /// frame") the holonomic robot's force `(f_x, f_y)` points along the goal and to its left,
    /// `f_x·e + f_y·e⊥` in the world, so a learned policy acts in the frame it observes. A base's
    /// (v, ω) command is its own frame's already. Oracles, which plan in the world, use
    /// [`CrowdEnv::step_world`]. Does not auto-reset.
    pub fn step(&mut self, action: &[f32; 5]) -> Step {
        let mut command = self.world_command(action);
        command.force = self.action_to_world(command.force);
        self.step_command(command)
    }

    /// [`CrowdEnv::step`] with the action in the world frame whatever the observation's frame
    /// (the ORCA, SFM and MPC oracles' actions); the same as `step` in the paper's frame.
    pub fn step_world(&mut self, action: &[f32; 5]) -> Step {
        let command = self.world_command(action);
        self.step_command(command)
    }

    /// The robot's command for `action` read in the world frame: its native action and the
    /// force it makes at this world's sensitivity.
    pub(crate) fn world_command(&self, action: &[f32; 5]) -> RobotCommand {
        let native = native_action(action);
        let sensitivity = self.world.resource::<WorldParams>().sensitivity;
        RobotCommand {
            native,
            force: action_force(&native, sensitivity),
        }
    }

    /// A holonomic robot's action force given in the observation's frame, in the world (the
    /// goal frame of the robot's current position and goal, as its latest observation).
    fn action_to_world(&self, force: glam::DVec2) -> glam::DVec2 {
        if !self.config.kinematics.is_holonomic() {
            return force;
        }
        let snap = self.snapshot();
        match obs::FrameRotation::of(self.config.obs.frame, snap.robot_pos, snap.goal).axis() {
            None => force,
            Some(e) => {
                let e = e.as_dvec2();
                glam::DVec2::new(e.x * force.x - e.y * force.y, e.y * force.x + e.x * force.y)
            }
        }
    }

    fn step_command(&mut self, command: RobotCommand) -> Step {
        self.world.insert_resource(command);
        self.step_schedule.run(&mut self.world);
        let status = *self.world.resource::<EpisodeStatus>();
        let obstacles = self.world.resource::<ObstacleReport>().clone();
        self.episode_obstacle_collisions += obstacles.collisions;
        let contacts = self.world.resource::<ContactReport>();
        self.episode_collisions += contacts.collisions;
        let snap = self.world.resource::<sim::resources::CrowdSnapshot>();
        let info = StepInfo {
            collisions: contacts.collisions,
            touching: contacts.touching.clone(),
            goal_reached: status.terminated,
            freezing: status.freezing,
            speed: sim::math::norm_f32(snap.robot_vel),
            min_dist: contacts.min_dist,
            dist_to_goal: status.dist_to_goal,
            active_count: self.active,
            episode_collisions: self.episode_collisions,
            episode_steps: self.world.resource::<sim::resources::SimClock>().step,
            obstacle_collisions: obstacles.collisions,
            min_obstacle_clearance: obstacles.min_clearance,
            episode_obstacle_collisions: self.episode_obstacle_collisions,
            collision_ended: status.collided,
        };
        Step {
            obs: self.world.resource::<CurrentObservation>().0,
            reward: *self.world.resource::<RewardTerms>(),
            terminated: status.terminated,
            truncated: status.truncated,
            info,
        }
    }

    /// The full mid-episode state.
    pub fn save_state(&self) -> EnvSnapshot {
        let s = self.state();
        let arr = |v: &[glam::Vec2]| v.iter().map(|p| p.to_array()).collect();
        EnvSnapshot {
            rng: RngPosition {
                mode: self.config.rng,
                seed: self.rng_seed,
                draws: self.rng.draws(),
            },
            pos: arr(&s.pos),
            vel: arr(&s.vel),
            goal: arr(&s.goal),
            active: self.active,
            step: self.world.resource::<sim::resources::SimClock>().step,
            episode_collisions: self.episode_collisions,
            last_phi: self.world.resource::<PssState>().last_phi,
            episode_obstacle_collisions: self.episode_obstacle_collisions,
            routes: self
                .config
                .file
                .as_ref()
                .and_then(|_| sim::routes::save_routes(&self.world, &self.entities, self.active)),
            replay: self
                .replay_task
                .as_ref()
                .and_then(|task| sim::recorded_crowds::save_replay(&self.world, task)),
            base: self.robot_base(),
            task_index: self.task_index,
            max_steps: self
                .config
                .protocol
                .as_ref()
                .map(|_| self.episode_max_steps()),
        }
    }

    /// Restores a state saved by [`CrowdEnv::save_state`] (same configuration); returns the
    /// observation, identical to the one the saved env last returned.
    pub fn restore_state(&mut self, snap: &EnvSnapshot) -> Observation {
        let v = |a: &[[f32; 2]]| a.iter().map(|p| glam::Vec2::from_array(*p)).collect();
        let state = WorldState {
            pos: v(&snap.pos),
            vel: v(&snap.vel),
            goal: v(&snap.goal),
        };
        self.rng = EnvRng::at(snap.rng);
        self.rng_seed = snap.rng.seed;
        self.task_index = snap.task_index;
        if let Some(routes) = &snap.routes {
            // before the observation is built: radii are part of it
            let radius = self.world.resource::<WorldParams>().agent_radius;
            sim::routes::restore_routes(&mut self.world, &self.entities, routes, radius);
        }
        self.reset_to_state_with_base(&state, snap.active, snap.base);
        if let Some(steps) = snap.max_steps {
            self.world.resource_mut::<EpisodeParams>().max_steps = steps;
        }
        self.episode_collisions = snap.episode_collisions;
        self.episode_obstacle_collisions = snap.episode_obstacle_collisions;
        self.world
            .insert_resource(sim::resources::SimClock { step: snap.step });
        self.world.insert_resource(PssState {
            last_phi: snap.last_phi,
        });
        if let Some(replay) = &snap.replay {
            // slots are the recording's, not `0..active`: markers and goals from the snapshot
            let task = replay.task();
            self.world.resource_mut::<EpisodeParams>().max_steps = task.max_steps;
            self.replay_task = Some(task);
            sim::recorded_crowds::restore_replay(&mut self.world, replay);
            self.observe_schedule.run(&mut self.world);
        }
        self.world.resource::<CurrentObservation>().0
    }

    /// Takes the robot out of the crowd for a counterfactual run of the same episode without
    /// it (eval's `--counterfactual`): parks it at rest at [`PARKED_ROBOT`], as the reference
    /// parks unused pedestrian slots, and makes it inactive, so the arena no longer clamps it.
    /// There the crowd's steering and contacts skip it exactly (it lies beyond the SFM's pair
    /// cutoff, every ORCA neighbourhood and the soft-contact reach). Until the env is rebuilt
    /// it stays out: call it again after each [`CrowdEnv::restore_state`], which places the
    /// robot back on its saved position.
    pub fn park_robot(&mut self) {
        use crate::sim::components::{Active, Position, Velocity};
        self.world
            .entity_mut(self.entities.robot)
            .insert((Position(PARKED_ROBOT), Velocity(glam::Vec2::ZERO)))
            .remove::<Active>();
    }

    /// Positions, velocities and goals of every agent (robot first).
    pub fn state(&self) -> WorldState {
        sim::read_state(&self.world, &self.entities)
    }

    /// Active pedestrians this episode.
    pub fn active_count(&self) -> usize {
        self.active
    }

    /// The post-step snapshot (robot, goal, pedestrians by slot).
    pub fn snapshot(&self) -> &sim::resources::CrowdSnapshot {
        self.world.resource::<sim::resources::CrowdSnapshot>()
    }

    /// The static obstacles of a file scenario, in file order (empty for built-in scenarios).
    pub fn obstacles(&self) -> &[sim::obstacles::Obstacle] {
        self.config
            .file
            .as_ref()
            .map_or(&[], |f| f.obstacle_bodies())
    }

    /// Each pedestrian slot's own desired speed (file groups; `None`: the SFM's v0).
    pub fn ped_desired_speeds(&self) -> Vec<Option<f64>> {
        self.entities
            .peds
            .iter()
            .map(|&e| {
                self.world
                    .get::<sim::components::DesiredSpeed>(e)
                    .map(|s| s.0)
            })
            .collect()
    }

    /// The ECS world, read-only (for oracle policies and recordings).
    pub fn world(&self) -> &World {
        &self.world
    }
}
