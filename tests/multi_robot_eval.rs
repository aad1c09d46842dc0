//! `throng eval --robots K`: per-robot and team tables, the same bytes whatever the thread
//! count, and bad input as one line before any file is written.

mod common;

use common::cli::{fresh_dir, throng, throng_with};
use std::collections::BTreeMap;

/// (agent, seed, episode).
type Team = (String, String, String);

fn eval_args(out: &str) -> Vec<&str> {
    vec![
        "eval",
        "--robots",
        "3",
        "--policy",
        "orca",
        "--policy",
        "sfm",
        "--densities",
        "5",
        "--seeds",
        "42,7",
        "--episodes",
        "3",
        "--out",
        out,
        "--force",
    ]
}

#[test]
fn eval_robots_writes_per_robot_rows_and_the_team_success() {
    let dir = fresh_dir("multi-eval", "tables");
    let out = dir.to_str().unwrap();
    let run = throng_with(&eval_args(out), &[("RAYON_NUM_THREADS", "1")]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("| ORCA | 3 | 5 | 6 |"), "{stdout}");
    let episodes = std::fs::read_to_string(dir.join("multi_robot_episodes.csv")).unwrap();
    let rows: Vec<Vec<&str>> = episodes
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    // 2 policies × 2 seeds × 3 episodes × 3 robots
    assert_eq!(rows.len(), 36);
    // per (agent, seed, episode): the team succeeds exactly when every robot is safe at goal
    let mut teams: BTreeMap<Team, Vec<(&str, &str)>> = BTreeMap::new();
    for r in &rows {
        teams
            .entry((r[0].into(), r[3].into(), r[4].into()))
            .or_default()
            .push((r[6], r[10]));
    }
    assert_eq!(teams.len(), 12);
    let mut orca_team = 0;
    for ((agent, _, _), robots) in &teams {
        assert_eq!(robots.len(), 3);
        let all_safe = robots.iter().all(|(o, _)| *o == "safe_success");
        assert!(robots.iter().all(|(_, t)| *t == all_safe.to_string()));
        if agent == "ORCA" && all_safe {
            orca_team += 1;
        }
    }
    let summary = std::fs::read_to_string(dir.join("multi_robot_summary.csv")).unwrap();
    let orca = summary.lines().find(|l| l.starts_with("ORCA,")).unwrap();
    let team: f64 = orca.rsplit(',').next().unwrap().parse().unwrap();
    assert!(
        (team - orca_team as f64 / 6.0).abs() < 1e-4,
        "{orca} vs {orca_team}"
    );
    // the same bytes with two threads
    let again = fresh_dir("multi-eval", "tables2");
    let run = throng_with(
        &eval_args(again.to_str().unwrap()),
        &[("RAYON_NUM_THREADS", "2")],
    );
    assert!(run.status.success());
    assert_eq!(
        std::fs::read_to_string(again.join("multi_robot_episodes.csv")).unwrap(),
        episodes
    );
}

#[test]
fn eval_robots_rejects_bad_input_in_one_line_before_any_file() {
    let dir = fresh_dir("multi-eval", "bad");
    let out = dir.join("never");
    let out = out.to_str().unwrap();
    for (args, needle) in [
        (
            vec!["--robots", "0", "--policy", "orca"],
            "--robots 0 is out of range; use 1 ≤ --robots ≤ 8",
        ),
        (
            vec!["--robots", "9", "--policy", "orca"],
            "--robots 9 is out of range",
        ),
        (
            vec!["--robots", "2", "--policy", "mpc"],
            "MPC reads the world as the single robot",
        ),
        (
            vec![
                "--robots",
                "2",
                "--policy",
                "orca",
                "--scenario",
                "assets/scenarios/real_crowds/zara01.toml",
            ],
            "not a recorded crowd's replay",
        ),
    ] {
        let mut full = vec!["eval", "--out", out, "--episodes", "1", "--seeds", "1"];
        full.extend(args);
        let run = throng(&full);
        let err = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{full:?}");
        assert_eq!(err.trim().lines().count(), 1, "{full:?}: {err}");
        assert!(err.contains(needle), "{full:?}: {err}");
        assert!(!err.contains("panicked"));
        assert!(!std::path::Path::new(out).exists(), "{full:?} wrote {out}");
    }
}

#[test]
fn bench_robots_reports_every_robot_count_beside_the_single_env() {
    let run = throng(&[
        "bench",
        "robots",
        "--densities",
        "5",
        "--robots",
        "1,3",
        "--seconds",
        "0.01",
        "--json",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let rows = v["robots"].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (row, k) in rows.iter().zip([1, 3]) {
        assert_eq!(row["robots"], k);
        assert_eq!(row["n"], 5);
        let env = row["env_steps_per_s"].as_f64().unwrap();
        let robots = row["robot_steps_per_s"].as_f64().unwrap();
        // robots that finished sit out: between one and K robot-steps per env-step
        assert!(
            robots >= env * 0.999 && robots <= env * k as f64 * 1.001,
            "{row}"
        );
        assert!(row["single_robot_env_steps_per_s"].as_f64().unwrap() > 0.0);
    }
    let bad = throng(&["bench", "robots", "--robots", "9", "--seconds", "0.01"]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success());
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(
        err.contains("9 robots requested; use 1 ≤ --robots ≤ 8"),
        "{err}"
    );
}
