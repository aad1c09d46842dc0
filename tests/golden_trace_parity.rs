//! Parity with the reference environment's golden traces (docs/reference-mode.md Appendix C): the MT19937 port,
//! the evaluation layouts, and step-by-step replays of the eval and training traces.

mod common;

use glam::Vec2;
use serde_json::Value;
use throng::env::{CrowdEnv, EnvConfig};
use throng::sim::WorldState;
use throng::sim::builtin_scenarios::Scenario;
use throng::sim::rng::{NumpyLegacyRng, ScenarioRng};

/// Position and velocity tolerance over whole episodes, m and m/s (measured: 0, bit-exact).
const STATE_TOL: f32 = 1e-6;
/// Observation tolerance (raw features; measured: 2.4e-7, one f32 ulp of the f64 scalars).
const OBS_TOL: f32 = 1e-6;
/// Reward tolerance (measured: 2.1e-7, r_pss from the f32 potential).
const REWARD_TOL: f64 = 1e-6;

fn vec2s(v: &Value) -> Vec<Vec2> {
    v.as_array()
        .expect("array of points")
        .iter()
        .map(|p| Vec2::new(p[0].as_f64().unwrap() as f32, p[1].as_f64().unwrap() as f32))
        .collect()
}

fn floats(v: &Value) -> Vec<f32> {
    v.as_array()
        .expect("array")
        .iter()
        .map(|x| x.as_f64().unwrap() as f32)
        .collect()
}

fn state(v: &Value) -> WorldState {
    WorldState {
        pos: vec2s(&v["pos"]),
        vel: vec2s(&v["vel"]),
        goal: vec2s(&v["goal"]),
    }
}

fn max_abs_diff(a: &[Vec2], b: &[Vec2]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f32::max)
}

fn assert_obs(label: &str, got: &[f32], want: &[f32]) -> f32 {
    assert_eq!(got.len(), want.len(), "{label}: length");
    let mut worst = 0.0f32;
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let d = (g - w).abs();
        assert!(
            d <= OBS_TOL,
            "{label}: obs[{i}] = {g}, trace {w} (|Δ| = {d})"
        );
        worst = worst.max(d);
    }
    worst
}

#[test]
fn mt19937_port_reproduces_numpy_draws() {
    let g = common::golden();
    let rc = &g["rng_check"];
    let mut rng = NumpyLegacyRng::new(42);
    for want in rc["uniform_m1p1_x6"].as_array().unwrap() {
        assert_eq!(rng.uniform(-1.1, 1.1), want.as_f64().unwrap());
    }
    let mut rng = NumpyLegacyRng::new(7);
    for want in rc["randint_11_17_x10_seed7"].as_array().unwrap() {
        assert_eq!(rng.randint(11, 17), want.as_i64().unwrap());
    }
}

#[test]
fn reference_rng_seed_42_reproduces_the_eval_layouts() {
    let g = common::golden();
    let mut env = CrowdEnv::new(EnvConfig::evaluation(Scenario::Random, 11), 42).unwrap();
    for (e, ep) in g["eval_trace"]["episodes"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let init_obs = env.reset(None);
        let want = state(&ep["init"]);
        let got = env.state();
        assert_eq!(got.pos, want.pos, "episode {e}: initial positions");
        assert_eq!(got.goal, want.goal, "episode {e}: goals");
        assert_eq!(got.vel, want.vel, "episode {e}: velocities");
        assert_obs(
            &format!("episode {e} init"),
            &init_obs,
            &floats(&ep["init_obs"]),
        );
    }
}

#[test]
fn eval_trace_replays_step_for_step() {
    let g = common::golden();
    let mut env = CrowdEnv::new(EnvConfig::evaluation(Scenario::Random, 11), 42).unwrap();
    let (mut worst_state, mut worst_obs, mut worst_r) = (0.0f32, 0.0f32, 0.0f64);
    for (e, ep) in g["eval_trace"]["episodes"]
        .as_array()
        .unwrap()
        .iter()
        .enumerate()
    {
        let init = state(&ep["init"]);
        env.reset_to_state(&init, init.pos.len() - 1);
        for (t, s) in ep["steps"].as_array().unwrap().iter().enumerate() {
            let label = format!("episode {e} step {t}");
            let a = floats(&s["action"]);
            let step = env.step(&[a[0], a[1], a[2], a[3], a[4]]);
            let done = s["done"].as_bool().unwrap();
            assert_eq!(step.done(), done, "{label}: done");
            assert_eq!(
                step.truncated,
                s["truncated"].as_bool().unwrap(),
                "{label}: truncated"
            );
            assert_eq!(
                step.info.collisions as i64,
                s["collisions"].as_i64().unwrap(),
                "{label}: collisions"
            );
            assert_eq!(
                step.info.goal_reached,
                s["goal_reached"].as_bool().unwrap(),
                "{label}: goal"
            );
            assert_eq!(
                step.info.freezing,
                s["freezing"].as_bool().unwrap(),
                "{label}: freezing"
            );
            for (name, got, want) in [
                ("min_dist", step.info.min_dist, &s["min_dist"]),
                ("dist_to_goal", step.info.dist_to_goal, &s["dist_to_goal"]),
            ] {
                let w = want.as_f64().unwrap() as f32;
                assert!((got - w).abs() <= STATE_TOL, "{label}: {name} {got} vs {w}");
            }
            for (name, got, want) in [
                ("reward_env", step.reward.extrinsic.total, &s["reward_env"]),
                ("r_pss", step.reward.r_pss, &s["r_pss"]),
            ] {
                let w = want.as_f64().unwrap();
                assert!(
                    (got - w).abs() <= REWARD_TOL,
                    "{label}: {name} {got} vs {w}"
                );
                worst_r = worst_r.max((got - w).abs());
            }
            let want_obs = if done { &s["terminal_obs"] } else { &s["obs"] };
            worst_obs = worst_obs.max(assert_obs(&label, &step.obs, &floats(want_obs)));
            if !done {
                let want = state(&s["state_after"]);
                let got = env.state();
                let d = max_abs_diff(&got.pos, &want.pos).max(max_abs_diff(&got.vel, &want.vel));
                assert!(d <= STATE_TOL, "{label}: state differs by {d}");
                worst_state = worst_state.max(d);
            }
        }
    }
    eprintln!("eval_trace: worst |Δ| state {worst_state:e}, obs {worst_obs:e}, reward {worst_r:e}");
}

#[test]
fn train_env_trace_replays_with_parked_slots() {
    let g = common::golden();
    let tr = &g["train_env_trace"];
    let mut cfg = EnvConfig::training(Scenario::Circle);
    cfg.n_slots = 16;
    // The trace seeds the global RNG with 10 before construction (see its `desc`).
    let mut env = CrowdEnv::new(cfg, 10).unwrap();
    let init_obs = env.reset(None);
    assert_eq!(
        env.active_count() as i64,
        tr["active_npc_count"].as_i64().unwrap()
    );
    let want = state(&tr["init"]);
    let got = env.state();
    assert!(
        max_abs_diff(&got.pos, &want.pos) <= STATE_TOL,
        "initial layout"
    );
    assert_eq!(got.goal.len(), want.goal.len());
    assert!(max_abs_diff(&got.goal, &want.goal) <= STATE_TOL, "goals");
    assert_obs("train init", &init_obs, &floats(&tr["init_obs"]));
    let mut worst = 0.0f32;
    for (t, s) in tr["steps"].as_array().unwrap().iter().enumerate() {
        let label = format!("train step {t}");
        let a = floats(&s["action"]);
        let step = env.step(&[a[0], a[1], a[2], a[3], a[4]]);
        assert_eq!(
            step.info.collisions as i64,
            s["collisions"].as_i64().unwrap(),
            "{label}"
        );
        let w = s["reward_env"].as_f64().unwrap();
        assert!(
            (step.reward.extrinsic.total - w).abs() <= REWARD_TOL,
            "{label}: reward"
        );
        assert_obs(&label, &step.obs, &floats(&s["obs"]));
        let want = state(&s["state_after"]);
        let got = env.state();
        let d = max_abs_diff(&got.pos, &want.pos).max(max_abs_diff(&got.vel, &want.vel));
        assert!(d <= STATE_TOL, "{label}: state differs by {d}");
        worst = worst.max(d);
    }
    eprintln!("train_env_trace: worst |Δ| state {worst:e}");
}
