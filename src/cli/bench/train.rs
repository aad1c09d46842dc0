//! `throng bench train`: a few PPO updates of a run config, timed end to end, in the rollout
//! and in the update, with their FLOP rates.

use super::thread_pool::pool;
use crate::cli::args::BenchArgs;
use anyhow::bail;
use std::time::Instant;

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

/// Trains `--updates` updates and prints the timings.
pub fn bench_train(args: &BenchArgs) -> anyhow::Result<()> {
    crate::cli::allocator::tune_for_training();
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
