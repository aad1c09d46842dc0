//! Training runs for the tests: the options of a quiet run, and a run cut and resumed beside an
//! uninterrupted one (what every `--resume` test compares).

use std::path::{Path, PathBuf};
use throng::rl::DeviceKind;
use throng::rl::config::RunConfig;
use throng::rl::train::{TrainOptions, train};

/// A run of `seed` into `out` on the Flex device, from scratch, to its end.
pub fn options(seed: u64, out: PathBuf) -> TrainOptions {
    TrainOptions {
        seed,
        out,
        device: DeviceKind::Flex,
        resume: false,
        max_updates: None,
        write: true,
        stop: Default::default(),
    }
}

/// `cfg` trained into `base/straight`, and again into `base/resumed` cut after `cut` updates
/// then resumed from its `periodic/`; the straight run on `straight_threads` threads (`None`:
/// the default pool), so the comparison can span thread counts too.
pub fn straight_and_resumed(
    cfg: &RunConfig,
    seed: u64,
    base: &Path,
    cut: usize,
    straight_threads: Option<usize>,
) -> (PathBuf, PathBuf) {
    let straight = options(seed, base.join("straight"));
    match straight_threads {
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| train(cfg, &straight, &mut |_| {}))
            .unwrap(),
        None => train(cfg, &straight, &mut |_| {}).unwrap(),
    };
    let resumed = options(seed, base.join("resumed"));
    let first = TrainOptions {
        max_updates: Some(cut),
        ..resumed.clone()
    };
    train(cfg, &first, &mut |_| {}).unwrap();
    let rest = TrainOptions {
        resume: true,
        ..resumed
    };
    train(cfg, &rest, &mut |_| {}).unwrap();
    (straight.out, rest.out)
}

/// A 4-update run of 2 envs × 64 steps on the scenario `mix`, a periodic checkpoint every 2
/// updates: what the `--resume` tests on files cut after 2 updates, mid-episode.
pub fn small_file_mix_config(name: &str, mix: String) -> RunConfig {
    let mut cfg: RunConfig = toml::from_str(&format!("name = \"{name}\"")).unwrap();
    cfg.ppo.n_envs = 2;
    cfg.ppo.n_steps = 64;
    cfg.ppo.batch_size = 64;
    cfg.ppo.n_epochs = 1;
    cfg.train.total_timesteps = 2 * 64 * 4;
    cfg.train.checkpoint_every = 2 * 64 * 2;
    cfg.train.scenario_mix = mix;
    cfg
}

/// A 4-update run of 4 envs × 48 steps (episodes span update boundaries), a periodic
/// checkpoint every 2 updates, 2–4 of 4 pedestrian slots active: what the LSTM and unicycle
/// `--resume` tests cut after 2 updates.
pub fn tiny_resume_config(name: &str) -> RunConfig {
    let mut cfg: RunConfig = toml::from_str(&format!("name = \"{name}\"")).unwrap();
    cfg.ppo.n_envs = 4;
    cfg.ppo.n_steps = 48;
    cfg.ppo.batch_size = 64;
    cfg.ppo.n_epochs = 2;
    cfg.train.total_timesteps = 4 * 48 * 4;
    cfg.train.checkpoint_every = 4 * 48 * 2;
    cfg.train.n_slots = 4;
    cfg.train.min_active = 2;
    cfg.train.max_active = 4;
    cfg
}
