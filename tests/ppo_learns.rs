//! PPO learns: on a tiny setting (no pedestrians), a few tens of thousands of steps raise the
//! goal-reach rate of the deterministic policy from ≈ 0 to most episodes, with a fixed seed;
//! and the same seed gives the same `metrics.csv`.

mod common;

use common::metrics::metrics_without_timings;
use rand::SeedableRng;
use throng::agents::CheckpointSpec;
use throng::eval::{PolicySpec, SweepConfig, run_sweep};
use throng::rl::checkpoint::{Checkpoint, CheckpointMeta};
use throng::rl::config::RunConfig;
use throng::rl::ppo::initial_state_dict;
use throng::rl::train::{TrainOptions, train};
use throng::rl::{ActorCritic, DeviceKind};

fn tiny_config() -> RunConfig {
    let mut cfg: RunConfig = toml::from_str("name = \"tiny\"").unwrap();
    cfg.ppo.n_envs = 8;
    cfg.ppo.n_steps = 256;
    cfg.ppo.batch_size = 256;
    cfg.ppo.n_epochs = 4;
    cfg.train.total_timesteps = 40_960;
    cfg.train.n_slots = 0;
    cfg.train.min_active = 0;
    cfg.train.max_active = 0;
    cfg.train.scenario_mix = "random:1.0".into();
    cfg
}

fn success_rate(ckpt: Checkpoint) -> f64 {
    let specs: Vec<Box<dyn PolicySpec>> = vec![Box::new(CheckpointSpec::new(
        ckpt,
        Some("p"),
        DeviceKind::Flex,
    ))];
    let cfg = SweepConfig {
        densities: vec![0],
        seeds: vec![7],
        episodes: 50,
        ..SweepConfig::default()
    };
    run_sweep(&specs, &cfg, &|| {}).unwrap()[0]
        .metrics
        .success_rate
}

#[test]
fn a_few_updates_teach_the_robot_to_reach_its_goal() {
    let cfg = tiny_config();
    let device = DeviceKind::Flex;
    let out = std::env::temp_dir().join(format!("throng-learn-{}", std::process::id()));
    let opts = TrainOptions {
        seed: 5,
        out: out.clone(),
        device,
        resume: false,
        max_updates: None,
        write: true,
        stop: Default::default(),
    };
    let summary = train(&cfg, &opts, &mut |_| {}).unwrap();
    assert_eq!(summary.timesteps, 40_960);

    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(5);
    let untrained =
        ActorCritic::from_sb3_state_dict(&initial_state_dict(&cfg.ppo, &mut rng), &device.device())
            .unwrap();
    let trained = Checkpoint::load(&out.join("final"), &device.device()).unwrap();
    let meta = CheckpointMeta {
        agent_name: "untrained".into(),
        ..trained.meta.clone()
    };
    let before = success_rate(Checkpoint {
        net: untrained.into(),
        normalizer: trained.normalizer.clone(),
        meta,
    });
    let after = success_rate(trained);
    eprintln!("goal-reach rate: untrained {before:.2}, trained {after:.2}");
    assert!(before <= 0.1, "untrained {before}");
    assert!(after >= 0.7, "trained {after} (untrained {before})");

    // same seed and config → identical metrics.csv (apart from the timing columns)
    let out2 = std::env::temp_dir().join(format!("throng-learn2-{}", std::process::id()));
    let mut cfg2 = cfg.clone();
    cfg2.train.total_timesteps = 8 * 256 * 3;
    let mut cfg1 = cfg.clone();
    cfg1.train.total_timesteps = 8 * 256 * 3;
    let o1 = TrainOptions {
        out: out.join("again"),
        ..opts.clone()
    };
    let o2 = TrainOptions {
        out: out2.clone(),
        ..opts
    };
    train(&cfg1, &o1, &mut |_| {}).unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| train(&cfg2, &o2, &mut |_| {})).unwrap();
    assert_eq!(
        metrics_without_timings(&out.join("again/metrics.csv")),
        metrics_without_timings(&out2.join("metrics.csv")),
        "1 vs default threads"
    );
}

#[test]
fn a_resumed_run_equals_an_uninterrupted_one() {
    let mut cfg = tiny_config();
    cfg.train.n_slots = 4;
    cfg.train.min_active = 2;
    cfg.train.max_active = 4;
    cfg.train.scenario_mix = "random:0.5,circle:0.5".into();
    cfg.ppo.n_steps = 64; // episodes span update boundaries
    cfg.train.total_timesteps = 8 * 64 * 4;
    cfg.train.checkpoint_every = 8 * 64 * 2;
    let base = std::env::temp_dir().join(format!("throng-resume-{}", std::process::id()));
    // the same run cut after 2 updates, then resumed from periodic/
    common::train::straight_and_resumed(&cfg, 11, &base, 2, None);
    let a = metrics_without_timings(&base.join("straight/metrics.csv"));
    let b = metrics_without_timings(&base.join("resumed/metrics.csv"));
    assert_eq!(a.len(), 5, "header + 4 updates");
    assert_eq!(a, b);
    let device = DeviceKind::Flex.device();
    let fa = Checkpoint::load(&base.join("straight/final"), &device).unwrap();
    let fb = Checkpoint::load(&base.join("resumed/final"), &device).unwrap();
    assert_eq!(fa.normalizer, fb.normalizer);
    let obs = vec![[0.3f32; 115]];
    assert_eq!(fa.act_batch(&obs, &device), fb.act_batch(&obs, &device));
}
