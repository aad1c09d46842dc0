//! `throng bench env`: env-steps/s on one thread and for a VecEnv on all cores, stepped with
//! reproducible pseudo-random actions.

use super::thread_pool::pool;
use crate::cli::args::BenchArgs;
use crate::env::{CrowdEnv, EnvConfig, VecEnv};
use crate::sim::builtin_scenarios::Scenario;
use anyhow::{Context, bail};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Deterministic pseudo-random policy actions in [−1, 1]⁵ (an LCG: cheap and reproducible).
pub(super) struct ActionStream(pub(super) u64);

impl ActionStream {
    pub(super) fn next(&mut self) -> [f32; 5] {
        std::array::from_fn(|_| {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        })
    }
}

pub(super) fn measure(seconds: f64, mut step_batch: impl FnMut() -> u64) -> f64 {
    let warm = Instant::now();
    while warm.elapsed() < Duration::from_secs_f64((seconds * 0.1).min(0.5)) {
        step_batch();
    }
    let start = Instant::now();
    let mut steps = 0u64;
    while start.elapsed().as_secs_f64() < seconds {
        steps += step_batch();
    }
    steps as f64 / start.elapsed().as_secs_f64()
}

/// Measures and prints env-steps/s at each density.
pub fn bench_env(args: &BenchArgs) -> anyhow::Result<()> {
    if args.seconds <= 0.0 || !args.seconds.is_finite() {
        bail!(
            "--seconds must be a positive number of seconds, got {}",
            args.seconds
        );
    }
    if args.n_envs == 0 {
        bail!("--n-envs must be at least 1");
    }
    let pool = pool(args.threads)?;
    let file = match &args.scenario {
        Some(s) => crate::cli::scenario_arg::resolve_scenario(s)?.1,
        None => None,
    };
    if let Some(f) = file.as_ref().filter(|f| f.replay.is_some()) {
        bail!(
            "{}: a replay's crowd is its recording and cannot be resized to --densities; time it with `throng bench replay --scenario {}`",
            f.path.display(),
            f.path.display()
        );
    }
    let mut single = BTreeMap::new();
    let mut vec = BTreeMap::new();
    for &n in &args.densities {
        let cfg = match &file {
            Some(f) => EnvConfig::from_file(std::sync::Arc::new(f.with_pedestrians(n))),
            None => EnvConfig::evaluation(Scenario::Random, n),
        };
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
        single.insert(n.to_string(), sps);

        let mut venv = VecEnv::new(vec![cfg; args.n_envs], 42)?;
        venv.reset();
        let mut batch = vec![[0.0f32; 5]; args.n_envs];
        // NOTE: stepping from inside the pool keeps the caller a worker: no cross-thread
        // wake-up per VecEnv step (which costs more than a 4-env step).
        let sps = pool.install(|| {
            measure(args.seconds, || {
                for _ in 0..16 {
                    for a in batch.iter_mut() {
                        *a = actions.next();
                    }
                    venv.step(&batch);
                }
                16 * args.n_envs as u64
            })
        });
        vec.insert(n.to_string(), sps);
    }
    let threads = pool.current_num_threads();
    if args.json {
        let key = format!("vec{}", args.n_envs);
        let out = serde_json::json!({
            "env_steps_per_s": { "single_thread": single, key: vec },
            "threads": threads,
            "scenario": file.as_ref().map(|f| f.path.display().to_string()),
        });
        println!("{out}");
    } else {
        let scenario = file.as_ref().map_or_else(
            || "random scenario".to_string(),
            |f| {
                format!(
                    "scenario file {} ({} obstacles)",
                    f.path.display(),
                    f.obstacles.len()
                )
            },
        );
        println!("env-steps/s, {scenario}, SFM pedestrians ({threads} threads for the VecEnv)");
        println!(
            "{:>4} {:>14} {:>14}",
            "N",
            "1 thread",
            format!("VecEnv×{}", args.n_envs)
        );
        for (n, s) in &single {
            println!("{n:>4} {s:>14.0} {:>14.0}", vec[n]);
        }
    }
    Ok(())
}
