//! The info dicts of the authors' env (docs/reference-mode.md §5: `SocialNavWrapper`, plus the keys their PSS
//! wrappers add: `PSSSocialLocalWrapper` on episode end, `PSSSocialGlobalVecWrapper` every step),
//! with throng's r_env terms and Φ added, and for scenario files the robot's obstacle contacts.

use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use throng::env::{EnvConfig, StepInfo};
use throng::reward::RewardTerms;

/// What `PSSSocialLocalWrapper` accumulates over an episode.
#[derive(Clone, Copy, Debug, Default)]
pub struct EpisodeStats {
    /// Σ r_env (the local wrapper sums the base env's reward).
    ret_env: f64,
    freezing_steps: u32,
    goal_step: Option<u32>,
}

impl EpisodeStats {
    pub fn update(&mut self, info: &StepInfo, terms: &RewardTerms) {
        self.ret_env += terms.extrinsic.total;
        self.freezing_steps += u32::from(info.freezing);
        if info.goal_reached && self.goal_step.is_none() {
            self.goal_step = Some(info.episode_steps);
        }
    }
}

/// Reset info of the authors' env; `scenario` is the file's `name` for a scenario file.
pub fn reset_info<'py>(
    py: Python<'py>,
    cfg: &EnvConfig,
    active: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("scenario", cfg.scenario_name())?;
    d.set_item("active_npc_count", active)?;
    Ok(d)
}

/// The reward pieces of one step.
struct Rewards<'a> {
    terms: &'a RewardTerms,
    beta3: f64,
    collision_penalty: f64,
}

/// Dicts holding every per-step key, copied for each step: a copy has the final size, so the
/// `set_item`s below replace values instead of growing (and rehashing) the table 3 times
/// (callgrind: 23% fewer instructions per info dict). Scenario files have the obstacle keys too.
pub struct InfoTemplates {
    builtin: Py<PyDict>,
    file: Py<PyDict>,
}

impl InfoTemplates {
    pub fn new(py: Python<'_>) -> PyResult<Self> {
        let r = Rewards {
            terms: &RewardTerms::default(),
            beta3: 0.0,
            collision_penalty: 0.0,
        };
        let template = |obstacles| {
            let empty = PyDict::new(py);
            step_info(py, &empty, &StepInfo::default(), &r, false, obstacles, None)
                .map(Bound::unbind)
        };
        Ok(Self {
            builtin: template(false)?,
            file: template(true)?,
        })
    }
}

/// One env's side of its info dicts: what its episode has accumulated so far, and what its
/// config adds. Shared by the Gymnasium env and every env of the VecEnv.
#[derive(Clone, Debug)]
pub struct EnvInfo {
    stats: EpisodeStats,
    collision_penalty: f64,
    obstacles: bool,
}

impl EnvInfo {
    pub fn new(cfg: &EnvConfig) -> Self {
        Self {
            stats: EpisodeStats::default(),
            collision_penalty: cfg.reward.collision_penalty,
            obstacles: cfg.file.is_some(),
        }
    }

    /// Forgets the episode so far (a reset).
    pub fn restart(&mut self) {
        self.stats = EpisodeStats::default();
    }

    /// The info dict of a step; at the episode's end it holds the end-of-episode keys and the
    /// accumulated stats restart.
    pub fn step<'py>(
        &mut self,
        py: Python<'py>,
        templates: &InfoTemplates,
        info: &StepInfo,
        terms: &RewardTerms,
        beta3: f64,
        truncated: bool,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.stats.update(info, terms);
        let r = Rewards {
            terms,
            beta3,
            collision_penalty: self.collision_penalty,
        };
        let template = if self.obstacles {
            &templates.file
        } else {
            &templates.builtin
        };
        // NOTE: `goal_reached` is the env's termination flag.
        let done = info.goal_reached || truncated;
        let end = done.then_some(&self.stats);
        let d = step_info(
            py,
            template.bind(py),
            info,
            &r,
            truncated,
            self.obstacles,
            end,
        )?;
        if done {
            self.restart();
        }
        Ok(d)
    }
}

/// The step's info dict, a copy of `template` filled in; `obstacles` adds the scenario-file
/// keys, `episode_end` the end-of-episode keys.
fn step_info<'py>(
    py: Python<'py>,
    template: &Bound<'py, PyDict>,
    info: &StepInfo,
    r: &Rewards<'_>,
    truncated: bool,
    obstacles: bool,
    episode_end: Option<&EpisodeStats>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = template.copy()?;
    let x = &r.terms.extrinsic;
    d.set_item(intern!(py, "collisions"), info.collisions)?;
    // The reference's intrusion branch can never fire (its threshold is the contact distance).
    d.set_item(intern!(py, "intrusions"), 0)?;
    d.set_item(intern!(py, "goal_reached"), info.goal_reached)?;
    d.set_item(intern!(py, "freezing"), info.freezing)?;
    d.set_item(intern!(py, "ego_velocity"), f64::from(info.speed))?;
    d.set_item(intern!(py, "min_dist_to_npc"), f64::from(info.min_dist))?;
    d.set_item(intern!(py, "dist_to_goal"), f64::from(info.dist_to_goal))?;
    d.set_item(intern!(py, "active_npc_count"), info.active_count)?;
    d.set_item(intern!(py, "TimeLimit.truncated"), truncated)?;
    d.set_item(intern!(py, "episode_collisions"), info.episode_collisions)?;
    d.set_item(intern!(py, "episode_intrusions"), 0)?;
    d.set_item(intern!(py, "episode_steps"), info.episode_steps)?;
    d.set_item(intern!(py, "r_ext"), x.total)?;
    d.set_item(intern!(py, "r_int"), r.beta3 * r.terms.r_pss)?;
    d.set_item(intern!(py, "r_pss"), r.terms.r_pss)?;
    d.set_item(intern!(py, "beta3"), r.beta3)?;
    d.set_item(
        intern!(py, "r_cost"),
        r.collision_penalty * r.terms.collisions as f64,
    )?;
    d.set_item(intern!(py, "r_env_time"), x.time)?;
    d.set_item(intern!(py, "r_env_distance"), x.distance)?;
    d.set_item(intern!(py, "r_env_goal"), x.goal)?;
    d.set_item(intern!(py, "r_env_collision"), x.collision)?;
    d.set_item(intern!(py, "phi"), f64::from(r.terms.potential.phi))?;
    if obstacles {
        d.set_item(intern!(py, "obstacle_collisions"), info.obstacle_collisions)?;
        d.set_item(
            intern!(py, "min_obstacle_clearance"),
            f64::from(info.min_obstacle_clearance),
        )?;
        d.set_item(
            intern!(py, "episode_obstacle_collisions"),
            info.episode_obstacle_collisions,
        )?;
    }
    if let Some(s) = episode_end {
        let steps = info.episode_steps;
        d.set_item(intern!(py, "episode_freezing_steps"), s.freezing_steps)?;
        d.set_item(
            intern!(py, "freezing_rate"),
            f64::from(s.freezing_steps) / f64::from(steps.max(1)),
        )?;
        d.set_item(
            intern!(py, "time_to_goal"),
            s.goal_step.map_or(-1, i64::from),
        )?;
        // As the authors' local wrapper: "r" is Σ r_env and "t" the step count (not seconds).
        let ep = PyDict::new(py);
        ep.set_item(intern!(py, "r"), s.ret_env)?;
        ep.set_item(intern!(py, "l"), steps)?;
        ep.set_item(intern!(py, "t"), steps)?;
        d.set_item(intern!(py, "episode"), ep)?;
    }
    Ok(d)
}
