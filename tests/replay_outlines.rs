//! The obstacle outlines drawn on the UCY scenes (`assets/scenarios/real_crowds/outlined/`):
//! they cover ground the recordings do not walk, the robot's tasks avoid them, their lidar
//! twins differ by the sensor only, and the lidar policies run on them.

mod common;

use common::cli::{assert_ok, fresh_dir, shipped_scenario, throng};
use std::path::Path;
use std::sync::Arc;
use throng::env::{CrowdEnv, EnvConfig};
use throng::sim::obstacles::Obstacle;
use throng::sim::scenario_files::{ScenarioFile, load_scenario_file};

const SCENES: [&str; 5] = ["zara01", "zara02", "zara03", "students001", "students003"];

fn load(kind: &str, scene: &str) -> ScenarioFile {
    let p = shipped_scenario(&format!("real_crowds/{kind}/{scene}.toml"));
    load_scenario_file(Path::new(&p)).unwrap_or_else(|e| panic!("{e}"))
}

/// The file's obstacles in their parry2d form.
fn obstacles_of(file: &ScenarioFile) -> Vec<Obstacle> {
    file.obstacles
        .iter()
        .enumerate()
        .map(|(i, s)| Obstacle::new(i, s.clone()))
        .collect()
}

#[test]
fn outlines_cover_ground_the_recording_does_not_walk() {
    for scene in SCENES {
        let file = load("outlined", scene);
        let spec = file.replay.as_ref().unwrap();
        assert!(!file.obstacles.is_empty(), "{scene}");
        let obstacles = obstacles_of(&file);
        let (mut rows, mut inside) = (0usize, 0usize);
        for track in &spec.recording.tracks {
            for &p in &track.points {
                rows += 1;
                let q = spec.to_scene(p);
                inside += usize::from(obstacles.iter().any(|o| o.project(q).distance < 0.0));
            }
        }
        eprintln!("{scene}: {inside} of {rows} rows inside an outline");
        // the headers promise at most 8 rows, under 0.2 %
        assert!(
            inside <= 8 && (inside as f64) < 0.002 * rows as f64,
            "{scene}: {inside}"
        );
        // and the outlines are not slivers: each covers at least 1 scene unit²
        for o in &obstacles {
            let pts = o.outline();
            let area = throng::sim::obstacles::signed_area2(&pts).abs() / 2.0;
            assert!(area > 1.0, "{scene}: obstacle {} has area {area}", o.index);
        }
    }
}

#[test]
fn robot_tasks_keep_clear_of_the_outlines() {
    for scene in SCENES {
        let file = Arc::new(load("outlined", scene));
        let obstacles = obstacles_of(&file);
        let radius = file.robot.radius;
        let mut env = CrowdEnv::new(EnvConfig::from_file(file), 8).unwrap();
        for _ in 0..20 {
            env.reset(None);
            let task = env.replay_task().unwrap();
            for p in [task.start, task.goal] {
                for o in &obstacles {
                    assert!(
                        o.clearance(p, radius) > 0.0,
                        "{scene}: {p} in obstacle {}",
                        o.index
                    );
                }
            }
        }
    }
}

#[test]
fn the_lidar_twins_differ_by_the_sensor_and_the_name_only() {
    for scene in SCENES {
        let (plain, lidar) = (load("outlined", scene), load("outlined_lidar", scene));
        assert_eq!(plain.obstacles, lidar.obstacles, "{scene}");
        let (a, b) = (plain.replay.unwrap(), lidar.replay.unwrap());
        // the same recording (read through another folder) and the same replay settings
        assert!(a.recording.tracks == b.recording.tracks, "{scene}");
        assert_eq!(a.recording.name, b.recording.name);
        assert_eq!(
            (a.scale, a.t0, a.duration, a.distance, a.reactive),
            (b.scale, b.t0, b.duration, b.distance, b.reactive)
        );
        assert_eq!(plain.arena, lidar.arena, "{scene}");
        assert_eq!(plain.max_steps, lidar.max_steps, "{scene}");
        assert_eq!(lidar.name, format!("{}_lidar", plain.name));
        assert!(plain.lidar.is_none() && lidar.lidar.is_some(), "{scene}");
    }
}

#[test]
fn the_lidar_policy_runs_on_an_outlined_scene() {
    let d = fresh_dir("replay_outlines", "eval");
    let policy =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/policies/pss_social_lidar/seed_42");
    let out = throng(&[
        "eval",
        "--policy",
        policy.to_str().unwrap(),
        "--scenario",
        &shipped_scenario("real_crowds/outlined_lidar/zara01.toml"),
        "--seeds",
        "1",
        "--episodes",
        "2",
        "--out",
        d.join("eval").to_str().unwrap(),
    ]);
    assert_ok(&out);
    let episodes = std::fs::read_to_string(d.join("eval/episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 3, "{episodes}");
    let _ = std::fs::remove_dir_all(&d);
}
