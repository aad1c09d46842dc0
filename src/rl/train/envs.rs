//! The training envs of a run configuration (the scenario mix, densities, scenario files and
//! their lidar), and how messages name an observation width and a network.

use crate::env::{EnvConfig, MixScenario, training_mix};
use crate::obs::{BASE_STATE_DIM, OBS_DIM};
use crate::rl::config::run::RunConfig;
use crate::rl::networks::architecture::Architecture;
use crate::rl::train::error::TrainError;
use crate::sim::crowd_params::{CrowdParams, load_crowd_params};
use crate::sim::kinematics::KinematicsKind;
use crate::sim::protocol::load_protocol;
use crate::sim::rng::RngMode;
use std::sync::Arc;

/// The training envs of a run configuration: scenario per env index, density range, slots.
/// A scenario file's env keeps the file's own crowd counts (drawn per episode from its
/// `count` ranges), slots, `max_steps`, pedestrian model and lidar; `n_slots` and the
/// `min_active..=max_active` randomisation apply to the built-in scenarios only.
///
/// # Errors
/// A bad scenario mix, scenario file or density range, envs whose observations differ in
/// length, or a lidar for a network that reads the paper's 115 values only (all but the MLP).
pub fn training_env_configs(cfg: &RunConfig) -> Result<Vec<EnvConfig>, TrainError> {
    let t = &cfg.train;
    let rng: RngMode = t.rng.parse().map_err(TrainError::Config)?;
    let scenarios =
        training_mix(&t.scenario_mix, cfg.ppo.n_envs).map_err(|cause| TrainError::Env { cause })?;
    let crowds = builtin_crowds(t, &scenarios)?;
    let protocol = match &t.protocol {
        None => None,
        Some(path) => Some(Arc::new(
            load_protocol(std::path::Path::new(path))
                .map_err(|e| TrainError::Config(format!("train.protocol: {e}")))?,
        )),
    };
    let mut builtin = 0usize;
    let configs: Vec<EnvConfig> = scenarios
        .into_iter()
        .map(|sc| match sc {
            MixScenario::Builtin(sc) => {
                // NOTE: round-robin over the built-in envs (`train.crowds`); one set or none
                // otherwise.
                let crowd = match crowds.len() {
                    0 => None,
                    n => crowds[builtin % n].clone(),
                };
                builtin += 1;
                EnvConfig {
                    n_slots: t.n_slots,
                    // NOTE: an empty crowd has nothing to randomise.
                    density: (t.max_active > 0).then_some((t.min_active, t.max_active)),
                    reward: cfg.reward.clone(),
                    rng,
                    kinematics: t.kinematics,
                    ..EnvConfig::training(sc)
                }
                .with_crowd(crowd)
            }
            MixScenario::File(f) => EnvConfig {
                reward: cfg.reward.clone(),
                rng,
                ..EnvConfig::from_file(f)
            },
        })
        .map(|c| c.with_protocol(protocol.clone()))
        .collect();
    let configs: Vec<EnvConfig> = configs
        .into_iter()
        .map(|mut c| {
            c.obs.frame = cfg.obs.frame;
            c
        })
        .collect();
    for c in &configs {
        c.validate().map_err(|cause| TrainError::Env { cause })?;
    }
    if let Some(c) = configs
        .iter()
        .find(|c| c.kinematics != configs[0].kinematics)
    {
        return Err(TrainError::Config(format!(
            "train.scenario_mix: scenario {} has a {} robot but {} a {} one (or other limits); every scenario of a mix needs the same robot kinematics (set [robot] kinematics in the file as train.kinematics)",
            c.scenario_name(),
            c.kinematics.kind(),
            configs[0].scenario_name(),
            configs[0].kinematics.kind()
        )));
    }
    let kinematics = configs[0].kinematics.kind();
    let dims: Vec<(usize, &str)> = configs
        .iter()
        .map(|c| (c.obs_dim(), c.scenario_name()))
        .collect();
    if let Some((dim, name)) = dims.iter().find(|(d, _)| *d != dims[0].0) {
        return Err(TrainError::Config(format!(
            "train.scenario_mix: scenario {name} gives {dim} observation values but {} gives {}; every scenario of a mix needs the same [observation] lidar",
            dims[0].1, dims[0].0
        )));
    }
    // the same rays at another range read at another scale: a checkpoint records one range
    let ranges: Vec<Option<f32>> = configs
        .iter()
        .map(|c| c.obs.lidar.map(|l| l.range))
        .collect();
    if let Some(i) = ranges.iter().position(|r| *r != ranges[0]) {
        let m = |r: Option<f32>| r.map_or_else(|| "no".to_string(), |r| format!("a {r} m"));
        return Err(TrainError::Config(format!(
            "train.scenario_mix: scenario {} has {} lidar but {} has {} lidar; every scenario of a mix needs the same [observation] lidar (rays and range)",
            configs[i].scenario_name(),
            m(ranges[i]),
            dims[0].1,
            m(ranges[0])
        )));
    }
    // LIMITATION: SARL and DS-RNN split the 115 values into fixed slots and scalars
    if dims[0].0 != OBS_DIM && !cfg.ppo.network.reads_any_width() {
        return Err(TrainError::Config(format!(
            "train.scenario_mix: scenario {} gives {} but [ppo] network = \"{}\" reads the paper's {OBS_DIM} only; train it with network = \"mlp\" or \"lstm\", or remove [observation] lidar from the file and keep the holonomic robot",
            dims[0].1,
            describe_width(dims[0].0, kinematics),
            network_key(cfg.ppo.network)
        )));
    }
    Ok(configs)
}

/// The pedestrian set of each built-in env in turn (`train.crowd`: one; `train.crowds`: a
/// round-robin list, `"paper"` for the paper's constants); empty when neither is set. Each file
/// is loaded once.
fn builtin_crowds(
    t: &crate::rl::config::ppo::TrainConfig,
    scenarios: &[MixScenario],
) -> Result<Vec<Option<Arc<CrowdParams>>>, TrainError> {
    let names: Vec<&str> = match (&t.crowd, t.crowds.as_slice()) {
        (None, []) => return Ok(Vec::new()),
        (Some(_), [_, ..]) => {
            return Err(TrainError::Config(
                "train.crowd and train.crowds are both set; keep one (train.crowds = [\"paper\", \"FILE\", …] holds several sets, train.crowd one)".into(),
            ));
        }
        (Some(path), []) => vec![path.as_str()],
        (None, list) => list.iter().map(String::as_str).collect(),
    };
    let key = if t.crowd.is_some() {
        "train.crowd"
    } else {
        "train.crowds"
    };
    if !scenarios
        .iter()
        .any(|s| matches!(s, MixScenario::Builtin(_)))
    {
        return Err(TrainError::Config(format!(
            "{key} applies to the built-in scenarios, but train.scenario_mix has only scenario files; name the set in each file as [crowd] params, or remove {key}"
        )));
    }
    let mut loaded: Vec<(&str, Option<Arc<CrowdParams>>)> = Vec::new();
    for name in names {
        if let Some((_, p)) = loaded.iter().find(|(n, _)| *n == name) {
            let p = p.clone();
            loaded.push((name, p));
            continue;
        }
        let params = if name == "paper" && t.crowd.is_none() {
            None
        } else {
            Some(Arc::new(
                load_crowd_params(std::path::Path::new(name))
                    .map_err(|e| TrainError::Config(format!("{key}: {e}")))?,
            ))
        };
        loaded.push((name, params));
    }
    Ok(loaded.into_iter().map(|(_, p)| p).collect())
}

/// `115 observation values`, `147 observation values (115 + 32 lidar rays)` or, for a
/// non-holonomic robot, `119 observation values (115 + 4 unicycle base-state values)`, for
/// messages.
pub(crate) fn describe_width(dim: usize, kinematics: KinematicsKind) -> String {
    let base = if kinematics == KinematicsKind::Holonomic {
        0
    } else {
        BASE_STATE_DIM
    };
    let rays = dim.saturating_sub(OBS_DIM + base);
    match (base, rays) {
        (0, 0) => format!("{dim} observation values"),
        (0, r) => format!("{dim} observation values (115 + {r} lidar rays)"),
        (b, 0) => format!("{dim} observation values (115 + {b} {kinematics} base-state values)"),
        (b, r) => format!(
            "{dim} observation values (115 + {b} {kinematics} base-state values + {r} lidar rays)"
        ),
    }
}

/// The `[ppo] network` key of an architecture.
pub(crate) fn network_key(arch: Architecture) -> String {
    serde_json::to_value(arch)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| arch.name().to_string())
}
