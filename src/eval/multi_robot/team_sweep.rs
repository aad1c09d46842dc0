//! The cells of a several-robot evaluation: one env per (policy, density, seed), run in
//! parallel; the results, in the order given, do not depend on the thread count.

use super::team_episode::{TeamEpisode, run_team_episodes};
use crate::env::MultiCrowdEnv;
use crate::eval::error::EvalError;
use crate::eval::policy::PolicySpec;
use crate::eval::sweep::SweepConfig;
use rayon::prelude::*;

/// One (policy, density, seed) cell of K robots.
#[derive(Clone, Debug, PartialEq)]
pub struct TeamCell {
    /// CSV agent name.
    pub agent: String,
    /// Robots, K.
    pub robots: usize,
    /// Pedestrians.
    pub density: usize,
    /// Layout seed.
    pub seed: u64,
    /// Its episodes.
    pub episodes: Vec<TeamEpisode>,
}

/// Runs every cell with `robots` robots.
///
/// # Errors
/// An invalid sweep, a policy that cannot drive one robot of several
/// ([`EvalError::PolicyAmongRobots`]), or an env several robots do not support.
pub fn run_team_sweep(
    specs: &[Box<dyn PolicySpec>],
    cfg: &SweepConfig,
    robots: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<TeamCell>, EvalError> {
    if specs.is_empty() {
        return Err(EvalError::NoPolicies);
    }
    cfg.validate()?;
    for spec in specs {
        cfg.check_policy(spec.as_ref())?;
        if !spec.acts_among_robots() {
            return Err(EvalError::PolicyAmongRobots {
                policy: spec.name().to_string(),
            });
        }
    }
    // every env is checked before any episode runs
    for &density in &cfg.densities {
        MultiCrowdEnv::new(cfg.env_config(density), robots, 0)
            .map_err(|cause| EvalError::Env { density, cause })?;
    }
    let cells = crate::eval::sweep::sweep_cells(cfg, specs.len());
    cells
        .par_iter()
        .map(|&(p, density, seed)| {
            let mut env = MultiCrowdEnv::new(cfg.env_config(density), robots, seed)
                .map_err(|cause| EvalError::Env { density, cause })?;
            Ok(TeamCell {
                agent: specs[p].name().to_string(),
                robots,
                density,
                seed,
                episodes: run_team_episodes(
                    specs[p].as_ref(),
                    &mut env,
                    seed,
                    cfg.episodes,
                    progress,
                ),
            })
        })
        .collect()
}
