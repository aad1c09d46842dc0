//! The anticipatory (time-to-collision) pedestrian model of Karamouzas, Skinner & Guy (2014) on
//! hand cases (docs/realism.md §8): two walkers on a collision course make room before contact
//! and never overlap; a walker alone walks straight to its goal at its preferred speed; a
//! neighbour beyond the cut-off changes nothing, bit for bit; and the model steers file
//! pedestrians in the world through `model = "ttc"` and a `[crowd] params` set.

use glam::Vec2;
use std::path::Path;
use std::sync::Arc;
use throng::env::{CrowdEnv, EnvConfig};
use throng::eval::realism::walker::{Body, Stepper};
use throng::sim::builtin_scenarios::Scenario;
use throng::sim::crowd_params::{CrowdParams, TtcCrowd, load_crowd_params};
use throng::sim::pedestrian_model::PedestrianModel;
use throng::sim::scenario_files::parse_scenario;

fn published() -> CrowdParams {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/crowds/ttc_published.toml");
    load_crowd_params(&p).unwrap_or_else(|e| panic!("{e}"))
}

/// Steps walkers `bodies` (each with its goal) together for `steps` steps of throng's physics,
/// each steered by the model among the others; returns every step's states.
fn walk(stepper: &Stepper, start: &[(Body, Vec2)], v0: f64, steps: usize) -> Vec<Vec<Body>> {
    let mut bodies: Vec<Body> = start.iter().map(|b| b.0).collect();
    let mut out = Vec::with_capacity(steps);
    for _ in 0..steps {
        let next: Vec<Body> = (0..bodies.len())
            .map(|i| {
                let others: Vec<Body> = (0..bodies.len())
                    .filter(|&j| j != i)
                    .map(|j| bodies[j])
                    .collect();
                let n = stepper.action(bodies[i], start[i].1, v0, &others);
                stepper.integrate(bodies[i], &n)
            })
            .collect();
        bodies = next;
        out.push(bodies.clone());
    }
    out
}

fn body(x: f32, y: f32, vx: f32, vy: f32) -> Body {
    Body {
        pos: Vec2::new(x, y),
        vel: Vec2::new(vx, vy),
    }
}

#[test]
fn the_shipped_set_is_the_published_constants() {
    assert_eq!(published(), CrowdParams::Ttc(TtcCrowd::paper()));
    let CrowdParams::Ttc(t) = published() else {
        unreachable!()
    };
    // k 1.5 m² at 0.5 units per metre, τ0 3 s, ξ 0.54 s
    assert_eq!((t.k, t.tau0, t.xi), (1.5 * 0.25, 3.0, 0.54));
}

#[test]
fn head_on_walkers_make_room_before_contact_and_never_overlap() {
    let stepper = Stepper::new(&published());
    // 4 units apart, 0.05 off each other's line (well inside the 0.3 of two bodies)
    let start = [
        (body(-2.0, 0.025, 0.5, 0.0), Vec2::new(4.0, 0.025)),
        (body(2.0, -0.025, -0.5, 0.0), Vec2::new(-4.0, -0.025)),
    ];
    let run = walk(&stepper, &start, 0.5, 120);
    let sep = |s: &[Body]| s[0].pos.distance(s[1].pos);
    let lateral = |s: &[Body]| s[0].pos.y - s[1].pos.y;
    let min = run.iter().map(|s| sep(s)).fold(f32::INFINITY, f32::min);
    assert!(min > 0.3, "the bodies overlap: closest {min}");
    // while they are still more than two body widths (0.6) apart, they have stepped aside:
    // the lateral gap has grown well beyond the 0.05 they started with, each to its own side
    let early = run
        .iter()
        .find(|s| s[0].pos.x >= s[1].pos.x - 0.6)
        .expect("they meet");
    eprintln!(
        "closest {min:.3}, lateral gap {:.3} at {:.3} apart",
        lateral(early),
        sep(early)
    );
    assert!(sep(early) > 0.6 - 1e-6);
    assert!(lateral(early) > 0.15, "lateral gap {}", lateral(early));
    assert!(early[0].pos.y > 0.025 && early[1].pos.y < -0.025);
    // … and the gap grew steadily on the way there
    let before = &run[10];
    assert!(lateral(before) > 0.05 && lateral(before) < lateral(early));
    // they pass and walk on
    let last = run.last().unwrap();
    assert!(last[0].pos.x > 1.5 && last[1].pos.x < -1.5, "{last:?}");
}

#[test]
fn a_walker_alone_walks_straight_at_its_preferred_speed() {
    let stepper = Stepper::new(&published());
    let goal = Vec2::new(20.0, 0.0);
    let run = walk(&stepper, &[(body(0.0, 0.0, 0.0, 0.0), goal)], 0.5, 60);
    for (k, s) in run.iter().enumerate() {
        assert_eq!((s[0].pos.y, s[0].vel.y), (0.0, 0.0), "step {k}");
        assert!(
            s[0].vel.x > 0.0 && s[0].vel.x <= 0.5 + 1e-6,
            "step {k}: {:?}",
            s[0]
        );
    }
    // after 2 s (3.7 ξ) within 3 %, after 6 s within 0.1 % of 0.5 units/s
    assert!((run[19][0].vel.x - 0.5).abs() < 0.015, "{:?}", run[19][0]);
    assert!((run[59][0].vel.x - 0.5).abs() < 5e-4, "{:?}", run[59][0]);
}

#[test]
fn a_neighbour_beyond_the_cut_off_changes_nothing() {
    let stepper = Stepper::new(&published());
    let goal = Vec2::new(20.0, 0.0);
    let me = (body(0.0, 0.0, 0.5, 0.0), goal);
    let alone = walk(&stepper, &[me], 0.5, 10);
    let with = |other: Body, steps: usize| {
        walk(
            &stepper,
            &[me, (other, other.pos + other.vel * 100.0)],
            0.5,
            steps,
        )
    };
    let mine = |run: Vec<Vec<Body>>| run.into_iter().map(|s| s[0]).collect::<Vec<_>>();
    let alone: Vec<Body> = alone.into_iter().map(|s| s[0]).collect();
    // walking alongside at the same velocity: no relative motion, no collision course
    assert_eq!(mine(with(body(0.0, 0.5, 0.5, 0.0), 10)), alone);
    // crossing well behind: the paths never come within two radii
    assert_eq!(mine(with(body(-2.0, -2.0, 0.0, 0.5), 10)), alone);
    // walking away behind on the same line
    assert_eq!(mine(with(body(-1.0, 0.0, -0.5, 0.0), 10)), alone);
    // standing on the path 4.9 ahead: contact in (4.9 − 0.3)/0.5 = 9.2 s > max_ttc (5 s), and
    // still over 8 s after the 10 steps
    let post = body(4.9, 0.0, 0.0, 0.0);
    assert_eq!(mine(with(post, 10)), alone);
    // beyond the neighbour horizon (5 units) for the 10 steps, though contact is 4.5 s away
    assert_eq!(mine(with(body(7.0, 0.0, -1.0, 0.0), 10)), alone);
    // the same post nearer (τ < 5 s) does push: the test can see a force
    let near = mine(with(body(2.2, 0.01, 0.0, 0.0), 10));
    assert_ne!(near, alone);
}

/// Two file groups of one walker each, head on, steered by the model in the world.
const HEAD_ON: &str = r#"
schema = "throng.scenario/1"
name = "ttc_head_on"
max_steps = 200
[arena]
min = [-3.0, -2.0]
max = [3.0, 2.0]
[region.w]
kind = "circle"
center = [-2.0, 0.03]
radius = 0.001
[region.e]
kind = "circle"
center = [2.0, -0.03]
radius = 0.001
[region.wg]
kind = "circle"
center = [2.8, 0.03]
radius = 0.001
[region.eg]
kind = "circle"
center = [-2.8, -0.03]
radius = 0.001
[robot]
start = [0.0, -1.8]
goal = [0.5, -1.8]
[[ped_group]]
name = "east"
count = 1
model = "MODEL"
spawn = { region = "w" }
goal = { region = "wg" }
[[ped_group]]
name = "west"
count = 1
model = "MODEL"
spawn = { region = "e" }
goal = { region = "eg" }
"#;

#[test]
fn file_pedestrians_with_model_ttc_pass_each_other_in_the_world() {
    let text = HEAD_ON.replace("MODEL", "ttc");
    let file =
        Arc::new(parse_scenario(&text, Path::new("ttc.toml")).unwrap_or_else(|e| panic!("{e}")));
    assert_eq!(file.pedestrian_model(), PedestrianModel::Ttc);
    let mut env = CrowdEnv::new(EnvConfig::from_file(file), 3).unwrap();
    env.reset(None);
    let (mut closest, mut lateral_at_meeting) = (f32::INFINITY, None);
    for _ in 0..120 {
        env.step(&[0.0; 5]);
        let s = env.snapshot();
        let (a, b) = (s.ped_pos[0], s.ped_pos[1]);
        closest = closest.min(a.distance(b));
        if lateral_at_meeting.is_none() && (b.x - a.x).abs() < 0.6 {
            lateral_at_meeting = Some((a.y - b.y).abs());
        }
    }
    let s = env.snapshot();
    assert!(closest > 0.3, "closest {closest}");
    assert!(lateral_at_meeting.unwrap() > 0.15, "{lateral_at_meeting:?}");
    // both walked past each other, at about their preferred speed (0.5)
    assert!(
        s.ped_pos[0].x > 1.0 && s.ped_pos[1].x < -1.0,
        "{:?}",
        s.ped_pos
    );
}

#[test]
fn a_ttc_crowd_set_steers_a_built_in_scenario() {
    let cfg = EnvConfig::evaluation(Scenario::Random, 6).with_crowd(Some(Arc::new(published())));
    assert_eq!(cfg.pedestrians, PedestrianModel::Ttc);
    let mut env = CrowdEnv::new(cfg, 42).unwrap();
    env.reset(None);
    let start = env.snapshot().ped_pos.clone();
    for _ in 0..30 {
        env.step(&[0.0; 5]);
    }
    let s = env.snapshot();
    assert!(s.ped_pos.iter().all(|p| p.is_finite()));
    assert_ne!(s.ped_pos, start, "the TTC system moved nobody");
    // SFM walkers are not TTC walkers
    let sfm = EnvConfig::evaluation(Scenario::Random, 6);
    let mut e2 = CrowdEnv::new(sfm, 42).unwrap();
    e2.reset(None);
    for _ in 0..30 {
        e2.step(&[0.0; 5]);
    }
    assert_ne!(e2.snapshot().ped_pos, s.ped_pos);
}

#[test]
fn a_scenario_files_crowd_params_set_gives_the_world_its_constants() {
    let set = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/crowds/ttc_published.toml");
    let text = format!(
        "{}\n[crowd]\nparams = \"{}\"\n",
        HEAD_ON.replace("MODEL", "ttc"),
        set.display()
    );
    let file =
        Arc::new(parse_scenario(&text, Path::new("ttc.toml")).unwrap_or_else(|e| panic!("{e}")));
    let CrowdParams::Ttc(t) = file.crowd_params.clone().expect("the set") else {
        panic!("a TTC set")
    };
    let env = CrowdEnv::new(EnvConfig::from_file(file), 3).unwrap();
    assert_eq!(
        env.world().resource::<throng::sim::steering::TtcParams>(),
        &t.apply()
    );
    // an SFM group beside a TTC set is refused or steered by SFM: never a panic
    let mixed = text.replacen("model = \"ttc\"", "model = \"sfm\"", 1);
    if let Ok(f) = parse_scenario(&mixed, Path::new("mixed.toml")) {
        let mut env = CrowdEnv::new(EnvConfig::from_file(Arc::new(f)), 3).unwrap();
        env.reset(None);
        for _ in 0..20 {
            env.step(&[0.0; 5]);
        }
        assert!(env.snapshot().ped_pos.iter().all(|p| p.is_finite()));
    }
}

/// One TTC pedestrian walking from (−2, 0) toward (2.5, 0) past the obstacle `obstacle` (TOML).
fn walk_past(obstacle: &str) -> (f32, Vec2) {
    let text = format!(
        r#"
schema = "throng.scenario/1"
name = "ttc_obstacle"
max_steps = 200
[arena]
min = [-3.0, -2.0]
max = [3.0, 2.0]
[[obstacle]]
{obstacle}
[region.w]
kind = "circle"
center = [-2.0, 0.0]
radius = 0.001
[region.wg]
kind = "circle"
center = [2.5, 0.0]
radius = 0.001
[robot]
start = [0.0, -1.8]
goal = [0.5, -1.8]
[[ped_group]]
name = "east"
count = 1
model = "ttc"
spawn = {{ region = "w" }}
goal = {{ region = "wg" }}
"#
    );
    let file = Arc::new(parse_scenario(&text, Path::new("ttc_obstacle.toml")).unwrap());
    let bodies = file.obstacle_bodies().to_vec();
    let mut env = CrowdEnv::new(EnvConfig::from_file(file), 3).unwrap();
    env.reset(None);
    let mut clearance = f32::INFINITY;
    for _ in 0..150 {
        env.step(&[0.0; 5]);
        let p = env.snapshot().ped_pos[0];
        let c = bodies
            .iter()
            .map(|o| o.clearance(p, 0.15))
            .fold(f32::INFINITY, f32::min);
        clearance = clearance.min(c);
    }
    (clearance, env.snapshot().ped_pos[0])
}

#[test]
fn a_ttc_walker_keeps_off_static_obstacles() {
    // a pillar just off its line: it walks around it without touching and goes on to its goal
    let (clearance, end) = walk_past("kind = \"circle\"\ncenter = [0.0, 0.05]\nradius = 0.3");
    assert!(clearance > 0.0, "touched the pillar: clearance {clearance}");
    assert!(end.x > 2.0, "did not get past: {end}");
    // a wall across its way: it stops short of it instead of pressing into it
    let (clearance, end) =
        walk_past("kind = \"box\"\ncenter = [0.5, 0.0]\nhalf_extents = [0.1, 1.0]");
    assert!(
        clearance > 0.0,
        "pressed into the wall: clearance {clearance}"
    );
    assert!(end.x < 0.4, "{end}");
}
