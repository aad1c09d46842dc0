//! The info dicts of the authors' env (SPEC §5: `SocialNavWrapper`, plus the keys their PSS
//! wrappers add: `PSSSocialLocalWrapper` on episode end, `PSSSocialGlobalVecWrapper` every step),
//! with throng's r_env terms and Φ added.

use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use throng::env::StepInfo;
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

/// The reward pieces of one step.
pub struct Rewards<'a> {
    pub terms: &'a RewardTerms,
    pub beta3: f64,
    pub collision_penalty: f64,
}

/// A dict holding every per-step key, copied for each step: a copy has the final size, so the
/// `set_item`s below replace values instead of growing (and rehashing) the table 3 times
/// (callgrind: 23% fewer instructions per info dict).
pub fn info_template(py: Python<'_>) -> PyResult<Py<PyDict>> {
    let empty = PyDict::new(py);
    let r = Rewards {
        terms: &RewardTerms::default(),
        beta3: 0.0,
        collision_penalty: 0.0,
    };
    Ok(step_info(py, &empty, &StepInfo::default(), &r, false, None)?.unbind())
}

/// The step's info dict, a copy of `template` filled in; `episode_end` adds the
/// end-of-episode keys.
pub fn step_info<'py>(
    py: Python<'py>,
    template: &Bound<'py, PyDict>,
    info: &StepInfo,
    r: &Rewards<'_>,
    truncated: bool,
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
