//! `throng bench replay`: env-steps/s of a recorded crowd (a `[crowd] replay` scenario file)
//! against an SFM crowd of the same N, both on one thread with the same action stream, timed in
//! one run so that their ratio is from one machine state.

use super::env::{ActionStream, measure};
use crate::cli::args::BenchArgs;
use crate::cli::scenario_arg::resolve_scenario;
use crate::env::{CrowdEnv, EnvConfig};
use crate::sim::builtin_scenarios::Scenario;
use anyhow::{Context, bail};
use std::sync::Arc;

/// Largest crowd of the paper's random scenario.
const RANDOM_MAX: usize = 24;

fn steps_per_s(cfg: EnvConfig, seconds: f64) -> anyhow::Result<f64> {
    let mut env = CrowdEnv::new(cfg, 42)?;
    env.reset(None);
    let mut actions = ActionStream(7);
    Ok(measure(seconds, || {
        for _ in 0..256 {
            if env.step(&actions.next()).done() {
                env.reset(None);
            }
        }
        256
    }))
}

/// Measures and prints both figures and their ratio.
pub fn bench_replay(args: &BenchArgs) -> anyhow::Result<()> {
    if args.seconds <= 0.0 || !args.seconds.is_finite() {
        bail!(
            "--seconds must be a positive number of seconds, got {}",
            args.seconds
        );
    }
    let Some(value) = &args.scenario else {
        bail!("bench replay needs --scenario <a scenario file with [crowd] replay>");
    };
    let Some(file) = resolve_scenario(value)?.1 else {
        bail!("bench replay: --scenario {value} is a built-in scenario, not a replay file");
    };
    let Some(replay) = file.replay.as_ref() else {
        bail!(
            "bench replay: {} has no [crowd] replay",
            file.path.display()
        );
    };
    let n = replay.slots;
    let (sfm_cfg, sfm_name) = match &args.against {
        Some(a) => {
            let Some(f) = resolve_scenario(a)?.1 else {
                bail!("bench replay: --against {a} must be a scenario file (default: random)");
            };
            if f.replay.is_some() {
                bail!(
                    "bench replay: --against {} is a replay, not an SFM crowd",
                    f.path.display()
                );
            }
            let name = format!("{} resized to {n}", f.path.display());
            (EnvConfig::from_file(Arc::new(f.with_pedestrians(n))), name)
        }
        None if n <= RANDOM_MAX => (
            EnvConfig::evaluation(Scenario::Random, n),
            "the paper's random scenario".to_string(),
        ),
        None => bail!(
            "bench replay: {} has {n} pedestrian slots, more than the random scenario's \
             {RANDOM_MAX}; give --against <a scenario file with an SFM crowd>",
            file.path.display()
        ),
    };
    let replay_sps = steps_per_s(EnvConfig::from_file(file.clone()), args.seconds)
        .with_context(|| format!("replay {}", file.path.display()))?;
    let sfm_sps =
        steps_per_s(sfm_cfg, args.seconds).with_context(|| format!("SFM crowd, {sfm_name}"))?;
    let ratio = replay_sps / sfm_sps;
    if args.json {
        let out = serde_json::json!({
            "scenario": file.path.display().to_string(),
            "pedestrians": n,
            "against": sfm_name,
            "env_steps_per_s": { "replay": replay_sps, "sfm": sfm_sps },
            "replay_over_sfm": ratio,
        });
        println!("{out}");
    } else {
        println!("env-steps/s on one thread, N = {n}");
        println!("{:>12.0}  replay of {}", replay_sps, file.path.display());
        println!("{sfm_sps:>12.0}  SFM crowd, {sfm_name}");
        println!("{ratio:>12.2}  replay / SFM");
    }
    Ok(())
}
