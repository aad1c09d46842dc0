//! File scenarios in the simulator: obstacles push bodies out with the soft-contact law and
//! count as their own collision kind, routes advance, large crowds observe 24 slots, and the
//! same seed gives the same episode.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use throng::env::{CrowdEnv, EnvConfig};
use throng::sim::scenario_files::{ScenarioFile, load_scenario_file, parse_scenario};

fn shipped(name: &str) -> Arc<ScenarioFile> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/scenarios")
        .join(name);
    Arc::new(load_scenario_file(&p).unwrap_or_else(|e| panic!("{e}")))
}

fn env_of(file: Arc<ScenarioFile>, seed: u64) -> CrowdEnv {
    CrowdEnv::new(EnvConfig::from_file(file), seed).unwrap()
}

/// Full throttle towards +x: native action (0, 0, 1, 0, 0).
const EAST: [f32; 5] = [-1.0, -1.0, 1.0, -1.0, -1.0];

#[test]
fn robot_driven_into_a_wall_collides_and_is_held_out() {
    let text = r#"
schema = "throng.scenario/1"
name = "wall"
[arena]
min = [-2.0, -2.0]
max = [2.0, 2.0]
[[obstacle]]
kind = "box"
center = [1.0, 0.0]
half_extents = [0.25, 1.5]
[robot]
start = [0.0, 0.0]
goal = [1.8, 0.0]
"#;
    let file = Arc::new(parse_scenario(text, Path::new("wall.toml")).unwrap());
    let mut env = env_of(file, 1);
    env.reset(None);
    let (mut hits, mut deepest) = (0, f32::INFINITY);
    for _ in 0..40 {
        let s = env.step(&EAST);
        hits += s.info.obstacle_collisions;
        deepest = deepest.min(s.info.min_obstacle_clearance);
        // the box spans x from 0.75 to 1.25: full throttle (2 m/s) sinks the disc in, as it
        // would into another body, but the centre never crosses the middle
        assert!(
            env.snapshot().robot_pos.x < 1.0,
            "{}",
            env.snapshot().robot_pos
        );
    }
    // without thrust the contact pushes the robot back out
    let mut clearance = f32::NEG_INFINITY;
    for _ in 0..20 {
        clearance = env.step(&[-1.0; 5]).info.min_obstacle_clearance;
    }
    assert!(
        clearance >= 0.0,
        "still {clearance} m inside after 20 idle steps"
    );
    assert!(hits > 0, "pushing into the wall never counted a contact");
    assert!(deepest < 0.0, "deepest clearance {deepest}");
}

#[test]
fn pedestrians_stay_out_of_obstacles_in_every_shipped_scenario() {
    for (name, crush) in [
        ("doorway.toml", false),
        ("corridor_pillars.toml", false),
        ("crossing_flows.toml", false),
        ("bottleneck_40.toml", true),
    ] {
        let file = shipped(name);
        let bodies = file.obstacle_bodies().to_vec();
        let mut env = env_of(file.clone(), 3);
        env.reset(None);
        let (mut worst, mut inside, mut samples) = (f32::INFINITY, 0usize, 0usize);
        for _ in 0..file.max_steps {
            let s = env.step(&[0.0; 5]);
            assert!(
                s.obs.iter().all(|x| x.is_finite()),
                "{name}: non-finite obs"
            );
            let snap = env.snapshot();
            for (j, p) in snap.ped_pos.iter().enumerate() {
                if !snap.ped_active[j] {
                    continue;
                }
                samples += 1;
                let c = bodies
                    .iter()
                    .map(|o| o.clearance(*p, 0.15))
                    .fold(f32::INFINITY, f32::min);
                worst = worst.min(c);
                inside += usize::from(c < -0.15);
            }
        }
        if crush {
            // NOTE: forty walkers pressing into a funnel compress the soft contacts (the MPE
            // law is soft for agent pairs too); centres inside a jaw stay rare.
            let frac = inside as f64 / samples as f64;
            assert!(
                frac < 0.01,
                "{name}: {frac} of pedestrian-steps inside an obstacle"
            );
        } else {
            // NOTE: the soft law lets bodies overlap by centimetres (as agent pairs do in MPE).
            assert!(
                worst > -0.1,
                "{name}: a pedestrian went {worst} m into an obstacle"
            );
        }
    }
}

#[test]
fn same_seed_same_episode_other_seed_other_layout() {
    let run = |seed| {
        let mut env = env_of(shipped("crossing_flows.toml"), seed);
        env.reset(None);
        let mut trace = Vec::new();
        for _ in 0..80 {
            env.step(&EAST);
            trace.extend(env.state().pos);
        }
        trace
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn respawning_flows_keep_walking() {
    // Walkers that reach the far side reappear at rest in their spawn region: a jump of more
    // than 1 m in one step (walking covers 0.05 m) into the spawn region is a respawn.
    let file = shipped("crossing_flows.toml");
    let mut env = env_of(file, 2);
    env.reset(None);
    let mut last = env.state().pos;
    let mut respawns = 0;
    for _ in 0..300 {
        env.step(&[0.0; 5]);
        let now = env.state().pos;
        for k in 1..=8 {
            // eastbound slots 0..8 spawn in the west box (x ≤ −1.0) and head east
            if (now[k] - last[k]).length() > 1.0 {
                assert!(now[k].x <= -1.0, "respawned at {}", now[k]);
                assert!(env.state().goal[k].x >= 1.0);
                respawns += 1;
            }
        }
        last = now;
    }
    assert!(respawns > 0, "no eastbound walker respawned in 300 steps");
}

#[test]
fn sixty_four_pedestrians_observe_24_slots() {
    let file = shipped("plaza_64.toml");
    assert_eq!(file.max_pedestrians(), 64);
    let mut env = env_of(file, 0);
    let obs = env.reset(None);
    assert_eq!(env.active_count(), 64);
    assert_eq!(obs.len(), 115);
    for _ in 0..20 {
        let s = env.step(&EAST);
        assert!(s.obs.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn orca_robot_never_enters_a_wall_over_100_episodes() {
    use throng::eval::{Baseline, BaselineSpec, SweepConfig, run_sweep};
    let file = shipped("corridor_pillars.toml");
    let cfg = SweepConfig {
        densities: vec![file.max_pedestrians()],
        seeds: vec![9, 42],
        episodes: 50,
        file: Some(file),
        ..SweepConfig::default()
    };
    let specs: Vec<Box<dyn throng::eval::PolicySpec>> =
        vec![Box::new(BaselineSpec::new(Baseline::Orca))];
    let cells = run_sweep(&specs, &cfg, &|| {}).unwrap();
    let episodes: Vec<_> = cells.iter().flat_map(|c| &c.episodes).collect();
    assert_eq!(episodes.len(), 100);
    for e in &episodes {
        assert_eq!(
            e.obstacle_collisions, 0,
            "episode {} touched a wall",
            e.episode
        );
        assert!(e.min_obstacle_clearance >= 0.0);
    }
}

/// `crossing_flows.toml` with `models[g]` as group g's model.
fn crossing_with(models: [&str; 2]) -> Arc<ScenarioFile> {
    let base = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/crossing_flows.toml"),
    )
    .unwrap();
    let mut parts = base.split("[[ped_group]]\n");
    let mut text = parts.next().unwrap().to_string();
    for (g, part) in parts.enumerate() {
        text += &format!("[[ped_group]]\nmodel = \"{}\"\n{part}", models[g]);
    }
    Arc::new(
        parse_scenario(&text, Path::new("crossing_mixed.toml")).unwrap_or_else(|e| panic!("{e}")),
    )
}

#[test]
fn a_file_crowd_may_mix_sfm_and_orca_groups() {
    // Every step a pedestrian's action comes from its own group's model, computed from the
    // whole crowd's pre-step state; so after the first step each group of the mixed crowd moves
    // as in the crowd of its model alone (same seed, same layout: the velocities, as the
    // positions of a step from rest do not depend on its action), and the pure crowds differ.
    let eastbound = 0..8; // the first group's slots
    let northbound = 8..16;
    let step1 = |models: [&str; 2]| {
        let mut env = env_of(crossing_with(models), 7);
        env.reset(None);
        env.step(&[0.0; 5]);
        env.snapshot().ped_vel.clone()
    };
    let (sfm, orca, mixed) = (
        step1(["sfm", "sfm"]),
        step1(["orca", "orca"]),
        step1(["sfm", "orca"]),
    );
    assert_eq!(mixed[eastbound.clone()], sfm[eastbound.clone()]);
    assert_eq!(mixed[northbound.clone()], orca[northbound.clone()]);
    assert_ne!(sfm[northbound.clone()], orca[northbound]);
    assert_ne!(sfm[eastbound.clone()], orca[eastbound]);
    // and the reverse assignment
    let reverse = step1(["orca", "sfm"]);
    assert_eq!(reverse[0..8], orca[0..8]);
    assert_eq!(reverse[8..16], sfm[8..16]);
    // whole episodes run
    let mut env = env_of(crossing_with(["sfm", "orca"]), 7);
    for _ in 0..3 {
        env.reset(None);
        while !env.step(&[0.0; 5]).done() {}
    }
}

#[test]
fn a_restored_env_goes_on_exactly_with_routes_and_the_route_stream() {
    // Respawning flows, looping walkers and a doorway: save mid-episode, go on 100 steps, and
    // a fresh env restored from the save (as `--resume` does, without a reset) must give the
    // same steps; pedestrians reach their goals and respawn or turn back meanwhile.
    for name in [
        "crossing_flows.toml",
        "corridor_pillars.toml",
        "doorway.toml",
    ] {
        let file = shipped(name);
        let mut env = env_of(file.clone(), 3);
        env.reset(None);
        for _ in 0..40 {
            assert!(!env.step(&[0.0; 5]).done());
        }
        let snap = env.save_state();
        assert!(snap.routes.is_some(), "{name}");
        let run = |env: &mut CrowdEnv| {
            (0..100)
                .map(|k| {
                    let a = [((k % 7) as f32) / 7.0 - 0.5; 5];
                    let s = env.step(&a);
                    let out = format!("{:?} {:?}", s, env.snapshot().ped_pos);
                    if s.done() {
                        env.reset(None);
                    }
                    out
                })
                .collect::<Vec<_>>()
        };
        let straight = run(&mut env);
        let mut fresh = env_of(file, 99);
        fresh.restore_state(&snap);
        assert_eq!(run(&mut fresh), straight, "{name}");
    }
}
