//! Claim (issue 11): `throng record` and `throng inspect` take an LSTM checkpoint, and each
//! recording replays the episode the sweep measured: the recurrent state starts fresh at the
//! recorded episode exactly as it does in `eval`, so outcome, length and collisions agree.

mod common;

use common::cli::throng_ok;
use std::path::Path;
use throng::rl::Architecture;
use throng::rl::DeviceKind;
use throng::rl::config::RunConfig;
use throng::rl::train::{TrainOptions, train};

/// A small LSTM policy trained for 4 updates: far from good, so its episodes differ.
fn tiny_lstm(out: &Path) {
    let mut cfg: RunConfig = toml::from_str("name = \"tiny_lstm\"").unwrap();
    cfg.ppo.network = Architecture::Lstm;
    cfg.ppo.n_envs = 4;
    cfg.ppo.n_steps = 48;
    cfg.ppo.batch_size = 64;
    cfg.ppo.n_epochs = 2;
    cfg.train.total_timesteps = 4 * 48 * 4;
    let opts = TrainOptions {
        seed: 5,
        out: out.to_path_buf(),
        device: DeviceKind::Flex,
        resume: false,
        max_updates: None,
        write: true,
        stop: Default::default(),
    };
    train(&cfg, &opts, &mut |_| {}).unwrap();
}

/// `episodes.csv` rows of one cell: episode → (outcome, steps, collisions, freezing steps).
fn sweep_rows(csv_path: &Path) -> Vec<(String, String, String, String)> {
    let mut r = csv::Reader::from_path(csv_path).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (o, s, c, f) = (
        col("outcome"),
        col("steps"),
        col("collisions"),
        col("freezing_steps"),
    );
    r.records()
        .map(|x| x.unwrap())
        .map(|x| {
            let t = |i: usize| x[i].to_string();
            (t(o), t(s), t(c), t(f))
        })
        .collect()
}

#[test]
fn lstm_recordings_replay_the_episodes_of_the_sweep() {
    let tmp = std::env::temp_dir().join(format!("throng-lstm-record-{}", std::process::id()));
    tiny_lstm(&tmp.join("run"));
    let policy = tmp.join("run/final");
    let policy = policy.to_str().unwrap();
    let results = tmp.join("results");
    throng_ok(&[
        "eval",
        "--policy",
        policy,
        "--densities",
        "11",
        "--seeds",
        "42",
        "--episodes",
        "6",
        "--out",
        results.to_str().unwrap(),
    ]);
    let sweep = sweep_rows(&results.join("episodes.csv"));
    assert_eq!(sweep.len(), 6);

    // record episodes 0..6 of the cell, then compare each with the sweep's row
    let rec = tmp.join("rec");
    throng_ok(&[
        "record",
        "--policy",
        policy,
        "--density",
        "11",
        "--seed",
        "42",
        "--episodes",
        "6",
        "--out",
        rec.to_str().unwrap(),
    ]);
    let mut files: Vec<_> = std::fs::read_dir(&rec)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "rrd"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 6, "{files:?}");
    let mut outcomes = std::collections::BTreeSet::new();
    for f in &files {
        let rrd = common::rrd::read(f);
        let prop = |k: &'static str| rrd.text("__properties/episode", k.into()).unwrap();
        let e: usize = prop("episode").parse().unwrap();
        let (outcome, steps, collisions, freezing) = &sweep[e];
        assert_eq!(&prop("outcome"), outcome, "episode {e}");
        assert_eq!(&prop("steps"), steps, "episode {e}");
        assert_eq!(&prop("collisions"), collisions, "episode {e}");
        assert_eq!(&prop("freezing_steps"), freezing, "episode {e}");
        outcomes.insert(sweep[e].clone());
    }
    // the comparison means something only if the episodes differ
    assert!(outcomes.len() > 1, "all six episodes alike: {outcomes:?}");

    // inspect records the sweep's failures with the same outcomes
    let triage = tmp.join("triage");
    throng_ok(&[
        "inspect",
        "--policy",
        policy,
        "--densities",
        "11",
        "--seeds",
        "42",
        "--episodes",
        "6",
        "--max-failures",
        "6",
        "--recordings",
        triage.to_str().unwrap(),
    ]);
    let index = std::fs::read_dir(&triage)
        .unwrap()
        .map(|e| e.unwrap().path().join("index.csv"))
        .find(|p| p.is_file())
        .expect("an index.csv");
    let mut r = csv::Reader::from_path(&index).unwrap();
    let h = r.headers().unwrap().clone();
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let failures: Vec<_> = r.records().map(|x| x.unwrap()).collect();
    // at least every episode with a contact or a timeout (freezing adds more)
    let expected = sweep
        .iter()
        .filter(|(o, _, c, _)| c != "0" || o == "timeout")
        .count();
    assert!(
        failures.len() >= expected,
        "{} < {expected}",
        failures.len()
    );
    for row in &failures {
        let e: usize = row[col("episode")].parse().unwrap();
        assert_eq!(row[col("outcome")], sweep[e].0, "episode {e}");
        assert_eq!(row[col("steps")], sweep[e].1, "episode {e}");
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
