//! SARL and DS-RNN train (fused learners, and burn autodiff as their check): a run cut after one
//! update and resumed from `periodic/` equals the uninterrupted run bit for bit, the
//! checkpoints hold the configured network, training moved its parameters, it does not depend
//! on the thread count, and the fused and autodiff learners agree on an update.

mod common;

use common::metrics::metrics_without_timings;
use rand::SeedableRng;
use throng::rl::DeviceKind;
use throng::rl::checkpoint::Checkpoint;
use throng::rl::config::RunConfig;
use throng::rl::networks::Architecture;
use throng::rl::ppo::sb3_init::initial_network;
use throng::rl::train::{TrainOptions, train};

fn tiny(network: &str, best_check: &str) -> RunConfig {
    tiny_with(network, best_check, "fused")
}

fn tiny_with(network: &str, best_check: &str, learner: &str) -> RunConfig {
    toml::from_str(&format!(
        "name = \"tiny\"\n[ppo]\nnetwork = \"{network}\"\nlearner = \"{learner}\"\nn_envs = 2\nn_steps = 32\n\
         batch_size = 32\nn_epochs = 2\n[train]\ntotal_timesteps = 192\ncheckpoint_every = 64\n\
         n_slots = 4\nmin_active = 2\nmax_active = 4\nbest_check = \"{best_check}\"\nbest_min_episodes = 1\n"
    ))
    .unwrap()
}

fn opts(dir: &std::path::Path, name: &str) -> TrainOptions {
    TrainOptions {
        seed: 3,
        out: dir.join(name),
        device: DeviceKind::Flex,
        resume: false,
        max_updates: None,
        write: true,
        stop: Default::default(),
    }
}

fn resumed_equals_straight(network: &str, best_check: &str, arch: Architecture) {
    let cfg = tiny(network, best_check);
    let base = std::env::temp_dir().join(format!("throng-attn-{network}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    train(&cfg, &opts(&base, "straight"), &mut |_| {}).unwrap();
    let cut = TrainOptions {
        max_updates: Some(1),
        ..opts(&base, "resumed")
    };
    train(&cfg, &cut, &mut |_| {}).unwrap();
    let resumed = TrainOptions {
        resume: true,
        ..opts(&base, "resumed")
    };
    train(&cfg, &resumed, &mut |_| {}).unwrap();
    let a = metrics_without_timings(&base.join("straight/metrics.csv"));
    let b = metrics_without_timings(&base.join("resumed/metrics.csv"));
    assert_eq!(a.len(), 4, "header + 3 updates");
    assert_eq!(a, b, "{network}: resumed metrics differ");
    let device = DeviceKind::Flex.device();
    let fa = Checkpoint::load(&base.join("straight/final"), &device).unwrap();
    let fb = Checkpoint::load(&base.join("resumed/final"), &device).unwrap();
    assert_eq!(fa.net.architecture(), arch);
    assert!(
        fa.net.to_sb3_state_dict() == fb.net.to_sb3_state_dict(),
        "{network}: resumed final weights differ"
    );
    // the run changed the network it started from (the seed's init, docs/reference-mode.md §11.3 ortho init)
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(0);
    let other = initial_network(arch, &cfg.ppo, &mut rng, &device).unwrap();
    assert!(fa.net.to_sb3_state_dict() != other.to_sb3_state_dict());
    let obs = vec![[0.3f32; 115]];
    assert_eq!(fa.act_batch(&obs, &device), fb.act_batch(&obs, &device));
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn sarl_resumed_run_equals_an_uninterrupted_one() {
    resumed_equals_straight("sarl", "progress", Architecture::Sarl);
}

#[test]
fn ds_rnn_resumed_run_equals_an_uninterrupted_one() {
    resumed_equals_straight("ds_rnn", "every_step", Architecture::DsRnn);
}

/// The first update's losses (column 5: policy, 6: value) of `learner`.
fn first_update_losses(network: &str, learner: &str) -> (f64, f64) {
    let mut cfg = tiny_with(network, "interval", learner);
    cfg.train.total_timesteps = 64;
    let base = std::env::temp_dir().join(format!(
        "throng-attn-{network}-{learner}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&base);
    train(&cfg, &opts(&base, "run"), &mut |_| {}).unwrap();
    let text = std::fs::read_to_string(base.join("run/metrics.csv")).unwrap();
    let row: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|c| c.parse().unwrap())
        .collect();
    let _ = std::fs::remove_dir_all(&base);
    (row[5], row[6])
}

#[test]
fn fused_and_autodiff_learners_agree_on_an_update() {
    for network in ["sarl", "ds_rnn"] {
        let (pf, vf) = first_update_losses(network, "fused");
        let (pb, vb) = first_update_losses(network, "burn");
        assert!(
            (pf - pb).abs() <= 1e-3 * pb.abs().max(1e-3),
            "{network}: policy {pf} vs {pb}"
        );
        assert!(
            (vf - vb).abs() <= 1e-3 * vb.abs(),
            "{network}: value {vf} vs {vb}"
        );
    }
}

#[test]
fn resuming_with_another_network_is_one_error_line() {
    let dir = std::env::temp_dir().join(format!("throng-attn-mismatch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let cfg = tiny("ds_rnn", "interval");
    let cut = TrainOptions {
        max_updates: Some(1),
        ..opts(&dir, "run")
    };
    train(&cfg, &cut, &mut |_| {}).unwrap();
    let other = tiny("sarl", "interval");
    let resumed = TrainOptions {
        resume: true,
        ..opts(&dir, "run")
    };
    let err = train(&other, &resumed, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("ds_rnn") && err.contains("sarl") && !err.contains('\n'),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn attention_training_is_the_same_on_one_or_three_threads() {
    for network in ["sarl", "ds_rnn"] {
        let cfg = tiny(network, "every_step");
        let base = std::env::temp_dir().join(format!(
            "throng-attn-threads-{network}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&base);
        for (threads, name) in [(1, "one"), (3, "three")] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| train(&cfg, &opts(&base, name), &mut |_| {}))
                .unwrap();
        }
        assert_eq!(
            metrics_without_timings(&base.join("one/metrics.csv")),
            metrics_without_timings(&base.join("three/metrics.csv")),
            "{network}"
        );
        let device = DeviceKind::Flex.device();
        let a = Checkpoint::load(&base.join("one/final"), &device).unwrap();
        let b = Checkpoint::load(&base.join("three/final"), &device).unwrap();
        assert!(
            a.net.to_sb3_state_dict() == b.net.to_sb3_state_dict(),
            "{network}"
        );
        let _ = std::fs::remove_dir_all(&base);
    }
}
