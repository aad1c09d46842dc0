//! The counterfactual "impact on humans" metrics (docs/evaluation.md, "Impact on humans"): a
//! robot standing on a pedestrian's path delays it against the same episode without the robot,
//! the run without the robot is the free walk, and `--counterfactual` changes no other number.

use glam::{DVec2, Vec2};
use throng::env::{CrowdEnv, EnvConfig};
use throng::eval::counterfactual::{ImpactObserver, ImpactSink, run_without_robot};
use throng::eval::metrics::EpisodeRecorder;
use throng::eval::step_observer::StepObserver;
use throng::eval::{Baseline, BaselineSpec, PolicySpec, SweepConfig, run_sweep};
use throng::sim::WorldState;
use throng::sim::builtin_scenarios::Scenario;

/// One pedestrian from (−1, 0) to (1, 0); the robot at rest at (0, 0.05), just off its line,
/// its goal far away.
fn standing_robot_env() -> CrowdEnv {
    let mut env = CrowdEnv::new(EnvConfig::evaluation(Scenario::Random, 1), 9).unwrap();
    env.reset(None);
    let state = WorldState {
        pos: vec![Vec2::new(0.0, 0.05), Vec2::new(-1.0, 0.0)],
        vel: vec![Vec2::ZERO; 2],
        goal: vec![Vec2::new(0.0, 1.9), Vec2::new(1.0, 0.0)],
    };
    env.reset_to_state(&state, 1);
    env
}

/// The episode of [`standing_robot_env`], the robot standing there throughout (action −1: no
/// force), watched by an [`ImpactObserver`].
fn standing_robot_episode() -> (CrowdEnv, ImpactSink, u32) {
    let mut env = standing_robot_env();
    let sink = ImpactSink::default();
    let mut obs = ImpactObserver::new(0, sink.clone());
    obs.on_reset(&env);
    let s = env.snapshot();
    let mut rec = EpisodeRecorder::new(0, s.robot_pos, s.goal);
    let rest = [-1.0f32; 5];
    loop {
        let step = env.step(&rest);
        rec.record(&rest, &step, env.snapshot().robot_pos);
        obs.on_step(&env, &rest, &step);
        if step.done() {
            break;
        }
    }
    let record = rec.finish();
    obs.on_end(&env, &record);
    (env, sink, record.steps)
}

#[test]
fn a_robot_standing_on_the_path_delays_the_pedestrian() {
    let (_, sink, steps) = standing_robot_episode();
    assert_eq!(steps, 100, "the standing robot times out");
    let got = sink.take();
    assert_eq!(got.len(), 1);
    let impact = got[0].1.expect("an SFM crowd reacts");
    eprintln!("standing robot: {impact:?}");
    assert!(impact.delay > 0.5, "{impact:?}");
    assert!(impact.extra_path.abs() > 1e-3, "{impact:?}");
    assert!(impact.social_work > 0.0, "{impact:?}");
}

#[test]
fn without_the_robot_the_pedestrian_walks_straight_to_its_goal() {
    let env = standing_robot_env();
    let start = env.save_state();
    let goals = [DVec2::new(1.0, 0.0)];
    let alone = run_without_robot(&env, &start, 100, &goals).unwrap();
    assert_eq!(alone.pos.len(), 101);
    // nothing pulls it off the x axis: a straight walk, so its path is its displacement
    let xs: Vec<f64> = alone.pos.iter().map(|p| p[0].unwrap().x).collect();
    assert!(alone.pos.iter().all(|p| p[0].unwrap().y == 0.0));
    let path = alone.path_length(0);
    let reach = xs.iter().copied().fold(f64::MIN, f64::max);
    assert!(path >= reach - xs[0] - 1e-9);
    assert!(
        alone.arrival(0, 0.1) < 10.0,
        "it arrives within the horizon"
    );
}

#[test]
fn the_counterfactual_changes_no_other_number() {
    let cfg = SweepConfig {
        densities: vec![11],
        seeds: vec![9],
        episodes: 4,
        ..SweepConfig::default()
    };
    let specs: Vec<Box<dyn PolicySpec>> = vec![Box::new(BaselineSpec::new(Baseline::Orca))];
    let plain = run_sweep(&specs, &cfg, &|| {}).unwrap();
    let with = run_sweep(
        &specs,
        &SweepConfig {
            counterfactual: true,
            ..cfg
        },
        &|| {},
    )
    .unwrap();
    for (a, b) in plain[0].episodes.iter().zip(&with[0].episodes) {
        assert_eq!(a.social.impact, None);
        let impact = b.social.impact.expect("measured with --counterfactual");
        assert!(impact.social_work >= 0.0 && impact.delay.is_finite());
        let mut b = b.clone();
        b.social.impact = None;
        assert_eq!(*a, b);
    }
}
