//! `throng bench env`: env-steps/s on one thread and for a VecEnv on all cores; `bench eval`:
//! one policy's paper sweep; `bench record`: recording an episode against simulating it.

use super::args::{BenchArgs, BenchTarget};
use crate::env::{CrowdEnv, EnvConfig, VecEnv};
use crate::sim::scenarios::Scenario;
use anyhow::{Context, bail};
use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Runs the benchmark and prints its figures.
///
/// # Errors
/// A density outside 1..=24, zero envs, or a non-positive duration.
pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    match args.target {
        BenchTarget::Env => bench_env(&args),
        BenchTarget::Eval => bench_eval(&args),
        BenchTarget::Train => bench_train(&args),
        BenchTarget::Record => bench_record(&args),
    }
}

/// Deterministic pseudo-random policy actions in [−1, 1]⁵ (an LCG: cheap and reproducible).
struct ActionStream(u64);

impl ActionStream {
    fn next(&mut self) -> [f32; 5] {
        std::array::from_fn(|_| {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 40) as f32 / (1u64 << 24) as f32) * 2.0 - 1.0
        })
    }
}

fn measure(seconds: f64, mut step_batch: impl FnMut() -> u64) -> f64 {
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

fn bench_env(args: &BenchArgs) -> anyhow::Result<()> {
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
        Some(s) => super::scenario_arg::resolve_scenario(s)?.1,
        None => None,
    };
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

/// Seconds the reference needs for one policy's sweep (≈ 45 min at ≈ 40 env-steps/s).
const REFERENCE_SWEEP_S: f64 = 45.0 * 60.0;

fn bench_eval(args: &BenchArgs) -> anyhow::Result<()> {
    use crate::eval::{Baseline, BaselineSpec, PolicySpec, SweepConfig, run_sweep};
    let cfg = SweepConfig::default();
    let mut rows = serde_json::Map::new();
    for kind in [Baseline::Orca, Baseline::Sfm] {
        let spec = BaselineSpec::new(kind);
        let name = spec.name.clone();
        let specs: Vec<Box<dyn PolicySpec>> = vec![Box::new(spec)];
        let start = Instant::now();
        let cells = run_sweep(&specs, &cfg, &|| {})?;
        let secs = start.elapsed().as_secs_f64();
        let steps: u64 = cells
            .iter()
            .flat_map(|c| &c.episodes)
            .map(|e| e.steps as u64)
            .sum();
        rows.insert(
            name,
            serde_json::json!({"sweep_s": secs, "env_steps": steps, "env_steps_per_s": steps as f64 / secs}),
        );
    }
    if args.json {
        println!(
            "{}",
            serde_json::json!({ "eval_sweep": rows, "threads": rayon::current_num_threads() })
        );
    } else {
        println!(
            "one policy's paper sweep (6 densities × 5 seeds × 100 episodes), {} threads",
            rayon::current_num_threads()
        );
        for (name, r) in &rows {
            let secs = r["sweep_s"].as_f64().unwrap_or(f64::NAN);
            println!(
                "{name:>6}: {secs:6.2} s, {:>9.0} env-steps/s ({:.0}× faster than the reference's ≈ 45 min)",
                r["env_steps_per_s"].as_f64().unwrap_or(f64::NAN),
                REFERENCE_SWEEP_S / secs
            );
        }
    }
    Ok(())
}

/// Reference: SB3 + torch on the authors' env trains at ≈ 98 env-steps/s end-to-end.
const REFERENCE_TRAIN_SPS: f64 = 98.0;

/// FLOPs of one training sample (forward, then backward): the fused MLP's exact count at its
/// input width `obs_dim`; for the attention networks 3× the forward pass (the input and weight
/// gradients each cost about one forward).
fn train_flop_per_sample(arch: crate::rl::Architecture, obs_dim: usize) -> usize {
    use crate::rl::Architecture;
    match arch {
        Architecture::Mlp => crate::rl::networks::mlp::fused::MlpShape::new(obs_dim).train_flops(),
        Architecture::Sarl => 3 * crate::rl::networks::sarl::FORWARD_FLOPS,
        Architecture::DsRnn => 3 * crate::rl::networks::ds_rnn::FORWARD_FLOPS,
        Architecture::Lstm => crate::rl::networks::lstm::LstmDims::PAPER.train_flops(),
    }
}

fn bench_train(args: &BenchArgs) -> anyhow::Result<()> {
    super::allocator::tune_for_training();
    use crate::rl::config::Learner;
    use crate::rl::config::RunConfig;
    use crate::rl::train::{TrainOptions, train};
    let device: crate::rl::DeviceKind = args.device.parse().map_err(anyhow::Error::msg)?;
    if args.updates == 0 {
        bail!("--updates must be at least 1");
    }
    let mut cfg = RunConfig::load(&args.config)?;
    if let Some(l) = &args.learner {
        cfg.ppo.learner = match l.as_str() {
            "fused" => Learner::Fused,
            "burn" => Learner::Burn,
            other => bail!("unknown learner '{other}'; use fused or burn"),
        };
    }
    let opts = TrainOptions {
        seed: 42,
        out: std::env::temp_dir().join("throng-bench-train"),
        device,
        resume: false,
        max_updates: Some(args.updates),
        write: false,
        stop: Default::default(),
    };
    let pool = pool(args.threads)?;
    let (start, cpu0) = (Instant::now(), process_cpu_s());
    let s = pool.install(|| train(&cfg, &opts, &mut |_| {}))?;
    let wall = start.elapsed().as_secs_f64();
    let cpu = process_cpu_s() - cpu0;
    let sps = s.timesteps as f64 / wall;
    let p = &cfg.ppo;
    let flop_per_sample = train_flop_per_sample(p.network, s.obs_dim);
    let samples = p.n_envs * p.n_steps;
    let minibatches = samples.div_ceil(p.batch_size) * p.n_epochs * s.updates;
    let ms_per_minibatch = 1e3 * s.update_s / minibatches.max(1) as f64;
    let (train_flops, forward_flops) = match p.network {
        crate::rl::Architecture::Lstm => {
            let d = crate::rl::networks::lstm::LstmDims::PAPER;
            (d.train_flops(), d.forward_flops())
        }
        crate::rl::Architecture::Mlp => (
            flop_per_sample,
            crate::rl::networks::mlp::fused::MlpShape::new(s.obs_dim).forward_flops(),
        ),
        _ => (flop_per_sample, flop_per_sample / 3),
    };
    let gflops = (train_flops * samples * p.n_epochs * s.updates) as f64 / s.update_s / 1e9;
    let learner = format!("{:?}", p.learner).to_lowercase();
    let policy_s = s.rollout_s - s.env_s;
    let rollout_gflops = (forward_flops * samples * s.updates) as f64 / policy_s.max(1e-9) / 1e9;
    // NOTE: on a shared machine wall time counts other processes' turns; FLOPs per second of
    // this process's CPU time (all threads, env stepping included) do not.
    let flops = ((train_flops * p.n_epochs + forward_flops) * samples * s.updates) as f64;
    let gflop_per_cpu_s = flops / cpu.max(1e-9) / 1e9;
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    let load1: f64 = load
        .split_whitespace()
        .next()
        .and_then(|x| x.parse().ok())
        .unwrap_or(f64::NAN);
    if args.json {
        println!(
            "{}",
            serde_json::json!({
                "config": args.config.display().to_string(), "agent": cfg.name,
                "env_steps_per_s": sps, "rollout_s": s.rollout_s, "update_s": s.update_s,
                "rollout_env_s": s.env_s, "updates": s.updates, "timesteps": s.timesteps,
                "update_ms_per_minibatch": ms_per_minibatch, "update_gflop_per_s": gflops,
                "train_flop_per_sample": train_flops, "forward_flop_per_sample": forward_flops,
                "rollout_policy_s": policy_s, "rollout_policy_gflop_per_s": rollout_gflops,
                "network": p.network.name(), "obs_dim": s.obs_dim, "learner": learner,
                "process_cpu_s": cpu, "wall_s": wall, "gflop_per_cpu_s": gflop_per_cpu_s,
                "load_average_1min": load1,
                "update_shards": p.update_shards,
                "device": args.device, "threads": pool.current_num_threads(),
            })
        );
    } else {
        println!(
            "PPO {} ({}): {} envs × {} steps, {} epochs × {} minibatches of {}, {} updates, {learner} learner ({} shards), {} threads",
            cfg.name,
            args.config.display(),
            p.n_envs,
            p.n_steps,
            p.n_epochs,
            samples.div_ceil(p.batch_size),
            p.batch_size,
            s.updates,
            p.update_shards,
            pool.current_num_threads()
        );
        println!(
            "  end-to-end   {sps:>9.0} env-steps/s ({:.0}× the reference's ≈ 98)",
            sps / REFERENCE_TRAIN_SPS
        );
        println!(
            "  rollout      {:>9.2} s ({:.0} env-steps/s incl. policy inference; {:.2} s stepping the envs)",
            s.rollout_s,
            s.timesteps as f64 / s.rollout_s,
            s.env_s
        );
        println!(
            "  update       {:>9.2} s ({ms_per_minibatch:.3} ms per {}-sample minibatch, {gflops:.1} GFLOP/s at {} kFLOP per sample)",
            s.update_s,
            p.batch_size,
            train_flops / 1000
        );
        println!(
            "  policy in the rollout {policy_s:.2} s ({rollout_gflops:.1} GFLOP/s at {} kFLOP per sample)",
            forward_flops / 1000
        );
        println!(
            "  process CPU {cpu:.1} s over {wall:.1} s wall ({gflop_per_cpu_s:.1} GFLOP per CPU-second; load average {load1:.2})"
        );
        println!(
            "  {:.1} M steps at this rate: {:.1} min",
            cfg.train.total_timesteps as f64 / 1e6,
            cfg.train.total_timesteps as f64 / sps / 60.0
        );
    }
    Ok(())
}

/// Seconds of CPU time used by this process so far (user + system, all threads).
fn process_cpu_s() -> f64 {
    // SAFETY: getrusage writes into the zeroed struct it is given.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: a valid rusage out-pointer.
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |tv: libc::timeval| tv.tv_sec as f64 + tv.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

fn pool(threads: Option<usize>) -> anyhow::Result<rayon::ThreadPool> {
    if threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .context("cannot start the thread pool")
}

/// Density and length of the `bench record` episode.
const RECORD_DENSITY: usize = 21;
const RECORD_STEPS: u32 = 100;

/// Mean seconds per call of `f` over about `seconds` (at least 5 calls, after one warm-up).
fn mean_secs(seconds: f64, mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<f64> {
    f()?;
    let start = Instant::now();
    let mut n = 0u32;
    while n < 5 || start.elapsed().as_secs_f64() < seconds {
        f()?;
        n += 1;
    }
    Ok(start.elapsed().as_secs_f64() / f64::from(n))
}

fn bench_record(args: &BenchArgs) -> anyhow::Result<()> {
    use crate::eval::sweep::{StepObserver, SweepConfig, run_episodes};
    use crate::eval::{Baseline, BaselineSpec, PolicySpec, run_sweep};
    use crate::viz::record_episode::{EpisodeMeta, RecordingLog, RecordingObserver};
    use crate::viz::triage::{TriageConfig, triage};
    if args.seconds <= 0.0 || !args.seconds.is_finite() {
        bail!(
            "--seconds must be a positive number of seconds, got {}",
            args.seconds
        );
    }
    let spec = BaselineSpec::new(Baseline::Orca);
    let sweep = SweepConfig::default();
    let env_cfg = sweep.env_config(RECORD_DENSITY);
    // The first seed whose episode 0 runs the full 100 steps (ORCA times out).
    let seed = (0..1000u64)
        .find(|&seed| {
            CrowdEnv::new(env_cfg.clone(), seed).is_ok_and(|mut env| {
                run_episodes(&spec, &mut env, 1, |_| None, &|| {})
                    .first()
                    .is_some_and(|r| r.steps == RECORD_STEPS)
            })
        })
        .context("no seed below 1000 gives a 100-step ORCA episode at N = 21")?;
    let meta = EpisodeMeta {
        policy: Baseline::Orca.key().to_string(),
        agent: spec.name.clone(),
        scenario: sweep.scenario,
        scenario_file: None,
        obs: sweep.obs,
        density: RECORD_DENSITY,
        seed,
        episode: 0,
    };
    let path = std::env::temp_dir().join(format!(
        "throng-bench-{}-{}",
        std::process::id(),
        meta.file_name()
    ));
    let simulate = mean_secs(args.seconds, || {
        let mut env = CrowdEnv::new(env_cfg.clone(), seed)?;
        run_episodes(&spec, &mut env, 1, |_| None, &|| {});
        Ok(())
    })?;
    let log: RecordingLog = Default::default();
    let record = mean_secs(args.seconds, || {
        let mut env = CrowdEnv::new(env_cfg.clone(), seed)?;
        run_episodes(
            &spec,
            &mut env,
            1,
            |_| {
                Some(Box::new(RecordingObserver::new(
                    meta.clone(),
                    path.clone(),
                    log.clone(),
                )) as Box<dyn StepObserver>)
            },
            &|| {},
        );
        Ok(())
    })?;
    let results = std::mem::take(
        &mut *log
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner),
    );
    let _ = std::fs::remove_file(&path);
    let mut bytes = 0;
    for r in results {
        bytes = r.context("recording failed")?.bytes;
    }
    let ratio = record / simulate;

    // The paper's sweep for ORCA, then its failures recorded (what `throng inspect` does).
    let specs: Vec<Box<dyn PolicySpec>> = vec![Box::new(spec.clone())];
    let start = Instant::now();
    let cells = run_sweep(&specs, &sweep, &|| {})?;
    let sweep_s = start.elapsed().as_secs_f64();
    let dir = std::env::temp_dir().join(format!("throng-bench-triage-{}", std::process::id()));
    let start = Instant::now();
    let report = triage(
        &spec,
        Baseline::Orca.key(),
        &sweep,
        &cells,
        &TriageConfig::default(),
        &dir,
    );
    let triage_s = start.elapsed().as_secs_f64();
    let _ = std::fs::remove_dir_all(&dir);
    let report = report?;
    let triage_bytes: usize = report.recorded.iter().map(|(_, w)| w.bytes).sum();
    let recorded = report.recorded.len();
    if args.json {
        println!(
            "{}",
            serde_json::json!({ "record": {
                "density": RECORD_DENSITY, "seed": seed, "steps": RECORD_STEPS,
                "simulate_ms": simulate * 1e3, "record_ms": record * 1e3,
                "ratio": ratio, "bytes": bytes,
            }, "inspect": {
                "sweep_s": sweep_s, "record_failures_s": triage_s, "recordings": recorded,
                "bytes": triage_bytes, "ratio": (sweep_s + triage_s) / sweep_s,
            }})
        );
    } else {
        println!(
            "one {RECORD_STEPS}-step ORCA episode at N = {RECORD_DENSITY} (seed {seed}, episode 0):"
        );
        println!("  simulate          {:8.3} ms", simulate * 1e3);
        println!(
            "  simulate + record {:8.3} ms  ({ratio:.2}× simulating; goal ≤ 2×)",
            record * 1e3
        );
        println!(
            "  file              {:8.1} KiB (goal ≤ 1 MB)",
            bytes as f64 / 1024.0
        );
        println!(
            "ORCA's paper sweep {sweep_s:.2} s; recording its {recorded} capped failures {triage_s:.2} s \
             ({:.1} MiB): inspect = {:.2}× eval's sweep",
            triage_bytes as f64 / (1024.0 * 1024.0),
            (sweep_s + triage_s) / sweep_s
        );
    }
    Ok(())
}
