//! The sweep flags of `record` and `inspect` (scenario, densities, seeds, episodes, slots) as
//! one checked [`SweepConfig`].

use super::args::{DEFAULT_DENSITIES, EnvArgs};
use super::crowd_sizes::Crowds;
use super::flag_list::parse_list;
use super::scenario_arg::resolve_scenario;
use crate::eval::SweepConfig;
use crate::obs::{KnnSlots, ObsConfig};

/// The sweep settings shared by `record` and `inspect`.
pub fn sweep_config(
    env: &EnvArgs,
    densities: Crowds,
    seeds: Vec<u64>,
    episodes: usize,
) -> anyhow::Result<SweepConfig> {
    let (scenario, file) = resolve_scenario(&env.scenario)?;
    let cfg = SweepConfig {
        densities: densities.resolve(file.as_deref())?,
        seeds,
        episodes,
        scenario,
        obs: ObsConfig {
            slots: KnnSlots {
                k_cap: env.k_cap,
                sort_by_distance: !env.no_sort,
            },
            lidar: None,
        },
        file,
        counterfactual: false,
        kinematics: env.kinematics(),
        crowd: env.crowd()?,
    };
    // NOTE: the message already names the cause; stringified here so it prints once.
    cfg.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(cfg)
}

/// Parses the `--densities` / `--seeds` lists of `inspect` (shared with `eval`).
pub fn lists(densities: Option<&str>, seeds: &str) -> anyhow::Result<(Crowds, Vec<u64>)> {
    Ok((
        Crowds::from_flag("--densities", densities, DEFAULT_DENSITIES)?,
        parse_list("--seeds", seeds)?,
    ))
}
