//! The evaluation protocol (docs/reference-mode.md §12.1): for every policy × density × seed, a fresh evaluation
//! env seeded with the seed (common random numbers: every policy faces the authors' layouts),
//! then consecutive episodes with deterministic actions.

use super::counterfactual::{ImpactObserver, ImpactSink};
use super::error::EvalError;
use super::metrics::{CellMetrics, EpisodeRecord, EpisodeRecorder};
use super::policy::PolicySpec;
pub use super::step_observer::StepObserver;
use super::task_density::task_density;
use crate::env::{CrowdEnv, EnvConfig};
use crate::obs::ObsConfig;
use crate::sim::builtin_scenarios::Scenario;
use crate::sim::crowd_params::CrowdFile;
use crate::sim::kinematics::Kinematics;
use crate::sim::protocol::Protocol;
use crate::sim::recorded_crowds::TaskList;
use crate::sim::resources::WorldParams;
use crate::sim::scenario_files::ScenarioFile;
use rayon::prelude::*;
use std::sync::Arc;

/// The paper's densities (docs/reference-mode.md §12.1).
pub const PAPER_DENSITIES: [usize; 6] = [11, 13, 15, 17, 19, 21];
/// The paper's seeds, in the authors' CSV order.
pub const PAPER_SEEDS: [u64; 5] = [9, 10, 42, 123, 456];

/// What to sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepConfig {
    /// Pedestrian counts.
    pub densities: Vec<usize>,
    /// Layout seeds.
    pub seeds: Vec<u64>,
    /// Episodes per (density, seed).
    pub episodes: usize,
    /// Scenario (the paper: random).
    pub scenario: Scenario,
    /// Observation switches (the K-cap ablation).
    pub obs: ObsConfig,
    /// A scenario file, replacing `scenario`; its crowd is fixed by the file, so each
    /// "density" is only a label (the CLI passes the file's largest crowd).
    pub file: Option<Arc<ScenarioFile>>,
    /// Measure the robot's impact on the crowd against a run of each episode without the
    /// robot (`--counterfactual`; docs/evaluation.md, "Impact on humans").
    pub counterfactual: bool,
    /// The robot's base (`--kinematics`); `None`: the scenario's own (a file's
    /// `[robot] kinematics`, else the paper's holonomic robot).
    pub kinematics: Option<Kinematics>,
    /// A pedestrian parameter set for a built-in scenario's crowd (`--crowd`); `None`: the
    /// paper's constants.
    pub crowd: Option<CrowdFile>,
    /// A replay scenario's explicit episodes (`--tasks`; docs/evaluation.md, "Task lists"):
    /// every cell runs them in file order; `None`: the task rule draws them.
    pub tasks: Option<Arc<TaskList>>,
    /// The rules episodes are judged by (`--protocol`; docs/evaluation.md, "Protocol
    /// profiles"); `None`: the paper's.
    pub protocol: Option<Arc<Protocol>>,
}

impl Default for SweepConfig {
    fn default() -> Self {
        Self {
            densities: PAPER_DENSITIES.to_vec(),
            seeds: PAPER_SEEDS.to_vec(),
            episodes: 100,
            scenario: Scenario::Random,
            obs: ObsConfig::default(),
            file: None,
            counterfactual: false,
            kinematics: None,
            crowd: None,
            tasks: None,
            protocol: None,
        }
    }
}

impl SweepConfig {
    /// Checks the sweep before any work starts.
    ///
    /// # Errors
    /// Empty lists, zero episodes, or a density the environment rejects.
    pub fn validate(&self) -> Result<(), EvalError> {
        if self.densities.is_empty() {
            return Err(EvalError::NoDensities);
        }
        if self.seeds.is_empty() {
            return Err(EvalError::NoSeeds);
        }
        if self.episodes == 0 {
            return Err(EvalError::NoEpisodes);
        }
        if let (Some(_), Some(f)) = (&self.crowd, &self.file) {
            return Err(EvalError::CrowdWithFile {
                file: f.name.clone(),
            });
        }
        if let Some(t) = &self.tasks
            && self.episodes > t.len()
        {
            return Err(EvalError::EpisodesBeyondTasks {
                episodes: self.episodes,
                tasks: t.len(),
                path: t.path.clone(),
            });
        }
        for &n in &self.densities {
            self.env_config(n)
                .validate()
                .map_err(|cause| EvalError::Env { density: n, cause })?;
        }
        Ok(())
    }

    /// The evaluation env at density `n` (a scenario file's own crowd when one is set).
    pub fn env_config(&self, n: usize) -> EnvConfig {
        let base = match &self.file {
            Some(f) => EnvConfig::from_file(f.clone()),
            None => EnvConfig::evaluation(self.scenario, n),
        };
        EnvConfig {
            obs: self.obs_config(),
            kinematics: self.kinematics.unwrap_or(base.kinematics),
            ..base
        }
        .with_crowd(self.crowd.as_ref().map(|c| Arc::clone(&c.params)))
        .with_tasks(self.tasks.clone())
        .with_protocol(self.protocol.clone())
    }

    /// The observation switches of its envs: [`SweepConfig::obs`] with the scenario file's
    /// lidar, which is the file's setting and never a flag.
    pub fn obs_config(&self) -> ObsConfig {
        ObsConfig {
            lidar: self.file.as_ref().and_then(|f| f.lidar),
            ..self.obs
        }
    }

    /// The observation frame of a run of `specs`: `given` (a flag), else the frame the first
    /// learned policy was trained on, else the paper's. [`SweepConfig::check_policy`] then
    /// refuses any policy of another frame.
    pub fn frame_of(
        given: Option<crate::obs::ObsFrame>,
        specs: &[Box<dyn PolicySpec>],
    ) -> crate::obs::ObsFrame {
        given
            .or_else(|| specs.iter().find_map(|s| s.obs_frame()))
            .unwrap_or_default()
    }

    /// Checks that `spec` reads the observation this sweep's env gives.
    ///
    /// # Errors
    /// [`EvalError::Kinematics`]: a checkpoint of another robot base;
    /// [`EvalError::ObsFrame`]: a checkpoint of another observation frame;
    /// [`EvalError::ObsDim`]: e.g. a 115-input checkpoint on a scenario with a lidar;
    /// [`EvalError::LidarRange`]: a lidar checkpoint that records its range on a lidar of another
    /// range (the same rays at another scale).
    pub fn check_policy(&self, spec: &dyn PolicySpec) -> Result<(), EvalError> {
        if let Some(own) = spec.model_seeds()
            && let Some(&seed) = self.seeds.iter().find(|s| !own.contains(s))
        {
            return Err(EvalError::SeedWithoutModel {
                agent: spec.name().to_string(),
                seed,
                have: own.iter().map(u64::to_string).collect::<Vec<_>>().join(","),
            });
        }
        let env = self.env_config(self.densities.first().copied().unwrap_or(0));
        if let Some(policy) = spec.kinematics()
            && policy != env.kinematics.kind()
        {
            return Err(EvalError::Kinematics {
                agent: spec.name().to_string(),
                policy,
                env: env.kinematics.kind(),
                scenario: self.scenario_name().to_string(),
            });
        }
        if let Some(policy) = spec.obs_frame()
            && policy != self.obs.frame
        {
            return Err(EvalError::ObsFrame {
                agent: spec.name().to_string(),
                policy,
                env: self.obs.frame,
            });
        }
        let obs = self.obs_config();
        let env_dim = env.obs_dim();
        match spec.obs_dim() {
            Some(policy_dim) if policy_dim != env_dim => {
                return Err(EvalError::ObsDim {
                    agent: spec.name().to_string(),
                    policy_dim,
                    env_dim,
                    base: env_dim - obs.obs_dim(),
                    scenario: self.scenario_name().to_string(),
                });
            }
            _ => {}
        }
        match (spec.lidar_range_m(), obs.lidar) {
            (Some(policy_range), Some(lidar)) if policy_range != lidar.range => {
                Err(EvalError::LidarRange {
                    agent: spec.name().to_string(),
                    rays: lidar.rays,
                    policy_range,
                    env_range: lidar.range,
                    scenario: self.scenario_name().to_string(),
                })
            }
            _ => Ok(()),
        }
    }

    /// The scenario's name for CSVs: the file's `name`, or the built-in scenario's.
    pub fn scenario_name(&self) -> &str {
        self.file
            .as_ref()
            .map_or(self.scenario.name(), |f| f.name.as_str())
    }
}

/// The episodes of one (policy, density, seed) cell and their CSV row.
#[derive(Clone, Debug)]
pub struct CellResult {
    /// Agent name.
    pub agent: String,
    /// Pedestrians.
    pub density: usize,
    /// Layout seed.
    pub seed: u64,
    /// Per-episode records.
    pub episodes: Vec<EpisodeRecord>,
    /// The pooled row.
    pub metrics: CellMetrics,
}

/// Runs `episodes` consecutive episodes of `spec` in `env` (already seeded), calling
/// `observer(episode)` for the episodes it wants to watch.
pub fn run_episodes(
    spec: &dyn PolicySpec,
    env: &mut CrowdEnv,
    episodes: usize,
    mut observer: impl FnMut(usize) -> Option<Box<dyn StepObserver>>,
    progress: &(dyn Fn() + Sync),
) -> Vec<EpisodeRecord> {
    let mut policy = spec.build_for_seed(env.layout_seed());
    // a learned policy (it has a training frame) acts in its observation's frame
    let learned = spec.obs_frame().is_some();
    let mut out = Vec::with_capacity(episodes);
    for e in 0..episodes {
        let mut obs = env.reset(None);
        policy.reset();
        let mut watch = observer(e);
        if let Some(w) = watch.as_mut() {
            w.on_reset(env);
        }
        let s = env.snapshot();
        let params = env
            .world()
            .get_resource::<WorldParams>()
            .cloned()
            .unwrap_or_default();
        let mut rec = EpisodeRecorder::new(e, s.robot_pos, s.goal)
            .with_crowd(s, &params)
            .with_task_density(task_density(env));
        loop {
            let action = policy.act(env, &obs);
            if let Some(w) = watch.as_mut() {
                w.on_action(env, policy.as_ref(), &action);
            }
            // NOTE: a learned policy acts in the frame it observes; an oracle in the world.
            let step = if learned {
                env.step(&action)
            } else {
                env.step_world(&action)
            };
            let robot = env.snapshot().robot_pos;
            rec.record(&action, &step, robot);
            rec.record_base(&step, env.robot_base());
            rec.record_crowd(env.snapshot());
            rec.observe_crowd(env.snapshot());
            if let Some(w) = watch.as_mut() {
                w.on_step(env, &action, &step);
            }
            obs = step.obs;
            if step.done() {
                break;
            }
        }
        let record = rec.finish();
        if let Some(w) = watch.as_mut() {
            w.on_end(env, &record);
        }
        out.push(record);
        progress();
    }
    out
}

/// Runs one cell.
///
/// # Errors
/// The environment rejects the density.
pub fn run_cell(
    spec: &dyn PolicySpec,
    cfg: &SweepConfig,
    density: usize,
    seed: u64,
    progress: &(dyn Fn() + Sync),
) -> Result<CellResult, EvalError> {
    let mut env = CrowdEnv::new(cfg.env_config(density), seed)
        .map_err(|cause| EvalError::Env { density, cause })?;
    let sink = ImpactSink::default();
    let mut episodes = run_episodes(
        spec,
        &mut env,
        cfg.episodes,
        |e| {
            cfg.counterfactual
                .then(|| Box::new(ImpactObserver::new(e, sink.clone())) as Box<dyn StepObserver>)
        },
        progress,
    );
    for (e, impact) in sink.take() {
        episodes[e].social.impact = impact;
    }
    Ok(CellResult {
        agent: spec.name().to_string(),
        density,
        seed,
        metrics: CellMetrics::from_episodes(&episodes),
        episodes,
    })
}

/// Runs every cell in parallel; the result order (policy, density, seed as given) and every
/// number are independent of the thread count. `progress` is called once per episode.
///
/// # Errors
/// Invalid sweep, or no policies.
pub fn run_sweep(
    specs: &[Box<dyn PolicySpec>],
    cfg: &SweepConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<CellResult>, EvalError> {
    if specs.is_empty() {
        return Err(EvalError::NoPolicies);
    }
    cfg.validate()?;
    for spec in specs {
        cfg.check_policy(spec.as_ref())?;
    }
    let cells = sweep_cells(cfg, specs.len());
    cells
        .par_iter()
        .map(|&(p, n, s)| run_cell(specs[p].as_ref(), cfg, n, s, progress))
        .collect()
}

/// Every (policy index, density, layout seed) cell of a sweep of `n_policies` policies, in the
/// order the CSVs list them: policy, then density, then seed.
pub(crate) fn sweep_cells(cfg: &SweepConfig, n_policies: usize) -> Vec<(usize, usize, u64)> {
    (0..n_policies)
        .flat_map(|p| {
            cfg.densities
                .iter()
                .flat_map(move |&n| cfg.seeds.iter().map(move |&s| (p, n, s)))
        })
        .collect()
}
