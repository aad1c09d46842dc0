//! `throng record --robots K`: every robot under its own subtree, one row per step it took part
//! in, at the positions the evaluation's run of the same episode had, and an end event naming
//! each robot and its outcome.

mod common;

use common::cli::{fresh_dir, throng};
use common::rrd;
use glam::Vec2;
use rerun::Points2D;
use rerun::components::Position2D;
use throng::env::MultiCrowdEnv;
use throng::eval::multi_robot::run_team_episodes_watched;
use throng::eval::sweep::SweepConfig;
use throng::eval::{Baseline, BaselineSpec};
use throng::viz::rerun_recording::entity_paths as paths;

#[test]
fn a_team_recording_holds_every_robot_as_the_evaluation_ran_it() {
    let dir = fresh_dir("multi-rec", "orca");
    let file = dir.join("orca3.rrd");
    let out = throng(&[
        "record",
        "--robots",
        "3",
        "--policy",
        "orca",
        "--density",
        "11",
        "--seed",
        "42",
        "--episode",
        "1",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );

    // the same cell, in process: env seed 42, episodes 0 and 1, one ORCA per robot
    let cfg = SweepConfig {
        densities: vec![11],
        seeds: vec![42],
        episodes: 2,
        ..SweepConfig::default()
    };
    let mut env = MultiCrowdEnv::new(cfg.env_config(11), 3, 42).unwrap();
    let spec = BaselineSpec::new(Baseline::Orca);
    let mut truth: Vec<Vec<Vec2>> = vec![Vec::new(); 3];
    let ended = run_team_episodes_watched(&spec, &mut env, 42, 2, &|| {}, &mut |e, env, step| {
        if e != 1 {
            return;
        }
        match step {
            None => (0..3).for_each(|k| truth[k].push(env.body(k).pos)),
            Some(s) => s.robots.iter().for_each(|r| truth[r.robot].push(r.pos)),
        }
    });

    let rrd = rrd::read(&file);
    let entities = rrd.entity_paths();
    for (k, robot_truth) in truth.iter().enumerate() {
        for leaf in ["body", "goal", "trail", "zones"] {
            let p = format!("/{}", paths::team_robot(k, leaf));
            assert!(entities.contains(&p), "{p} missing from {entities:?}");
        }
        let body = rrd.rows::<Position2D>(
            &paths::team_robot(k, "body"),
            Points2D::descriptor_positions().component,
        );
        // one row per step the robot took part in: 0 (after reset) to the step it ended at
        let steps = ended[1].robots[k].steps as i64;
        assert_eq!(
            body.keys().copied().collect::<Vec<_>>(),
            (0..=steps).collect::<Vec<_>>()
        );
        let logged: Vec<Vec2> = body
            .values()
            .map(|v| Vec2::from_array(v[0].0.into()))
            .collect();
        assert_eq!(&logged, robot_truth, "robot {k}");
    }
    let events = rrd.texts(paths::EVENTS, rerun::TextLog::descriptor_text().component);
    for r in &ended[1].robots {
        let want = format!(
            "robot_{} ended: {} after {} steps",
            r.robot,
            r.outcome.name(),
            r.steps
        );
        assert!(events.contains(&want), "{want} not in {events:?}");
    }
}

#[test]
fn record_robots_rejects_bad_input_in_one_line() {
    let dir = fresh_dir("multi-rec", "bad");
    let file = dir.join("never.rrd");
    for (args, needle) in [
        (
            vec!["--robots", "9", "--policy", "orca"],
            "--robots 9 is out of range",
        ),
        (
            vec!["--robots", "2", "--policy", "mpc"],
            "MPC reads the world as the single robot",
        ),
        (
            vec!["--robots", "2", "--policy", "orca", "--episodes", "2"],
            "names one file but 2 episodes",
        ),
    ] {
        let mut full = vec!["record", "--out", file.to_str().unwrap()];
        full.extend(args);
        let run = throng(&full);
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{full:?}");
        assert_eq!(err.trim().lines().count(), 1, "{full:?}: {err}");
        assert!(err.contains(needle), "{full:?}: {err}");
        assert!(!file.exists());
    }
}

#[test]
fn the_failure_index_names_the_robot_that_failed() {
    let dir = fresh_dir("multi-rec", "triage");
    let out = dir.join("eval");
    let recs = dir.join("recs");
    let run = throng(&[
        "eval",
        "--robots",
        "3",
        "--policy",
        "sfm",
        "--densities",
        "11",
        "--seeds",
        "42",
        "--episodes",
        "4",
        "--out",
        out.to_str().unwrap(),
        "--record-failures",
        "--recordings",
        recs.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    // the sweep's rows: per episode, the first robot (by index) not safe at its goal
    let episodes = std::fs::read_to_string(out.join("multi_robot_episodes.csv")).unwrap();
    let mut first_failed: std::collections::BTreeMap<String, (String, String)> = Default::default();
    for line in episodes.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[6] != "safe_success" && !first_failed.contains_key(f[4]) {
            first_failed.insert(
                f[4].to_string(),
                (format!("robot_{}", f[5]), f[6].to_string()),
            );
        }
    }
    assert!(
        !first_failed.is_empty(),
        "SFM robots all succeeded: pick another cell"
    );
    let index = std::fs::read_to_string(recs.join("sfm_robots3").join("index.csv")).unwrap();
    let rows: Vec<Vec<&str>> = index
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), first_failed.len());
    for r in rows {
        let (robot, outcome) = &first_failed[r[3]];
        assert_eq!(
            (r[4], r[5]),
            (robot.as_str(), outcome.as_str()),
            "episode {}",
            r[3]
        );
        assert!(recs.join("sfm_robots3").join(r[7]).exists());
        assert!(r[8].starts_with("throng record --robots 3 --policy sfm --density 11 --seed 42"));
    }
}

#[test]
fn inspect_robots_records_the_failed_team_episodes() {
    let dir = fresh_dir("multi-rec", "inspect");
    let recs = dir.join("recs");
    let run = throng(&[
        "inspect",
        "--robots",
        "3",
        "--policy",
        "sfm",
        "--densities",
        "11",
        "--seeds",
        "42",
        "--episodes",
        "4",
        "--recordings",
        recs.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let index = std::fs::read_to_string(recs.join("sfm_robots3").join("index.csv")).unwrap();
    let rows: Vec<&str> = index.lines().skip(1).collect();
    assert!(!rows.is_empty());
    for row in rows {
        let f: Vec<&str> = row.split(',').collect();
        assert!(f[4].starts_with("robot_"), "{row}");
        assert!(recs.join("sfm_robots3").join(f[7]).exists(), "{row}");
    }
    let bad = throng(&[
        "inspect",
        "--robots",
        "0",
        "--policy",
        "orca",
        "--recordings",
        recs.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("--robots 0 is out of range"), "{err}");
}
