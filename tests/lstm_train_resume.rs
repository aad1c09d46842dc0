//! Claim: the LSTM-RL training path works end to end like the MLP's: a run cut and resumed
//! from `periodic/` (LSTM states included) equals an uninterrupted one (on another thread
//! count), the checkpoint loads as
//! the LSTM network, and evaluation carries the recurrent state within an episode and resets
//! it at the next.

mod common;

use common::metrics::metrics_without_timings;
use throng::agents::CheckpointSpec;
use throng::env::{CrowdEnv, EnvConfig};
use throng::eval::PolicySpec;
use throng::rl::checkpoint::Checkpoint;
use throng::rl::config::BestCheck;
use throng::rl::config::RunConfig;
use throng::rl::{Architecture, DeviceKind};
use throng::sim::builtin_scenarios::Scenario;

fn tiny_config() -> RunConfig {
    let mut cfg = common::train::tiny_resume_config("tiny_lstm");
    cfg.ppo.network = Architecture::Lstm;
    cfg.train.scenario_mix = "random:0.5,circle:0.5".into();
    cfg.train.best_check = BestCheck::Progress;
    cfg.train.best_min_episodes = 1;
    cfg
}

#[test]
fn a_resumed_lstm_run_equals_an_uninterrupted_one_and_evaluates_statefully() {
    let cfg = tiny_config();
    let base = std::env::temp_dir().join(format!("throng-lstm-resume-{}", std::process::id()));
    // the uninterrupted run on one thread, the resumed one on the default pool
    let (_, resumed) = common::train::straight_and_resumed(&cfg, 3, &base, 2, Some(1));
    assert!(resumed.join("periodic/lstm_states.bin").is_file());
    let a = metrics_without_timings(&base.join("straight/metrics.csv"));
    let b = metrics_without_timings(&base.join("resumed/metrics.csv"));
    assert_eq!(a.len(), 5, "header + 4 updates");
    assert_eq!(a, b);

    let device = DeviceKind::Flex.device();
    let fa = Checkpoint::load(&base.join("straight/final"), &device).unwrap();
    let fb = Checkpoint::load(&base.join("resumed/final"), &device).unwrap();
    assert_eq!(fa.net.architecture(), Architecture::Lstm);
    assert_eq!(fa.net.to_sb3_state_dict(), fb.net.to_sb3_state_dict());
    // the best rule checked at the odd-percent prints: the last at 99 % of 768 = 760
    let trainer = std::fs::read_to_string(base.join("straight/periodic/trainer.toml")).unwrap();
    assert!(trainer.contains("last_check = 760\n"), "{trainer}");

    // evaluation: the state carries over within an episode and is reset at the next
    let spec = CheckpointSpec::new(fa, None, DeviceKind::Flex);
    let mut policy = spec.build();
    let mut env = CrowdEnv::new(EnvConfig::evaluation(Scenario::Random, 11), 42).unwrap();
    let obs = env.reset(None);
    policy.reset();
    let first = policy.act(&env, &obs);
    let again = policy.act(&env, &obs);
    assert_ne!(first, again, "the second step saw the first one's state");
    policy.reset();
    assert_eq!(
        policy.act(&env, &obs),
        first,
        "reset starts a fresh episode"
    );
    let _ = std::fs::remove_dir_all(&base);
}
