//! Scenario files: every shipped file loads, and each kind of bad file is rejected with one
//! line that names the key and the problem.

use std::path::{Path, PathBuf};
use throng::sim::obstacles::{ObstacleShape, signed_area2};
use throng::sim::scenario_files::{ScenarioFileError, load_scenario_file, parse_scenario};

const BASE: &str = r#"
schema = "throng.scenario/1"
name = "base"

[arena]
min = [-2.0, -2.0]
max = [2.0, 2.0]

[[obstacle]]
kind = "circle"
center = [0.0, 0.0]
radius = 0.5

[region.left]
kind = "box"
min = [-1.8, -1.0]
max = [-1.0, 1.0]

[region.right]
kind = "box"
min = [1.0, -1.0]
max = [1.8, 1.0]

[robot]
start = [-1.5, -1.5]
goal = [1.5, 1.5]

[[ped_group]]
name = "walkers"
count = 4
spawn = { region = "left" }
goal = { region = "right" }
"#;

fn parse(text: &str) -> Result<throng::sim::scenario_files::ScenarioFile, ScenarioFileError> {
    parse_scenario(text, Path::new("test.toml"))
}

/// The message of a rejected file, checked to be one line.
fn rejected(text: &str) -> String {
    let msg = parse(text)
        .expect_err("the file should be rejected")
        .to_string();
    assert!(!msg.contains('\n'), "message spans lines: {msg}");
    assert!(msg.starts_with("test.toml"), "{msg}");
    msg
}

#[test]
fn base_file_is_accepted() {
    let f = parse(BASE).unwrap();
    assert_eq!(f.max_pedestrians(), 4);
    assert_eq!(f.obstacles.len(), 1);
}

#[test]
fn every_shipped_scenario_loads() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            load_scenario_file(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 4, "only {n} scenario files shipped");
    let b = load_scenario_file(&dir.join("bottleneck_40.toml")).unwrap();
    assert_eq!(b.max_pedestrians(), 40);
}

#[test]
fn unknown_key_is_named_with_its_line() {
    let msg = rejected(&BASE.replace("[robot]\n", "[robot]\nspeeed = 1.0\n"));
    let line = BASE.lines().position(|l| l == "[robot]").unwrap() + 2;
    assert!(msg.contains("unknown field `speeed`"), "{msg}");
    assert!(msg.starts_with(&format!("test.toml:{line}:")), "{msg}");
    let msg = rejected(&format!("{BASE}\n[sensors]\nlidar = 3\n"));
    assert!(msg.contains("unknown field `sensors`"), "{msg}");
    // `[observation]` is known; a lidar that is not a `{ rays, range }` table is a type error
    let msg = rejected(&format!("{BASE}\n[observation]\nlidar = 3\n"));
    assert!(
        msg.contains("{ rays, range }") && !msg.contains('\n'),
        "{msg}"
    );
    let msg = rejected(&BASE.replace("radius = 0.5", "radius = 0.5\nheight = 2.0"));
    assert!(msg.contains("unknown field `height`"), "{msg}");
}

#[test]
fn wrong_schema_is_rejected() {
    let msg = rejected(&BASE.replace("throng.scenario/1", "throng.scenario/9"));
    assert!(
        msg.contains("schema") && msg.contains("throng.scenario/1"),
        "{msg}"
    );
}

#[test]
fn spawn_region_inside_an_obstacle_is_rejected() {
    let text = BASE.replace(
        "spawn = { region = \"left\" }",
        "spawn = { region = \"core\" }",
    ) + "\n[region.core]\nkind = \"circle\"\ncenter = [0.0, 0.0]\nradius = 0.3\n";
    let msg = rejected(&text);
    assert!(msg.contains("ped_group[0].spawn"), "{msg}");
    assert!(msg.contains("lies inside obstacle[0]"), "{msg}");
}

#[test]
fn region_outside_the_arena_is_rejected() {
    let msg = rejected(&BASE.replace("max = [1.8, 1.0]", "max = [2.5, 1.0]"));
    assert!(
        msg.contains("region.right") && msg.contains("outside the arena"),
        "{msg}"
    );
}

#[test]
fn goal_inside_an_obstacle_is_rejected() {
    let msg = rejected(&BASE.replace("goal = [1.5, 1.5]", "goal = [0.2, 0.1]"));
    assert!(
        msg.contains("robot.goal") && msg.contains("inside obstacle[0]"),
        "{msg}"
    );
    let msg = rejected(&BASE.replace(
        "goal = { region = \"right\" }",
        "waypoints = [[1.5, 0.0], [0.0, 0.3]]",
    ));
    assert!(
        msg.contains("ped_group[0].waypoints[1]") && msg.contains("inside obstacle[0]"),
        "{msg}"
    );
}

#[test]
fn a_crowd_that_cannot_be_placed_fails_loudly() {
    // 0.8 × 2 m holds far fewer than 60 bodies 0.3 m apart.
    let msg = rejected(&BASE.replace("count = 4", "count = 60"));
    assert!(msg.contains("ped_group[0].spawn"), "{msg}");
    assert!(msg.contains("max_sampling_tries = 100"), "{msg}");
}

#[test]
fn unknown_region_and_bad_values_are_named() {
    let msg = rejected(&BASE.replace("region = \"right\"", "region = \"rigth\""));
    assert!(
        msg.contains("ped_group[0].goal") && msg.contains("'rigth'"),
        "{msg}"
    );
    let msg = rejected(&BASE.replace("radius = 0.5", "radius = -0.5"));
    assert!(msg.contains("obstacle[0].radius"), "{msg}");
    let msg = rejected(&BASE.replace("count = 4", "count = [5, 2]"));
    assert!(msg.contains("ped_group[0].count"), "{msg}");
    let msg = rejected(&BASE.replace("count = 4", "count = 4\non_goal = \"vanish\""));
    assert!(msg.contains("ped_group[0].on_goal"), "{msg}");
    let msg = rejected(&BASE.replace("start = [-1.5, -1.5]", "start = \"left\""));
    assert!(msg.contains("expected [x, y] or { region"), "{msg}");
    let msg = rejected("schema = ");
    assert!(msg.starts_with("test.toml:1:"), "{msg}");
}

#[test]
fn clockwise_polygons_are_normalised_counter_clockwise() {
    let text = BASE.replace(
        "kind = \"circle\"\ncenter = [0.0, 0.0]\nradius = 0.5",
        "kind = \"polyline\"\nclosed = true\npoints = [[-0.3, -0.3], [-0.3, 0.3], [0.3, 0.3], [0.3, -0.3]]",
    );
    let f = parse(&text).unwrap();
    let ObstacleShape::Polyline { points, closed } = &f.obstacles[0] else {
        panic!("not a polyline");
    };
    assert!(*closed && signed_area2(points) > 0.0, "{points:?}");
    // and it is solid: a point inside has negative clearance
    assert!(f.obstacle_bodies()[0].clearance(glam::Vec2::ZERO, 0.0) < 0.0);
}

#[test]
fn unreadable_file_is_one_line() {
    let e = load_scenario_file(Path::new("/nonexistent/x.toml")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("/nonexistent/x.toml: cannot read"),
        "{e}"
    );
}

#[test]
fn robot_kinematics_are_read_and_bad_limits_named() {
    use throng::sim::kinematics::{Kinematics, UnicycleLimits};
    let with = |k: &str| {
        BASE.replace(
            "goal = [1.5, 1.5]\n",
            &format!("goal = [1.5, 1.5]\nkinematics = {k}\n"),
        )
    };
    assert_eq!(parse(BASE).unwrap().robot.kinematics, Kinematics::Holonomic);
    let f = parse(&with("{ model = \"unicycle\", w_max = 2.0 }")).unwrap();
    assert_eq!(
        f.robot.kinematics,
        Kinematics::Unicycle(UnicycleLimits {
            w_max: 2.0,
            ..Default::default()
        })
    );
    for (k, needle) in [
        ("{ model = \"unicycle\", v_max = 0.0 }", "v_max = 0"),
        (
            "{ model = \"unicycle\", alpha_max = -1.0 }",
            "alpha_max = -1",
        ),
        (
            "{ model = \"diff_drive\", wheel_base = 0.0 }",
            "wheel_base = 0",
        ),
        (
            "{ model = \"diff_drive\", wheel_accel_max = 0.0 }",
            "wheel_accel_max = 0",
        ),
        ("{ model = \"tank\" }", "tank"),
        ("{ model = \"unicycle\", vmax = 1.0 }", "vmax"),
    ] {
        let msg = rejected(&with(k));
        assert!(msg.contains(needle), "{k}: {msg}");
    }
}
