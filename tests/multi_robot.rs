//! Several robots in one crowd (docs/multi-robot.md): one robot is the single env, the
//! pedestrians avoid every robot, robot–robot contacts are counted apart, each robot ends on
//! its own and is parked, bad input is one clear error.

use glam::Vec2;
use throng::env::multi::{RobotBody, robot_view};
use throng::env::{CrowdEnv, EnvConfig, EnvError, MultiCrowdEnv, MultiStep};
use throng::obs::{ObsConfig, observe};
use throng::sim::builtin_scenarios::Scenario;
use throng::sim::components::{Active, Position};
use throng::sim::pedestrian_model::PedestrianModel;

/// A greedy go-to-goal action: full throttle toward the goal, slowing inside 1 m.
fn toward_goal(b: &RobotBody) -> [f32; 5] {
    let d = b.goal - b.pos;
    let u = d.normalize_or_zero() * d.length().min(1.0);
    [
        -1.0,
        -1.0 + 2.0 * (-u.x).max(0.0),
        -1.0 + 2.0 * u.x.max(0.0),
        -1.0 + 2.0 * (-u.y).max(0.0),
        -1.0 + 2.0 * u.y.max(0.0),
    ]
}

/// No force: every native component 0.5.
const STAND: [f32; 5] = [0.0; 5];

fn live_actions(
    env: &MultiCrowdEnv,
    act: impl Fn(&RobotBody) -> [f32; 5],
) -> Vec<(usize, [f32; 5])> {
    (0..env.robots())
        .filter(|&k| env.live()[k])
        .map(|k| (k, act(&env.body(k))))
        .collect()
}

#[test]
fn one_robot_is_the_single_env() {
    let config = EnvConfig::evaluation(Scenario::Random, 11);
    let mut single = CrowdEnv::new(config.clone(), 5).unwrap();
    let mut multi = MultiCrowdEnv::new(config, 1, 5).unwrap();
    for episode in 0..2 {
        let seed = (episode == 0).then_some(42);
        assert_eq!(multi.reset(seed), vec![single.reset(seed)]);
        loop {
            let a = toward_goal(&multi.body(0));
            let want = single.step(&a);
            let got = multi.step(&[(0, a)]).unwrap();
            assert_eq!(got.robots[0].step, want);
            if want.done() {
                assert!(got.all_done);
                break;
            }
        }
    }
}

/// Two runs from the same reset differ only in robot 1's first action (its velocity after
/// step 1, its position after step 2); the pedestrians' steering reads robot 1 as it is, so
/// after step 3 a pedestrian too far from robot 1 for any contact force must move differently.
#[test]
fn pedestrians_steer_around_every_robot() {
    for model in [
        PedestrianModel::Sfm,
        PedestrianModel::Orca,
        PedestrianModel::Ttc,
    ] {
        let config = EnvConfig {
            pedestrians: model,
            ..EnvConfig::evaluation(Scenario::Random, 11)
        };
        let run = |robot1: [f32; 5]| {
            let mut env = MultiCrowdEnv::new(config.clone(), 2, 9).unwrap();
            env.reset(Some(3));
            env.step(&[(0, STAND), (1, robot1)]).unwrap();
            env.step(&[(0, STAND), (1, STAND)]).unwrap();
            env.step(&[(0, STAND), (1, STAND)]).unwrap();
            (env.single().snapshot().clone(), env.body(1).pos)
        };
        let (still, r1_still) = run(STAND);
        let (moved, r1_moved) = run([-1.0, -1.0, 1.0, -1.0, 1.0]);
        assert_ne!(r1_still, r1_moved, "{model:?}: robot 1 moved");
        let reacted = (0..still.ped_pos.len()).filter(|&j| {
            still.ped_active[j]
                && still.ped_pos[j].distance(r1_still) > 0.6
                && moved.ped_pos[j].distance(r1_moved) > 0.6
                && still.ped_vel[j] != moved.ped_vel[j]
        });
        assert!(
            reacted.count() > 0,
            "{model:?}: no pedestrian reacted to robot 1"
        );
    }
}

#[test]
fn robot_contacts_are_counted_apart_and_seen_from_both_sides() {
    // the circle sends every agent to its antipode: two greedy robots meet at the centre
    let mut met = 0;
    for seed in 0..6 {
        let mut env =
            MultiCrowdEnv::new(EnvConfig::evaluation(Scenario::Circle, 1), 2, seed).unwrap();
        env.reset(Some(seed));
        for _ in 0..100 {
            let step = env.step(&live_actions(&env, toward_goal)).unwrap();
            for r in &step.robots {
                assert_eq!(
                    r.step.reward.collisions,
                    r.step.info.collisions + r.robot_collisions
                );
                assert_eq!(r.robot_collisions, r.touching_robots.len());
                assert!(!r.touching_robots.contains(&r.robot));
            }
            if let [a, b] = &step.robots[..] {
                assert_eq!(
                    a.touching_robots.contains(&1),
                    b.touching_robots.contains(&0)
                );
                assert_eq!(a.min_robot_dist, b.min_robot_dist);
                if a.robot_collisions > 0 {
                    met += 1;
                    assert!(a.min_robot_dist < 0.3);
                    assert!(a.step.reward.extrinsic.collision < 0.0);
                }
            }
            if step.all_done {
                break;
            }
        }
    }
    assert!(met > 0, "the robots never touched at the circle's centre");
}

fn first_finisher(step: &MultiStep) -> Option<usize> {
    step.robots.iter().find(|r| r.done()).map(|r| r.robot)
}

#[test]
fn a_finished_robot_is_parked_unseen_and_the_others_go_on() {
    let config = EnvConfig::evaluation(Scenario::Random, 3);
    let mut env = MultiCrowdEnv::new(config, 3, 1).unwrap();
    env.reset(Some(4));
    // robot 0 drives to its goal, robots 1 and 2 stand
    let act = |b: &RobotBody| if b.index == 0 { toward_goal(b) } else { STAND };
    let mut finished_at = None;
    for _ in 0..100 {
        let step = env.step(&live_actions(&env, act)).unwrap();
        if let Some(k) = first_finisher(&step) {
            assert_eq!(k, 0);
            assert!(step.robots[0].step.terminated && step.robots[0].step.info.dist_to_goal < 0.2);
            finished_at = Some(step.robots[0].step.info.episode_steps);
            break;
        }
    }
    let t0 = finished_at.expect("robot 0 reached its goal");
    assert_eq!(env.live(), &[false, true, true]);
    // parked: out of the arena, inactive
    let robot0 = env
        .single()
        .world()
        .iter_entities()
        .find(|e| e.contains::<throng::sim::components::Robot>())
        .unwrap();
    assert!(robot0.get::<Position>().unwrap().0.x <= -100.0);
    assert!(!robot0.contains::<Active>());
    // it no longer acts …
    let err = env.step(&[(0, STAND), (1, STAND), (2, STAND)]).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("an action for the finished robot_0;"),
        "{err}"
    );
    // … nor is it observed: robot 1 sees the crowd and robot 2 only
    let step = env.step(&[(1, STAND), (2, STAND)]).unwrap();
    assert_eq!(
        step.robots.iter().map(|r| r.robot).collect::<Vec<_>>(),
        vec![1, 2]
    );
    let (b1, b2) = (env.body(1), env.body(2));
    let crowd = env.single().snapshot().clone();
    let seen = observe(&robot_view(&crowd, &b1, &[b1, b2]), &ObsConfig::default());
    assert_eq!(step.robots[0].step.obs, seen);
    assert!(step.robots[0].min_robot_dist == b1.pos.distance(b2.pos));
    // the others run to the step limit; the episode ends when the last has finished
    let mut last = step;
    while !last.all_done {
        last = env.step(&live_actions(&env, |_| STAND)).unwrap();
    }
    assert!(
        last.robots
            .iter()
            .all(|r| r.step.truncated && !r.step.terminated)
    );
    assert_eq!(last.robots[0].step.info.episode_steps, 100);
    assert!(t0 < 100);
    assert!(matches!(env.step(&[]), Err(EnvError::EpisodeOver)));
    // a reset brings every robot back
    let obs = env.reset(None);
    assert_eq!(obs.len(), 3);
    assert_eq!(env.live(), &[true, true, true]);
    assert!(env.body(0).pos.abs().max_element() <= 2.0);
}

#[test]
fn same_seed_same_episodes_with_eight_robots_in_twenty_one_pedestrians() {
    let run = || {
        let mut env =
            MultiCrowdEnv::new(EnvConfig::evaluation(Scenario::Random, 21), 8, 2).unwrap();
        let mut digest = Vec::new();
        for obs in env.reset(Some(7)) {
            assert!(obs.iter().all(|x| x.is_finite()));
            digest.extend(obs.map(f32::to_bits));
        }
        let mut steps = 0;
        loop {
            let step = env.step(&live_actions(&env, toward_goal)).unwrap();
            steps += 1;
            for r in &step.robots {
                assert!(r.step.obs.iter().all(|x| x.is_finite()));
                digest.push(r.step.reward.training(1.0, 0.0).to_bits() as u32);
                digest.extend(r.step.obs.map(f32::to_bits));
            }
            if step.all_done {
                break;
            }
        }
        assert!(steps <= 100);
        digest
    };
    assert_eq!(run(), run());
}

#[test]
fn eight_robots_start_apart_in_every_builtin_scenario() {
    for scenario in Scenario::ALL {
        let mut env = MultiCrowdEnv::new(EnvConfig::evaluation(scenario, 5), 8, 0).unwrap();
        env.reset(Some(1));
        let starts: Vec<Vec2> = (0..8).map(|k| env.body(k).pos).collect();
        for a in 0..8 {
            assert!(
                env.body(a).pos.abs().max_element() <= 2.0,
                "{scenario}: robot {a}"
            );
            for b in 0..a {
                assert!(
                    starts[a].distance(starts[b]) > 0.05,
                    "{scenario}: robots {a} and {b} start on top of each other"
                );
            }
        }
    }
}

#[test]
fn bad_robot_counts_and_configurations_are_one_line_errors() {
    let config = EnvConfig::evaluation(Scenario::Random, 5);
    for k in [0, 9] {
        let err = MultiCrowdEnv::new(config.clone(), k, 0)
            .err()
            .unwrap()
            .to_string();
        assert_eq!(err, format!("{k} robots requested; use 1 ≤ --robots ≤ 8"));
    }
    let lidar = EnvConfig {
        obs: ObsConfig {
            lidar: Some(throng::obs::LidarConfig {
                rays: 8,
                range: 3.0,
            }),
            ..ObsConfig::default()
        },
        ..config.clone()
    };
    let err = MultiCrowdEnv::new(lidar, 2, 0).err().unwrap().to_string();
    assert!(
        err.starts_with("2 robots need an observation without a lidar;"),
        "{err}"
    );
    assert!(!err.contains('\n'));
    let ego = EnvConfig {
        obs: ObsConfig {
            frame: throng::obs::ObsFrame::Ego,
            ..ObsConfig::default()
        },
        ..config.clone()
    };
    let err = MultiCrowdEnv::new(ego.clone(), 2, 0)
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.starts_with("2 robots need the paper's observation frame"),
        "{err}"
    );
    assert!(MultiCrowdEnv::new(ego, 1, 0).is_ok());
    let mut env = MultiCrowdEnv::new(config, 2, 0).unwrap();
    env.reset(Some(0));
    let err = env.step(&[(0, STAND)]).unwrap_err().to_string();
    assert!(err.starts_with("no action for robot_1;"), "{err}");
    let err = env
        .step(&[(0, STAND), (1, STAND), (5, STAND)])
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("an action for the unknown robot_5;"),
        "{err}"
    );
}

/// doorway.toml's arena and walls, robot 0 west → east, robots 1 and 2 by their own rules.
fn fleet_file(robots_tables: &str) -> String {
    format!(
        r#"schema = "throng.scenario/1"
name = "doorway_fleet"
max_steps = 150

[arena]
min = [-2.0, -2.0]
max = [2.0, 2.0]
walls = true

[[obstacle]]
kind = "box"
center = [0.0, 1.2]
half_extents = [0.25, 0.8]

[[obstacle]]
kind = "box"
center = [0.0, -1.2]
half_extents = [0.25, 0.8]

[region.west]
kind = "box"
min = [-1.8, -1.5]
max = [-0.6, 1.5]

[region.east]
kind = "box"
min = [0.6, -1.5]
max = [1.8, 1.5]

[region.east_top]
kind = "box"
min = [0.6, 0.6]
max = [1.8, 1.5]

[robot]
start = {{ region = "west" }}
goal = {{ region = "east" }}
min_start_goal_distance = 1.5

{robots_tables}

[[ped_group]]
name = "westbound"
count = 4
spawn = {{ region = "east" }}
goal = {{ region = "west" }}
speed = 0.5
"#
    )
}

fn fleet_env(robots_tables: &str, k: usize) -> Result<MultiCrowdEnv, String> {
    let text = fleet_file(robots_tables);
    let file =
        throng::sim::scenario_files::parse_scenario(&text, std::path::Path::new("fleet.toml"))
            .map_err(|e| e.to_string())?;
    MultiCrowdEnv::new(EnvConfig::from_file(std::sync::Arc::new(file)), k, 3)
        .map_err(|e| e.to_string())
}

#[test]
fn scenario_file_robots_follow_their_own_rules() {
    let tables = r#"
[[robots]]
start = { region = "east_top" }
goal = { region = "west" }

[[robots]]
radius = 0.2
start = { region = "east" }
goal = [-1.2, -1.0]
"#;
    let mut env = fleet_env(tables, 4).unwrap();
    let inside = |p: Vec2, lo: [f32; 2], hi: [f32; 2]| {
        p.x >= lo[0] && p.x <= hi[0] && p.y >= lo[1] && p.y <= hi[1]
    };
    for episode in 0..5 {
        env.reset((episode == 0).then_some(8));
        let b: Vec<RobotBody> = (0..4).map(|k| env.body(k)).collect();
        assert!(inside(b[0].pos, [-1.8, -1.5], [-0.6, 1.5]), "{b:?}");
        assert!(inside(b[0].goal, [0.6, -1.5], [1.8, 1.5]));
        assert!(
            inside(b[1].pos, [0.6, 0.6], [1.8, 1.5]),
            "robot 1 at {}",
            b[1].pos
        );
        assert!(inside(b[1].goal, [-1.8, -1.5], [-0.6, 1.5]));
        // robots 2 and 3 use the last rule: its radius and its fixed goal
        for r in &b[2..] {
            assert!(inside(r.pos, [0.6, -1.5], [1.8, 1.5]));
            assert_eq!(r.goal, Vec2::new(-1.2, -1.0));
            assert_eq!(r.radius, 0.2);
        }
        assert_eq!(b[0].radius, 0.15);
        // every start clear of the others (spawn clearance 0)
        for i in 0..4 {
            for j in 0..i {
                assert!(
                    b[i].pos.distance(b[j].pos) >= b[i].radius + b[j].radius,
                    "{i} {j}"
                );
            }
            let crowd = env.single().snapshot();
            for (q, a) in crowd.ped_pos.iter().zip(&crowd.ped_active) {
                assert!(!a || b[i].pos.distance(*q) >= b[i].radius + 0.15);
            }
        }
        // the episode runs, with obstacle contacts reported per robot
        let mut steps = 0;
        loop {
            let step = env.step(&live_actions(&env, toward_goal)).unwrap();
            steps += 1;
            for r in &step.robots {
                assert!(r.step.info.min_obstacle_clearance.is_finite());
            }
            if step.all_done {
                break;
            }
        }
        assert!(steps <= 150);
    }
}

#[test]
fn scenario_file_robots_that_cannot_fit_are_one_line_errors() {
    // two robots on one fixed start
    let tables = "[[robots]]\nstart = [1.0, 1.0]\ngoal = [-1.0, 1.0]\n";
    assert!(fleet_env(tables, 2).is_ok());
    let err = fleet_env(tables, 3).err().unwrap();
    assert!(
        err.starts_with("doorway_fleet: the start of robot 2 finds no free place for 3 robots"),
        "{err}"
    );
    assert!(!err.contains('\n'));
    // a base of its own
    let tables = "[[robots]]\nstart = [1.0, 1.0]\ngoal = [-1.0, 1.0]\nkinematics = { model = \"unicycle\" }\n";
    let err = fleet_env(tables, 2).err().unwrap();
    assert!(err.contains("robots[0].kinematics"), "{err}");
    assert!(
        err.contains("several robots move as the holonomic robot"),
        "{err}"
    );
}
