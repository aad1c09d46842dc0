//! `throng bench robots`: K robots in one crowd (docs/multi-robot.md) on one thread, every
//! robot stepped with reproducible pseudo-random actions, beside the single-robot env at the
//! same N in the same run.

use super::env::{ActionStream, measure};
use crate::cli::args::BenchArgs;
use crate::env::{CrowdEnv, EnvConfig, MultiCrowdEnv};
use crate::sim::builtin_scenarios::Scenario;
use anyhow::{Context, bail};
use std::collections::BTreeMap;

/// Measures and prints env-steps/s (one step of every robot still in the episode), the
/// robot-steps/s they make, and the single env's steps/s, at each robot count and density.
///
/// # Errors
/// A non-positive duration, a robot count outside 1..=8, a density the env refuses.
pub fn bench_robots(args: &BenchArgs) -> anyhow::Result<()> {
    if args.seconds <= 0.0 || !args.seconds.is_finite() {
        bail!(
            "--seconds must be a positive number of seconds, got {}",
            args.seconds
        );
    }
    if args.robots.is_empty() {
        bail!("--robots is empty; pass e.g. --robots 1,2,4,8");
    }
    // (N, K) → (env-steps/s, robot-steps/s); N → the single env's steps/s
    let mut multi: BTreeMap<(usize, usize), (f64, f64)> = BTreeMap::new();
    let mut single = BTreeMap::new();
    for &n in &args.densities {
        let cfg = EnvConfig::evaluation(Scenario::Random, n);
        let mut env = CrowdEnv::new(cfg.clone(), 42).with_context(|| format!("density {n}"))?;
        env.reset(None);
        let mut actions = ActionStream(7);
        let sps = measure(args.seconds, || {
            for _ in 0..256 {
                if env.step(&actions.next()).done() {
                    env.reset(None);
                }
            }
            256
        });
        single.insert(n, sps);
        for &k in &args.robots {
            let mut env = MultiCrowdEnv::new(cfg.clone(), k, 42)
                .with_context(|| format!("density {n}, {k} robots"))?;
            env.reset(None);
            let (mut robot_steps, mut env_steps) = (0u64, 0u64);
            let env_sps = measure(args.seconds, || {
                for _ in 0..64 {
                    let batch: Vec<(usize, [f32; 5])> = (0..k)
                        .filter(|&r| env.live()[r])
                        .map(|r| (r, actions.next()))
                        .collect();
                    robot_steps += batch.len() as u64;
                    let step = env
                        .step(&batch)
                        .expect("invariant: one action per live robot");
                    if step.all_done {
                        env.reset(None);
                    }
                }
                env_steps += 64;
                64
            });
            // robots acting per env-step, over the whole run (warm-up included)
            let per_step = robot_steps as f64 / env_steps.max(1) as f64;
            multi.insert((n, k), (env_sps, env_sps * per_step));
        }
    }
    if args.json {
        let rows: Vec<_> = multi
            .iter()
            .map(|(&(n, k), &(env_sps, robot_sps))| {
                serde_json::json!({
                    "n": n, "robots": k,
                    "env_steps_per_s": env_sps,
                    "robot_steps_per_s": robot_sps,
                    "single_robot_env_steps_per_s": single[&n],
                })
            })
            .collect();
        println!("{}", serde_json::json!({ "robots": rows, "threads": 1 }));
    } else {
        println!("K robots in one crowd, random scenario, SFM pedestrians, one thread");
        println!(
            "{:>4} {:>3} {:>14} {:>18} {:>16}",
            "N", "K", "env-steps/s", "robot-steps/s", "single env /s"
        );
        for ((n, k), (env_sps, robot_sps)) in &multi {
            println!(
                "{n:>4} {k:>3} {env_sps:>14.0} {robot_sps:>18.0} {:>16.0}",
                single[n]
            );
        }
        println!(
            "(robot-steps/s: the robots still in their episode at each env-step; those that finished sit out the rest)"
        );
    }
    Ok(())
}
