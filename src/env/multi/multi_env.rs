//! [`MultiCrowdEnv`]: K robots (1 ≤ K ≤ 8) in one crowd world.
//!
//! One robot (K = 1) is the single env itself: reset and step go straight to [`CrowdEnv`], so
//! its episodes are bit-identical to today's. For K ≥ 2 one step runs, in order:
//! 1. the actions are checked ([`check_robot_actions`]): each robot still in the episode
//!    exactly once;
//! 2. robot 0's command goes in as the single robot's, robots 1..K's native actions onto their
//!    bodies (a parked robot gets none);
//! 3. the world's step schedule runs once: the pedestrians steer around every active robot,
//!    soft contacts act between all bodies, the arena clamps every active robot;
//! 4. each robot still in the episode gets its contacts, status, observation and reward on
//!    its own view ([`robot_view`], [`robot_outcome`]);
//! 5. the robots that terminated or were truncated are parked (out of the crowd's reach,
//!    never observed, never touched), and the episode is over when every robot is.

use super::robot_actions::check_robot_actions;
use super::robot_step::{MultiStep, RobotStep};
use super::robot_view::{RobotBody, robot_outcome, robot_view};
use crate::env::config::EnvConfig;
use crate::env::episode::{Step, StepInfo};
use crate::env::error::EnvError;
use crate::env::single::{CrowdEnv, native_action};
use crate::obs::{ObsConfig, Observation};
use crate::reward::{PssState, RewardConfig};
use crate::sim::builtin_scenarios::parking_spot;
use crate::sim::components::{Active, NativeAction, Position, Radius, Velocity};
use crate::sim::fleet::{
    self, FleetBody, FleetSamplingFailure, MAX_ROBOTS, RobotTask, contacts_of_robot, park_body,
    parked_robot_spot, place_body, sample_file_fleet, split_robot_tasks,
};
use crate::sim::math::norm_f32;
use crate::sim::protocol::ProtocolRules;
use crate::sim::resources::{
    CrowdSnapshot, EpisodeParams, EpisodeStatus, RobotCommand, SimClock, WorldParams,
};
use bevy_ecs::prelude::*;

/// Several robots in one crowd (docs/multi-robot.md).
pub struct MultiCrowdEnv {
    env: CrowdEnv,
    robots: usize,
    /// The K ≥ 2 path (false: K = 1, the single env itself).
    fleet_path: bool,
    fleet: Vec<FleetBody>,
    /// Robots still in the episode.
    live: Vec<bool>,
    /// Each robot's Φ of its previous step.
    pss: Vec<PssState>,
    /// Σ pedestrian contacts per robot this episode.
    episode_collisions: Vec<usize>,
    /// Σ robot contacts per robot this episode.
    episode_robot_collisions: Vec<usize>,
    /// Σ obstacle contacts per robot this episode (scenario files).
    episode_obstacle_collisions: Vec<usize>,
}

impl MultiCrowdEnv {
    /// Builds a world for `robots` robots; its layout stream is seeded with `seed`.
    ///
    /// # Errors
    /// `robots` outside 1..=8 ([`EnvError::RobotCount`]); for K ≥ 2 a configuration several
    /// robots do not support yet ([`EnvError::RobotsUnsupported`]: a scenario file, a robot
    /// base other than the holonomic one, a lidar, the ego frame); the configuration is invalid.
    pub fn new(config: EnvConfig, robots: usize, seed: u64) -> Result<Self, EnvError> {
        if robots == 0 || robots > MAX_ROBOTS {
            return Err(EnvError::RobotCount {
                robots,
                max: MAX_ROBOTS,
            });
        }
        if robots > 1 {
            let unsupported = |what| EnvError::RobotsUnsupported { robots, what };
            if let Some(file) = &config.file {
                if file.replay.is_some() {
                    return Err(unsupported(
                        "a built-in scenario or a scenario file with pedestrian groups, not a recorded crowd's replay",
                    ));
                }
                check_fleet_fits(file, robots)?;
            }
            if !config.kinematics.is_holonomic() {
                return Err(unsupported("the holonomic robot base"));
            }
            if config.obs.lidar.is_some() {
                return Err(unsupported("an observation without a lidar"));
            }
            // NOTE: an ego-frame robot acts in its own goal frame (CrowdEnv::step); the fleet's
            // step applies world-frame forces.
            if config.obs.frame != crate::obs::ObsFrame::Paper {
                return Err(unsupported(
                    "the paper's observation frame (not the ego frame)",
                ));
            }
        }
        let mut env = CrowdEnv::new(config, seed)?;
        let n_slots = env.config.n_slots;
        let fleet = fleet::spawn_fleet(&mut env.world, n_slots, robots);
        Ok(Self {
            env,
            robots,
            fleet_path: robots > 1,
            fleet,
            live: vec![false; robots],
            pss: vec![PssState::default(); robots],
            episode_collisions: vec![0; robots],
            episode_robot_collisions: vec![0; robots],
            episode_obstacle_collisions: vec![0; robots],
        })
    }

    /// K.
    pub fn robots(&self) -> usize {
        self.robots
    }

    /// Length of each robot's observation (the single env's for K = 1; 115 for K ≥ 2).
    pub fn obs_dim(&self) -> usize {
        self.env.obs_dim()
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        self.env.config()
    }

    /// Which robots are still in the episode.
    pub fn live(&self) -> &[bool] {
        &self.live
    }

    /// The world underneath (read-only: for oracle policies and recordings).
    pub fn world(&self) -> &World {
        self.env.world()
    }

    /// The single env underneath (robot 0's: its snapshot, obstacles, state).
    pub fn single(&self) -> &CrowdEnv {
        &self.env
    }

    /// Starts an episode; returns every robot's first observation, by robot. `Some(seed)`
    /// reseeds the layout stream first; `None` continues it.
    pub fn reset(&mut self, seed: Option<u64>) -> Vec<Observation> {
        self.live = vec![true; self.robots];
        self.pss = vec![PssState::default(); self.robots];
        self.episode_collisions = vec![0; self.robots];
        self.episode_robot_collisions = vec![0; self.robots];
        self.episode_obstacle_collisions = vec![0; self.robots];
        if !self.fleet_path {
            return vec![self.env.reset(seed)];
        }
        self.reset_fleet(seed);
        let bodies = self.live_bodies();
        let crowd = self.env.snapshot().clone();
        let obs_cfg = *self.env.world.resource::<ObsConfig>();
        bodies
            .iter()
            .map(|me| crate::obs::observe(&robot_view(&crowd, me, &bodies), &obs_cfg))
            .collect()
    }

    /// A scenario file's layout of K ≥ 2 robots: the file's own layout (robot 0 and the
    /// pedestrians, drawn as for one robot), then robots 1..K by their `[[robots]]` rules
    /// ([`sample_file_fleet`]), the whole drawn again when a robot finds no place (the
    /// load-time trial's layout after `max_sampling_tries` misses), the parking spots, the
    /// pedestrians' routes.
    fn reset_file_fleet(&mut self, file: &crate::sim::scenario_files::ScenarioFile) {
        let env = &mut self.env;
        let n_slots = env.config.n_slots;
        let mut drawn = None;
        for _ in 0..file.max_sampling_tries {
            let fl = crate::sim::sample_file_placement(file, &mut env.rng);
            if let Ok(tasks) = sample_file_fleet(file, &fl, self.robots, &mut env.rng) {
                drawn = Some((fl, tasks));
                break;
            }
        }
        let (fl, tasks) = drawn.unwrap_or_else(|| {
            eprintln!(
                "warning: {}: no layout placed every robot in {} draws; using the load-time trial layout",
                file.path.display(),
                file.max_sampling_tries
            );
            trial_fleet(file, self.robots)
                .expect("invariant: MultiCrowdEnv::new found a trial layout for every robot")
        });
        let active = fl.layout.ped_pos.len();
        let parked: Vec<_> = (active..n_slots)
            .map(|slot| parking_spot(slot, &mut env.rng))
            .collect();
        env.world.entity_mut(env.entities.robot).insert(Active);
        crate::sim::apply_placement(&mut env.world, &env.entities, &fl.layout, &parked);
        env.apply_time_limit(
            env.config.max_steps,
            fl.layout.robot_pos,
            fl.layout.robot_goal,
        );
        let radius = env.world.resource::<WorldParams>().agent_radius;
        crate::sim::routes::apply_routes(&mut env.world, &env.entities, &fl, radius);
        for (f, (task, r)) in self.fleet.iter().zip(&tasks) {
            place_body(&mut env.world, f.body, f.goal, (task.start, task.goal), *r);
        }
        env.start_episode(active);
    }

    /// The layout of K ≥ 2 robots, as [`CrowdEnv::reset`] draws one robot's: the active count,
    /// the scenario drawn for the pedestrians and K − 1 more agents (the last of them robots
    /// 1..K: [`split_robot_tasks`]), the parking spots.
    fn reset_fleet(&mut self, seed: Option<u64>) {
        let env = &mut self.env;
        if let Some(seed) = seed {
            env.rng = crate::sim::rng::EnvRng::new(env.config.rng, seed);
            env.rng_seed = seed;
            env.task_index = 0;
        }
        if let Some(file) = env.config.file.clone() {
            self.reset_file_fleet(&file);
            return;
        }
        let env = &mut self.env;
        let n_slots = env.config.n_slots;
        let active = env.draw_active_count();
        let drawn = env
            .config
            .scenario
            .placement(active + self.robots - 1, &mut env.rng);
        let (layout, tasks) = split_robot_tasks(drawn, self.robots);
        let parked: Vec<_> = (active..n_slots)
            .map(|slot| parking_spot(slot, &mut env.rng))
            .collect();
        env.world.entity_mut(env.entities.robot).insert(Active);
        crate::sim::apply_placement(&mut env.world, &env.entities, &layout, &parked);
        env.apply_time_limit(env.config.max_steps, tasks[0].start, tasks[0].goal);
        let radius = env.world.resource::<WorldParams>().agent_radius;
        for (f, task) in self.fleet.iter().zip(&tasks[1..]) {
            place_body(
                &mut env.world,
                f.body,
                f.goal,
                (task.start, task.goal),
                radius,
            );
        }
        env.start_episode(active);
    }

    /// Steps every robot still in the episode with its policy action in [−1, 1]⁵, given as
    /// (robot index, action) pairs in any order. Does not auto-reset.
    ///
    /// # Errors
    /// [`EnvError::EpisodeOver`] after every robot has finished; [`EnvError::BadRobotAction`]
    /// when the actions miss a robot still in the episode, or name a finished or unknown one,
    /// or one twice. Nothing moves then.
    pub fn step(&mut self, actions: &[(usize, [f32; 5])]) -> Result<MultiStep, EnvError> {
        if !self.live.iter().any(|l| *l) {
            return Err(EnvError::EpisodeOver);
        }
        let actions = check_robot_actions(&self.live, actions)?;
        if !self.fleet_path {
            let step = self
                .env
                .step(&actions[0].expect("invariant: robot 0 is live"));
            return Ok(self.single_robot_step(step));
        }
        let command = match actions[0] {
            Some(a) => self.env.world_command(&a),
            None => RobotCommand::default(),
        };
        self.env.world.insert_resource(command);
        for (f, action) in self.fleet.iter().zip(&actions[1..]) {
            let native = action.map_or([0.0; 5], |a| native_action(&a));
            if let Some(mut n) = self.env.world.get_mut::<NativeAction>(f.body) {
                n.0 = native;
            }
        }
        self.env.step_schedule.run(&mut self.env.world);
        let out = self.robot_steps();
        for r in out.iter().filter(|r| r.done()) {
            self.live[r.robot] = false;
            self.park(r.robot);
        }
        Ok(MultiStep {
            robots: out,
            all_done: !self.live.iter().any(|l| *l),
        })
    }

    fn single_robot_step(&mut self, step: Step) -> MultiStep {
        let done = step.done();
        self.live[0] = !done;
        self.episode_collisions[0] = step.info.episode_collisions;
        MultiStep {
            robots: vec![RobotStep {
                robot: 0,
                pos: self.env.snapshot().robot_pos,
                step,
                robot_collisions: 0,
                touching_robots: Vec::new(),
                min_robot_dist: f32::INFINITY,
                episode_robot_collisions: 0,
            }],
            all_done: done,
        }
    }

    /// Every live robot's step on the post-step state (stage 4 of the module docs).
    fn robot_steps(&mut self) -> Vec<RobotStep> {
        let world = &self.env.world;
        let crowd: CrowdSnapshot = world.resource::<CrowdSnapshot>().clone();
        let params = world.resource::<EpisodeParams>().clone();
        let rules = world.get_resource::<ProtocolRules>().copied();
        let obs_cfg = *world.resource::<ObsConfig>();
        let reward_cfg: RewardConfig = world.resource::<RewardConfig>().clone();
        let step_no = world.resource::<SimClock>().step;
        let peds: Vec<(usize, glam::Vec2, f32)> = (0..crowd.ped_pos.len())
            .filter(|&slot| crowd.ped_active[slot])
            .map(|slot| {
                let r = world
                    .get::<Radius>(self.env.entities.peds[slot])
                    .map_or(0.15, |r| r.0);
                (slot, crowd.ped_pos[slot], r)
            })
            .collect();
        let bodies = self.live_bodies();
        let robots: Vec<_> = bodies.iter().map(|b| (b.index, b.pos, b.radius)).collect();
        let within = rules.and_then(|r| r.collision_distance);
        let collision_ends = rules.is_some_and(|r| r.collision_ends_episode);
        let mut out = Vec::with_capacity(bodies.len());
        for me in &bodies {
            let k = me.index;
            let contacts = contacts_of_robot(k, me.pos, me.radius, &peds, &robots, within);
            let (obstacle_collisions, min_obstacle_clearance) =
                self.env
                    .obstacles()
                    .iter()
                    .fold((0, f32::INFINITY), |(n, m), o| {
                        let c = o.clearance(me.pos, me.radius);
                        (n + usize::from(c < 0.0), m.min(c))
                    });
            self.episode_obstacle_collisions[k] += obstacle_collisions;
            let dist = norm_f32(me.goal - me.pos);
            let terminated = dist < params.goal_tolerance;
            let collided =
                !terminated && contacts.pedestrians + contacts.robots > 0 && collision_ends;
            let status = EpisodeStatus {
                terminated,
                truncated: (step_no >= params.max_steps || collided) && !terminated,
                dist_to_goal: dist,
                freezing: norm_f32(me.vel) < params.freeze_speed && dist > params.goal_tolerance,
                collided,
            };
            let view = robot_view(&crowd, me, &bodies);
            let (obs, reward) = robot_outcome(
                &view,
                status,
                &contacts,
                &obs_cfg,
                &reward_cfg,
                &mut self.pss[k],
            );
            self.episode_collisions[k] += contacts.pedestrians;
            self.episode_robot_collisions[k] += contacts.robots;
            let info = StepInfo {
                collisions: contacts.pedestrians,
                touching: contacts.touching.clone(),
                goal_reached: terminated,
                freezing: status.freezing,
                speed: norm_f32(me.vel),
                min_dist: contacts.min_dist,
                dist_to_goal: dist,
                active_count: self.env.active,
                episode_collisions: self.episode_collisions[k],
                episode_steps: step_no,
                obstacle_collisions,
                min_obstacle_clearance,
                episode_obstacle_collisions: self.episode_obstacle_collisions[k],
                collision_ended: collided,
            };
            out.push(RobotStep {
                robot: k,
                pos: me.pos,
                step: Step {
                    obs,
                    reward,
                    terminated,
                    truncated: status.truncated,
                    info,
                },
                robot_collisions: contacts.robots,
                touching_robots: contacts.touching_robots,
                min_robot_dist: contacts.min_robot_dist,
                episode_robot_collisions: self.episode_robot_collisions[k],
            });
        }
        out
    }

    /// What robot `k` observes now ([`robot_view`]: the crowd, then the other robots still
    /// in the episode), for oracle policies that read the world as the robot they drive.
    pub fn view(&self, k: usize) -> CrowdSnapshot {
        let crowd = self.env.snapshot();
        robot_view(crowd, &self.body(k), &self.live_bodies())
    }

    /// The bodies of the robots still in the episode, by index.
    fn live_bodies(&self) -> Vec<RobotBody> {
        (0..self.robots)
            .filter(|&k| self.live[k])
            .map(|k| self.body(k))
            .collect()
    }

    /// Robot `k`'s body as it is now (a finished robot's at its parking spot).
    pub fn body(&self, k: usize) -> RobotBody {
        let world = &self.env.world;
        let (e, g) = self.entities_of(k);
        let pos = world.get::<Position>(e).map_or(glam::Vec2::NAN, |p| p.0);
        let goal = world.get::<Position>(g).map_or(pos, |p| p.0);
        RobotBody {
            index: k,
            pos,
            vel: world.get::<Velocity>(e).map_or(glam::Vec2::NAN, |v| v.0),
            goal,
            radius: world.get::<Radius>(e).map_or(0.15, |r| r.0),
        }
    }

    /// Robot `k`'s body and goal entities.
    fn entities_of(&self, k: usize) -> (Entity, Entity) {
        match k {
            0 => (self.env.entities.robot, self.env.entities.robot_goal),
            _ => (self.fleet[k - 1].body, self.fleet[k - 1].goal),
        }
    }

    /// Parks robot `k` (stage 5 of the module docs).
    fn park(&mut self, k: usize) {
        let (e, _) = self.entities_of(k);
        // robot 0's spot is the single env's PARKED_ROBOT
        park_body(&mut self.env.world, e, parked_robot_spot(k));
        if k == 0 {
            self.env.world.insert_resource(RobotCommand::default());
        }
    }
}

/// A layout of the file's robot, pedestrians and robots 1..K from the load-time trial stream
/// (`FastRng(t)`, t < max_sampling_tries), or the robot that never found a place.
fn trial_fleet(
    file: &crate::sim::scenario_files::ScenarioFile,
    robots: usize,
) -> Result<
    (
        crate::sim::scenario_files::FilePlacement,
        Vec<(RobotTask, f32)>,
    ),
    FleetSamplingFailure,
> {
    let mut last = FleetSamplingFailure {
        robot: 1,
        what: "start",
    };
    for t in 0..file.max_sampling_tries.max(1) {
        let mut rng = crate::sim::rng::FastRng::new(t as u64);
        let Ok(fl) = crate::sim::scenario_files::sample_placement(file, &mut rng) else {
            continue;
        };
        match sample_file_fleet(file, &fl, robots, &mut rng) {
            Ok(tasks) => return Ok((fl, tasks)),
            Err(e) => last = e,
        }
    }
    Err(last)
}

/// Whether a scenario file's `[[robots]]` rules place `robots` robots in some trial layout.
fn check_fleet_fits(
    file: &crate::sim::scenario_files::ScenarioFile,
    robots: usize,
) -> Result<(), EnvError> {
    trial_fleet(file, robots)
        .map(|_| ())
        .map_err(|e| EnvError::RobotsDoNotFit {
            file: file.name.clone(),
            robots,
            robot: e.robot,
            what: e.what,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::builtin_scenarios::Scenario;

    /// The K ≥ 2 path with one robot must be the single env step for step: the views,
    /// contacts, statuses and rewards it computes outside the world's systems are theirs.
    #[test]
    fn the_fleet_path_with_one_robot_is_the_single_env() {
        for (scenario, n) in [
            (Scenario::Random, 11),
            (Scenario::Circle, 7),
            (Scenario::Corridor, 5),
        ] {
            let config = EnvConfig::evaluation(scenario, n);
            let mut single = CrowdEnv::new(config.clone(), 3).expect("valid");
            let mut multi = MultiCrowdEnv::new(config, 1, 3).expect("valid");
            multi.fleet_path = true;
            for episode in 0..3u64 {
                let seed = (episode == 0).then_some(11);
                let first = multi.reset(seed);
                assert_eq!(
                    first,
                    vec![single.reset(seed)],
                    "{scenario} reset {episode}"
                );
                for t in 0..120usize {
                    let a: [f32; 5] =
                        std::array::from_fn(|i| ((t * 5 + i * 3) % 9) as f32 / 4.0 - 1.0);
                    let want = single.step(&a);
                    let got = multi.step(&[(0, a)]).expect("robot 0 is live");
                    assert_eq!(got.robots.len(), 1);
                    assert_eq!(got.robots[0].step, want, "{scenario} e{episode} t{t}");
                    assert_eq!(got.all_done, want.done());
                    if want.done() {
                        break;
                    }
                }
            }
        }
    }
}
