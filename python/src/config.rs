//! Python keyword arguments → `EnvConfig`s. Every rejection is a `ValueError` whose message names
//! the bad value and the fix (most come from `EnvError` itself).

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;
use throng::env::{EnvConfig, scenario_mix};
use throng::obs::KnnSlots;
use throng::reward::RewardConfig;
use throng::rl::run_config::RunConfig;
use throng::sim::rng::RngMode;
use throng::sim::scenarios::Scenario;
use throng::sim::steering::PedestrianModel;

/// The shipped experiment configurations (SPEC §7.4), compiled in so a wheel needs no data files.
const SHIPPED: [(&str, &str); 3] = [
    (
        "pss_social",
        include_str!("../../assets/configs/pss_social.toml"),
    ),
    (
        "pss_only",
        include_str!("../../assets/configs/pss_only.toml"),
    ),
    (
        "baseline",
        include_str!("../../assets/configs/baseline.toml"),
    ),
];

/// Everything but the scenario, as the Python constructors take it.
pub struct EnvArgs {
    pub num_npcs: usize,
    pub rng: String,
    pub k_cap: usize,
    pub sort: bool,
    pub reward: String,
    pub max_steps: u32,
    pub density: Option<(usize, usize)>,
    pub pedestrians: String,
}

fn value_error(msg: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(msg.to_string())
}

/// `pss_social` | `pss_only` | `baseline` (the shipped TOMLs), `env` (r_env alone: β3 = 0, no
/// extra collision penalty, what SARL / DS-RNN / LSTM-RL trained on) or a path to a run TOML.
pub fn reward_config(spec: &str) -> PyResult<RewardConfig> {
    if let Some((_, text)) = SHIPPED.iter().find(|(name, _)| *name == spec) {
        let run: RunConfig = toml::from_str(text)
            .map_err(|e| value_error(format!("shipped config '{spec}' is invalid: {e}")))?;
        return Ok(run.reward);
    }
    if spec == "env" {
        let mut r = RewardConfig::default();
        r.beta3.init = 0.0;
        r.beta3.r#final = 0.0;
        r.beta3.anneal = false;
        r.collision_penalty = 0.0;
        return Ok(r);
    }
    if spec.ends_with(".toml") {
        return RunConfig::load(Path::new(spec))
            .map(|run| run.reward)
            .map_err(value_error);
    }
    Err(value_error(format!(
        "unknown reward '{spec}'; use 'pss_social', 'pss_only', 'baseline', 'env' or a path to a \
         .toml run config"
    )))
}

/// One validated config for `scenario`.
pub fn env_config(args: &EnvArgs, scenario: Scenario) -> PyResult<EnvConfig> {
    let mut cfg = EnvConfig::evaluation(scenario, args.num_npcs);
    cfg.density = args.density;
    cfg.max_steps = args.max_steps;
    cfg.obs.slots = KnnSlots {
        k_cap: args.k_cap,
        sort_by_distance: args.sort,
    };
    cfg.reward = reward_config(&args.reward)?;
    cfg.rng = args.rng.parse::<RngMode>().map_err(value_error)?;
    cfg.pedestrians = args
        .pedestrians
        .parse::<PedestrianModel>()
        .map_err(value_error)?;
    cfg.validate().map_err(value_error)?;
    Ok(cfg)
}

/// A single scenario name; a mix is refused with the fix.
pub fn single_scenario(name: &str) -> PyResult<Scenario> {
    if name.contains(':') {
        return Err(value_error(format!(
            "scenario mix '{name}' needs a VecEnv (one scenario per env); give CrowdEnv one of \
             random, circle, corridor, intersection"
        )));
    }
    name.trim().parse().map_err(value_error)
}

/// Env `i`'s config: one scenario for all, or a mix such as `random:0.5,circle:0.5` split as the
/// authors' `parse_scenario_mix` does (SPEC §4.5).
pub fn vec_configs(args: &EnvArgs, scenario: &str, n_envs: usize) -> PyResult<Vec<EnvConfig>> {
    if n_envs == 0 {
        return Err(value_error("n_envs must be at least 1"));
    }
    let scenarios = if scenario.contains(':') {
        scenario_mix(scenario, n_envs).map_err(value_error)?
    } else {
        vec![single_scenario(scenario)?; n_envs]
    };
    // Validate each distinct scenario once (configs differ only in it).
    let mut built: Vec<(Scenario, EnvConfig)> = Vec::new();
    scenarios
        .into_iter()
        .map(|sc| {
            if let Some((_, c)) = built.iter().find(|(s, _)| *s == sc) {
                return Ok(c.clone());
            }
            let c = env_config(args, sc)?;
            built.push((sc, c.clone()));
            Ok(c)
        })
        .collect()
}
