//! Steps throng's Rust `CrowdEnv` for the Python parity test (`python/tests/test_parity.py`):
//! reads `{"config": {...}, "actions": [[f32; 5], ...]}` on stdin, builds the config with the
//! Rust API alone, steps (resetting on done) and prints every step's results as JSON.

use serde_json::{Value, json};
use std::io::Read;
use std::path::Path;
use std::sync::Arc;
use throng::env::{CrowdEnv, EnvConfig};
use throng::reward::beta3;
use throng::rl::config::RunConfig;
use throng::sim::scenario_files::load_scenario_file;

fn main() -> anyhow::Result<()> {
    let mut input = String::new();
    std::io::stdin().read_to_string(&mut input)?;
    let v: Value = serde_json::from_str(&input)?;
    let c = &v["config"];
    let text = |k: &str| c[k].as_str().unwrap_or_default().to_string();
    let int = |k: &str| c[k].as_u64().unwrap_or_default();
    let mut cfg = match c["scenario_file"].as_str() {
        Some(path) => EnvConfig::from_file(Arc::new(load_scenario_file(Path::new(path))?)),
        None => {
            let mut cfg = EnvConfig::evaluation(
                text("scenario").parse().map_err(anyhow::Error::msg)?,
                int("num_npcs") as usize,
            );
            cfg.density = c["density"].as_array().map(|d| {
                (
                    d[0].as_u64().unwrap() as usize,
                    d[1].as_u64().unwrap() as usize,
                )
            });
            cfg.max_steps = int("max_steps") as u32;
            cfg.pedestrians = text("pedestrians").parse().map_err(anyhow::Error::msg)?;
            cfg
        }
    };
    cfg.obs.slots.k_cap = int("k_cap") as usize;
    cfg.obs.slots.sort_by_distance = c["sort"].as_bool().unwrap_or(true);
    cfg.rng = text("rng").parse().map_err(anyhow::Error::msg)?;
    // The caller names the run config's file: a binary shared by several checkouts of one
    // target dir must not bake in the path of the one that built it.
    cfg.reward = RunConfig::load(Path::new(&text("reward_toml")))?.reward;

    let mut env = CrowdEnv::new(cfg, int("seed"))?;
    let with_lidar = |env: &CrowdEnv, obs: &[f32]| [obs, env.lidar()].concat();
    let first = env.reset(None);
    let mut resets = vec![json!({"obs": with_lidar(&env, &first), "active": env.active_count()})];
    let mut steps = Vec::new();
    for (t, a) in v["actions"].as_array().unwrap().iter().enumerate() {
        let a: Vec<f32> = a
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        let s = env.step(&[a[0], a[1], a[2], a[3], a[4]]);
        let r = &env.config().reward;
        let reward = s
            .reward
            .training(beta3(&r.beta3, t as u64 + 1), r.collision_penalty);
        steps.push(json!({
            "obs": with_lidar(&env, &s.obs),
            "reward": reward,
            "r_env": s.reward.extrinsic.total,
            "r_pss": s.reward.r_pss,
            "terminated": s.terminated,
            "truncated": s.truncated,
            "collisions": s.info.collisions,
            "goal_reached": s.info.goal_reached,
            "freezing": s.info.freezing,
            "min_dist": s.info.min_dist,
            "dist_to_goal": s.info.dist_to_goal,
            "obstacle_collisions": s.info.obstacle_collisions,
            "min_obstacle_clearance": s.info.min_obstacle_clearance,
        }));
        if s.done() {
            let obs = env.reset(None);
            resets.push(json!({"obs": with_lidar(&env, &obs), "active": env.active_count()}));
        }
    }
    println!("{}", json!({"steps": steps, "resets": resets}));
    Ok(())
}
