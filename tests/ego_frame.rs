//! The ego observation frame (docs/training.md "The ego frame"): translating and rotating the
//! whole world (robot, goal, pedestrians, obstacles, the base's heading) leaves the ego
//! observation — its 115 values, a unicycle's base state and a lidar's rays — unchanged to f32
//! rounding, while the paper's layout changes; the goal entries of a hand case; a config with an
//! unknown frame is one error line; `assets/configs/pss_social_ego.toml` trains for one update
//! and its checkpoint evaluates in its own frame and refuses another (a paper-frame checkpoint
//! beside it, a resume in the other frame).

mod common;

use common::cli::{fresh_dir, stderr, throng, throng_ok};
use glam::{DVec2, Vec2};
use throng::obs::layout::{GOAL_DIR, GOAL_DIST, POS, VEL, slot};
use throng::obs::lidar::{LidarConfig, cast_lidar_in};
use throng::obs::{FrameRotation, ObsConfig, ObsFrame, base_state_values_in, observe};
use throng::sim::components::BaseState;
use throng::sim::obstacles::{Obstacle, ObstacleShape};
use throng::sim::resources::CrowdSnapshot;

/// SplitMix64: a seeded stream of uniform numbers for the worlds.
struct Stream(u64);

impl Stream {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (z ^ (z >> 31)) as f64 / u64::MAX as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    fn vec(&mut self, r: f64) -> DVec2 {
        DVec2::new(self.range(-r, r), self.range(-r, r))
    }
}

/// A world in f64, so that its transformed copies round to f32 once.
#[derive(Clone)]
struct World {
    robot: DVec2,
    robot_vel: DVec2,
    goal: DVec2,
    heading: f64,
    peds: Vec<(DVec2, DVec2, bool)>,
    circles: Vec<(DVec2, f64)>,
    boxes: Vec<(DVec2, DVec2, f64)>,
    polylines: Vec<Vec<DVec2>>,
}

fn random_world(seed: u64, n_peds: usize) -> World {
    let mut s = Stream(seed);
    let robot = s.vec(5.0);
    let goal = loop {
        let g = s.vec(6.0);
        if (g - robot).length() > 0.5 {
            break g;
        }
    };
    let heading = s.range(-3.1, 3.1);
    let speed = s.range(0.0, 1.2);
    let peds = (0..n_peds)
        .map(|_| {
            let q = loop {
                let q = robot + s.vec(6.0);
                if (q - robot).length() > 0.35 {
                    break q;
                }
            };
            (q, s.vec(1.5), s.next() > 0.15)
        })
        .collect();
    World {
        robot,
        robot_vel: speed * DVec2::new(heading.cos(), heading.sin()),
        goal,
        heading,
        peds,
        circles: vec![(robot + s.vec(3.0), s.range(0.2, 0.8))],
        boxes: vec![(
            robot + s.vec(3.0),
            DVec2::new(s.range(0.2, 1.0), s.range(0.2, 1.0)),
            s.range(-1.5, 1.5),
        )],
        polylines: vec![vec![
            robot + s.vec(4.0),
            robot + s.vec(4.0),
            robot + s.vec(4.0),
        ]],
    }
}

impl World {
    /// The world rotated by `a` about the origin, then moved by `t`.
    fn moved(&self, a: f64, t: DVec2) -> World {
        let r = DVec2::from_angle(a);
        let p = |x: DVec2| r.rotate(x) + t;
        World {
            robot: p(self.robot),
            robot_vel: r.rotate(self.robot_vel),
            goal: p(self.goal),
            heading: self.heading + a,
            peds: self
                .peds
                .iter()
                .map(|(q, v, on)| (p(*q), r.rotate(*v), *on))
                .collect(),
            circles: self.circles.iter().map(|(c, rad)| (p(*c), *rad)).collect(),
            boxes: self
                .boxes
                .iter()
                .map(|(c, h, ang)| (p(*c), *h, ang + a))
                .collect(),
            polylines: self
                .polylines
                .iter()
                .map(|pts| pts.iter().map(|x| p(*x)).collect())
                .collect(),
        }
    }

    /// The values a unicycle policy with a 16-ray lidar reads in `frame`: the 115, the base
    /// state, the rays (as `CrowdEnv` appends them).
    fn observation(&self, frame: ObsFrame) -> Vec<f32> {
        let snap = CrowdSnapshot {
            robot_pos: self.robot.as_vec2(),
            robot_vel: self.robot_vel.as_vec2(),
            goal: self.goal.as_vec2(),
            robot_base: Some(BaseState {
                heading: self.heading as f32,
                v: self.robot_vel.length() as f32,
                w: 0.3,
            }),
            ped_pos: self.peds.iter().map(|p| p.0.as_vec2()).collect(),
            ped_vel: self.peds.iter().map(|p| p.1.as_vec2()).collect(),
            ped_active: self.peds.iter().map(|p| p.2).collect(),
        };
        let lidar = LidarConfig {
            rays: 16,
            range: 4.0,
        };
        let cfg = ObsConfig {
            frame,
            lidar: Some(lidar),
            ..ObsConfig::default()
        };
        let mut shapes: Vec<ObstacleShape> = Vec::new();
        for (c, r) in &self.circles {
            shapes.push(ObstacleShape::Circle {
                center: c.as_vec2(),
                radius: *r as f32,
            });
        }
        for (c, h, a) in &self.boxes {
            shapes.push(ObstacleShape::Box {
                center: c.as_vec2(),
                half_extents: h.as_vec2(),
                angle: *a as f32,
            });
        }
        for pts in &self.polylines {
            shapes.push(ObstacleShape::Polyline {
                points: pts.iter().map(|x| x.as_vec2()).collect(),
                closed: false,
            });
        }
        let obstacles: Vec<Obstacle> = shapes
            .into_iter()
            .enumerate()
            .map(|(i, s)| Obstacle::new(i, s))
            .collect();
        let refs: Vec<&Obstacle> = obstacles.iter().collect();
        let balls: Vec<(Vec2, f32)> = (0..snap.ped_pos.len())
            .filter(|&j| snap.ped_active[j])
            .map(|j| (snap.ped_pos[j], 0.3))
            .collect();
        let rot = FrameRotation::of(frame, snap.robot_pos, snap.goal);
        let base = base_state_values_in(&snap.robot_base.unwrap(), rot);
        let rays = cast_lidar_in(&lidar, rot, snap.robot_pos, &refs, &balls);
        [&observe(&snap, &cfg)[..], &base[..], &rays[..]].concat()
    }
}

/// Where the rays start: after the 115 values and the 4 base-state values.
const RAYS: usize = 115 + 4;

/// The largest difference, relative to max(1, |a|).
fn max_diff(a: &[f32], b: &[f32]) -> (f32, usize) {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(i, (x, y))| ((x - y).abs() / x.abs().max(1.0), i))
        .fold((0.0, 0), |m, d| if d.0 > m.0 { d } else { m })
}

#[test]
fn moving_and_turning_the_world_leaves_the_ego_observation_unchanged() {
    let mut paper_changed = 0;
    let mut cases = 0;
    // 0, a few, the training crowd, the paper's largest, a file-sized crowd beyond 24 slots
    for (seed, n) in [
        (1, 0),
        (2, 3),
        (3, 11),
        (4, 16),
        (5, 23),
        (6, 30),
        (7, 7),
        (8, 21),
    ] {
        let world = random_world(seed, n);
        let ego = world.observation(ObsFrame::Ego);
        let paper = world.observation(ObsFrame::Paper);
        let mut s = Stream(seed * 7919);
        for _ in 0..4 {
            let (a, t) = (
                s.range(-std::f64::consts::PI, std::f64::consts::PI),
                s.vec(20.0),
            );
            let moved = world.moved(a, t);
            let moved_ego = moved.observation(ObsFrame::Ego);
            // the 115 values and the base state to 1e-5; a ray cast among f32 shapes moved by up
            // to 20 m (ulp 2e-6 there, amplified at oblique hits) to 1e-4 m
            let (d, i) = max_diff(&ego[..RAYS], &moved_ego[..RAYS]);
            assert!(
                d < 1e-5,
                "seed {seed}, {n} pedestrians, turn {a:.3} rad, move {t:?}: ego value {i} moved by {d}"
            );
            let (d, i) = max_diff(&ego[RAYS..], &moved_ego[RAYS..]);
            assert!(
                d < 1e-4,
                "seed {seed}, {n} pedestrians, turn {a:.3} rad, move {t:?}: ray {i} moved by {d}"
            );
            assert_eq!(ego.len(), RAYS + 16);
            let (d, _) = max_diff(&paper, &moved.observation(ObsFrame::Paper));
            paper_changed += usize::from(d > 0.1);
            cases += 1;
        }
    }
    assert_eq!(
        paper_changed, cases,
        "the paper's layout is in the world frame"
    );
}

#[test]
fn a_goal_straight_ahead_reads_its_clipped_distance_and_direction_one_zero() {
    for (d, clipped) in [(4.0f32, 4.0f32), (25.0, 10.0)] {
        // the goal up and to the left of a robot at (2, 3), moving toward it at 0.8 m/s, a
        // pedestrian 1.5 m along the way and one 2 m to its left
        let dir = Vec2::new(-0.6, 0.8);
        let left = Vec2::new(-dir.y, dir.x);
        let p = Vec2::new(2.0, 3.0);
        let snap = CrowdSnapshot {
            robot_pos: p,
            robot_vel: 0.8 * dir,
            goal: p + d * dir,
            robot_base: None,
            ped_pos: vec![p + 1.5 * dir, p + 2.0 * left],
            ped_vel: vec![Vec2::ZERO; 2],
            ped_active: vec![true; 2],
        };
        let cfg = ObsConfig {
            frame: ObsFrame::Ego,
            ..ObsConfig::default()
        };
        let o = observe(&snap, &cfg);
        let close = |a: f32, b: f32| (a - b).abs() < 1e-5;
        assert!(close(o[GOAL_DIST], clipped), "{}", o[GOAL_DIST]);
        assert_eq!([o[GOAL_DIR], o[GOAL_DIR + 1]], [1.0, 0.0]);
        assert_eq!([o[POS], o[POS + 1]], [0.0, 0.0], "no absolute position");
        assert!(close(o[VEL], 0.8) && close(o[VEL + 1], 0.0));
        assert!(close(o[slot(0, 0)], 1.5) && close(o[slot(0, 1)], 0.0));
        assert!(close(o[slot(1, 0)], 0.0) && close(o[slot(1, 1)], 2.0));
        // the relative velocity −v of a standing pedestrian points back along −x
        assert!(close(o[slot(0, 2)], -0.8) && close(o[slot(0, 3)], 0.0));
        // the paper's: the world position, the world direction, the unclipped distance
        let w = observe(&snap, &ObsConfig::default());
        assert_eq!([w[POS], w[POS + 1]], [2.0, 3.0]);
        assert!(close(w[GOAL_DIR], -0.6) && close(w[GOAL_DIST], d));
    }
}

#[test]
fn an_ego_env_observes_what_observe_gives_for_its_snapshot() {
    use throng::env::{CrowdEnv, EnvConfig};
    use throng::sim::builtin_scenarios::Scenario;
    let mut cfg = EnvConfig::evaluation(Scenario::Circle, 6);
    cfg.obs.frame = ObsFrame::Ego;
    cfg.kinematics = throng::sim::kinematics::KinematicsKind::Unicycle.with_defaults();
    let mut env = CrowdEnv::new(cfg.clone(), 3).unwrap();
    let mut obs = env.reset(None);
    for _ in 0..5 {
        assert_eq!(obs, observe(env.snapshot(), &cfg.obs));
        // the base's heading is measured from the goal direction
        let snap = env.snapshot();
        let rot = FrameRotation::of(ObsFrame::Ego, snap.robot_pos, snap.goal);
        let base = base_state_values_in(&snap.robot_base.unwrap(), rot);
        assert_eq!(env.appended(), base.to_vec());
        assert!(obs[GOAL_DIST] <= 10.0 && obs[POS] == 0.0 && obs[POS + 1] == 0.0);
        obs = env.step(&[0.5, 0.0, 0.0, 0.0, 0.0]).obs;
    }
}

#[test]
fn an_unknown_frame_is_one_error_line_in_a_config_and_a_flag() {
    let dir = fresh_dir("ego", "bad-frame");
    let p = dir.join("bad.toml");
    std::fs::write(&p, "name = \"x\"\n[obs]\nframe = \"egoo\"\n").unwrap();
    let e = throng::rl::config::RunConfig::load(&p)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.toml") && e.contains("egoo") && e.contains("ego") && !e.contains('\n'),
        "{e}"
    );
    let out = throng(&[
        "eval",
        "--policy",
        "orca",
        "--obs-frame",
        "world",
        "--episodes",
        "1",
    ]);
    assert!(!out.status.success());
    let e = stderr(&out);
    assert!(e.contains("world") && e.contains("ego"), "{e}");
}

#[test]
fn pss_social_ego_trains_one_update_and_evaluates_in_its_own_frame() {
    let cfg_path = format!(
        "{}/assets/configs/pss_social_ego.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut cfg = throng::rl::config::RunConfig::load(std::path::Path::new(&cfg_path)).unwrap();
    assert_eq!(cfg.name, "PSS_Social_ego");
    assert_eq!(cfg.obs.frame, ObsFrame::Ego);
    // one tiny update
    cfg.ppo.n_envs = 2;
    cfg.ppo.n_steps = 32;
    cfg.ppo.batch_size = 32;
    cfg.ppo.n_epochs = 1;
    cfg.train.total_timesteps = 64;
    cfg.train.checkpoint_every = 64;
    cfg.train.n_slots = 4;
    cfg.train.min_active = 2;
    cfg.train.max_active = 4;
    cfg.train.best_min_episodes = 1;
    let dir = fresh_dir("ego", "train");
    let opts = common::train::options(5, dir.join("run"));
    throng::rl::train::train(&cfg, &opts, &mut |_| {}).unwrap();
    let final_dir = dir.join("run/final");
    let meta = std::fs::read_to_string(final_dir.join("checkpoint.toml")).unwrap();
    assert!(
        meta.contains("obs_layout = \"pss_social_ego_115\""),
        "{meta}"
    );
    let ckpt = final_dir.to_str().unwrap();
    let out = dir.join("eval");
    let stdout = throng_ok(&[
        "eval",
        "--policy",
        ckpt,
        "--densities",
        "2",
        "--seeds",
        "0",
        "--episodes",
        "2",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(stdout.contains("PSS_Social_ego"), "{stdout}");
    // beside a paper-frame run, or told the paper's frame: one line naming the fix
    let e = throng(&[
        "eval",
        "--policy",
        ckpt,
        "--obs-frame",
        "paper",
        "--episodes",
        "1",
    ]);
    assert!(!e.status.success());
    let e = stderr(&e);
    assert!(
        e.contains("--obs-frame ego") && e.trim().lines().count() == 1,
        "{e}"
    );
    // beside a shipped paper-frame PSS_Social: the run observes in the first one's frame and
    // refuses the other, in one line
    let shipped = format!(
        "{}/assets/policies/pss_social/seed_42",
        env!("CARGO_MANIFEST_DIR")
    );
    let e = throng(&[
        "eval",
        "--policy",
        &shipped,
        "--policy",
        ckpt,
        "--episodes",
        "1",
    ]);
    assert!(!e.status.success());
    let e = stderr(&e);
    assert!(
        e.contains("PSS_Social_ego")
            && e.contains("separate runs")
            && e.trim().lines().count() == 1,
        "{e}"
    );
}

#[test]
fn an_ego_lidar_starts_at_the_goal_direction_by_hand() {
    use throng::env::{CrowdEnv, EnvConfig};
    // tests/data/lidar_box.toml: the robot at the origin, its goal at (−1.5, 0), a box face at
    // x = 0.75, the arena walls at ±2; 4 rays of 3 m
    let base = std::fs::read_to_string(common::data_path("lidar_box.toml")).unwrap();
    let text = format!("{base}\n[observation]\nlidar = {{ rays = 4, range = 3.0 }}\n");
    let file =
        throng::sim::scenario_files::parse_scenario(&text, std::path::Path::new("lidar_box.toml"))
            .unwrap();
    let mut cfg = EnvConfig::from_file(std::sync::Arc::new(file));
    let mut paper = CrowdEnv::new(cfg.clone(), 3).unwrap();
    cfg.obs.frame = ObsFrame::Ego;
    let mut ego = CrowdEnv::new(cfg, 3).unwrap();
    paper.reset(None);
    let o = ego.reset(None);
    assert_eq!(
        [o[GOAL_DIR], o[GOAL_DIR + 1], o[GOAL_DIST]],
        [1.0, 0.0, 1.5]
    );
    let close = |r: &[f32], want: [f32; 4]| r.iter().zip(want).all(|(g, w)| (g - w).abs() < 1e-5);
    // the paper's ray 0 looks along +x at the box; the ego ray 0 along −x toward the goal (the
    // wall at 2), ray 1 to the goal's left (−y, the wall), ray 2 back at the box
    assert!(
        close(paper.lidar(), [0.75, 2.0, 2.0, 2.0]),
        "{:?}",
        paper.lidar()
    );
    assert!(
        close(ego.lidar(), [2.0, 2.0, 0.75, 2.0]),
        "{:?}",
        ego.lidar()
    );
}

#[test]
fn resuming_a_paper_frame_run_in_the_ego_frame_is_refused() {
    let mut cfg = common::train::tiny_resume_config("frames");
    let dir = fresh_dir("ego", "resume");
    let cut = throng::rl::train::TrainOptions {
        max_updates: Some(1),
        ..common::train::options(2, dir.join("run"))
    };
    throng::rl::train::train(&cfg, &cut, &mut |_| {}).unwrap();
    cfg.obs.frame = ObsFrame::Ego;
    let resumed = throng::rl::train::TrainOptions {
        resume: true,
        ..common::train::options(2, dir.join("run"))
    };
    let e = throng::rl::train::train(&cfg, &resumed, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("paper observation frame") && e.contains("\"ego\"") && !e.contains('\n'),
        "{e}"
    );
}

/// The first step's velocity of a robot at rest pushed by `action`, and its goal direction.
fn first_push(frame: ObsFrame, action: [f32; 5]) -> (Vec2, Vec2) {
    use throng::env::{CrowdEnv, EnvConfig};
    use throng::sim::builtin_scenarios::Scenario;
    let mut cfg = EnvConfig::evaluation(Scenario::Random, 0);
    cfg.obs.frame = frame;
    let mut env = CrowdEnv::new(cfg, 11).unwrap();
    env.reset(None);
    let snap = env.snapshot();
    let e = (snap.goal - snap.robot_pos).normalize();
    assert_eq!(snap.robot_vel, Vec2::ZERO);
    env.step(&action);
    (env.snapshot().robot_vel, e)
}

#[test]
fn an_ego_policy_pushes_in_the_goal_frame_and_an_oracle_in_the_world() {
    // native (0, 0, 1, 0, 0): the force's +x; (0, 0, 0, 0, 1): its +y
    let plus_x = [-1.0, -1.0, 1.0, -1.0, -1.0];
    let plus_y = [-1.0, -1.0, -1.0, -1.0, 1.0];
    let cos = |a: Vec2, b: Vec2| a.dot(b) / (a.length() * b.length());
    let (v, e) = first_push(ObsFrame::Ego, plus_x);
    assert!(
        cos(v, e) > 0.9999,
        "ego +x moves toward the goal: v {v}, e {e}"
    );
    let (v, e) = first_push(ObsFrame::Ego, plus_y);
    let left = Vec2::new(-e.y, e.x);
    assert!(
        cos(v, left) > 0.9999,
        "ego +y moves to the goal's left: v {v}, left {left}"
    );
    // the paper's frame: the world's axes, whatever the goal's direction
    let (v, e) = first_push(ObsFrame::Paper, plus_x);
    assert!(
        cos(v, Vec2::X) > 0.9999 && cos(v, e) < 0.999,
        "v {v}, e {e}"
    );
    // an oracle steps in the world in either frame
    use throng::env::{CrowdEnv, EnvConfig};
    use throng::sim::builtin_scenarios::Scenario;
    let mut cfg = EnvConfig::evaluation(Scenario::Random, 0);
    cfg.obs.frame = ObsFrame::Ego;
    let mut env = CrowdEnv::new(cfg, 11).unwrap();
    env.reset(None);
    env.step_world(&plus_x);
    assert!(cos(env.snapshot().robot_vel, Vec2::X) > 0.9999);
}
