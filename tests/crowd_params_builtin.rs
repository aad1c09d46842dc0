//! Claim: a crowd parameter set (`throng.crowd/1`, docs/realism.md) steers a built-in
//! scenario's crowd when a training config (`train.crowd`) or `eval --crowd` names it. The paper's
//! own constants written as a set give the reference crowd bit for bit; the fitted set gives
//! another crowd, whose SFM constants are the set's with v0 × its `observed` factor; the robot's
//! ORCA and SFM oracles keep their own constants. A set for a scenario file, of another model,
//! missing or malformed, or for a mix of files only is one error line.

mod common;

use common::cli::{fresh_dir, throng};
use glam::Vec2;
use std::path::Path;
use std::sync::Arc;
use throng::env::{CrowdEnv, EnvConfig, EnvError};
use throng::rl::config::RunConfig;
use throng::rl::train::training_env_configs;
use throng::sim::builtin_scenarios::Scenario;
use throng::sim::crowd_params::{CrowdParams, OrcaCrowd, SfmCrowd, SpeedRule, load_crowd_params};
use throng::sim::pedestrian_model::PedestrianModel;
use throng::sim::steering::SfmParams;

const FITTED: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/crowds/ucy_sfm.toml");

/// The pedestrians' positions over `steps` steps of a robot holding still, 12 pedestrians.
fn crowd_paths(crowd: Option<CrowdParams>, steps: usize) -> Vec<Vec<Vec2>> {
    let cfg = EnvConfig::evaluation(Scenario::Random, 12).with_crowd(crowd.map(Arc::new));
    let mut env = CrowdEnv::new(cfg, 42).unwrap();
    env.reset(None);
    (0..steps)
        .map(|_| {
            env.step(&[0.0; 5]);
            env.snapshot().ped_pos.clone()
        })
        .collect()
}

#[test]
fn the_papers_constants_as_a_set_are_the_reference_crowd() {
    let reference = crowd_paths(None, 60);
    let as_set = crowd_paths(Some(CrowdParams::Sfm(SfmCrowd::paper())), 60);
    assert_eq!(reference, as_set);
}

#[test]
fn the_fitted_set_steers_the_crowd_with_its_constants() {
    let fitted = load_crowd_params(Path::new(FITTED)).unwrap();
    let CrowdParams::Sfm(s) = &fitted else {
        panic!("ucy_sfm.toml is an SFM set")
    };
    let SpeedRule::Observed(k) = s.desired_speed else {
        panic!("the fitted set scales the observed speed")
    };
    let cfg =
        EnvConfig::evaluation(Scenario::Random, 12).with_crowd(Some(Arc::new(fitted.clone())));
    let env = CrowdEnv::new(cfg, 42).unwrap();
    let p = env.world().resource::<SfmParams>();
    let paper = SfmParams::default();
    assert_eq!(p.desired_speed, k * paper.desired_speed);
    assert_eq!(
        (p.tau, p.repulsion, p.repulsion_range, p.force_clip),
        (s.tau, s.repulsion, s.repulsion_range, s.force_clip)
    );
    // the built-in world's wall and pair cutoff stay the paper's
    assert_eq!(
        (p.wall_repulsion, p.pair_cutoff),
        (paper.wall_repulsion, paper.pair_cutoff)
    );
    // … and the crowd walks otherwise
    let moved = crowd_paths(Some(fitted), 60);
    assert_ne!(moved, crowd_paths(None, 60));
}

#[test]
fn an_orca_set_makes_orca_pedestrians() {
    let orca = CrowdParams::Orca(OrcaCrowd::paper());
    let cfg = EnvConfig::evaluation(Scenario::Random, 8).with_crowd(Some(Arc::new(orca)));
    assert_eq!(cfg.pedestrians, PedestrianModel::Orca);
    assert!(cfg.validate().is_ok());
}

#[test]
fn a_set_of_another_model_is_refused() {
    let mut cfg = EnvConfig::evaluation(Scenario::Random, 8)
        .with_crowd(Some(Arc::new(CrowdParams::Orca(OrcaCrowd::paper()))));
    cfg.pedestrians = PedestrianModel::Sfm;
    let e = cfg.validate().unwrap_err();
    assert!(matches!(e, EnvError::CrowdModel { .. }), "{e}");
    assert!(
        e.to_string().contains("orca") && e.to_string().contains("sfm"),
        "{e}"
    );
}

fn config_with(crowd: &str, mix: &str) -> RunConfig {
    let mut cfg: RunConfig = toml::from_str("name = \"t\"").unwrap();
    cfg.ppo.n_envs = 4;
    cfg.train.crowd = Some(crowd.to_string());
    cfg.train.scenario_mix = mix.to_string();
    cfg
}

#[test]
fn train_crowd_reaches_every_built_in_env_and_no_file_env() {
    let doorway = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/doorway.toml");
    let cfg = config_with(FITTED, &format!("random:0.5,file:{doorway}:0.5"));
    let envs = training_env_configs(&cfg).unwrap();
    let fitted = load_crowd_params(Path::new(FITTED)).unwrap();
    let (files, builtins): (Vec<_>, Vec<_>) = envs.iter().partition(|e| e.file.is_some());
    assert_eq!((files.len(), builtins.len()), (2, 2));
    assert!(builtins.iter().all(|e| e.crowd.as_deref() == Some(&fitted)));
    assert!(files.iter().all(|e| e.crowd.is_none()));
}

#[test]
fn a_bad_train_crowd_is_one_line() {
    let doorway = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/doorway.toml");
    for (crowd, mix, needle) in [
        ("no/such/crowd.toml", "random:1.0", "train.crowd"),
        (
            FITTED,
            &format!("file:{doorway}:1.0") as &str,
            "only scenario files",
        ),
    ] {
        let e = training_env_configs(&config_with(crowd, mix))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}

#[test]
fn eval_crowd_errors_are_one_line() {
    let out_dir = fresh_dir("crowd-params", "eval");
    let out = out_dir.to_str().unwrap();
    let bad = out_dir.join("bad.toml");
    std::fs::write(
        &bad,
        "schema = \"throng.crowd/1\"\nmodel = \"sfm\"\ncolour = 1\n",
    )
    .unwrap();
    let doorway = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenarios/doorway.toml");
    for (args, needle) in [
        (vec!["--crowd", "no/such.toml"], "--crowd"),
        (vec!["--crowd", bad.to_str().unwrap()], "colour"),
        (
            vec!["--crowd", FITTED, "--scenario", doorway],
            "--crowd applies to the built-in scenarios",
        ),
    ] {
        let mut a = vec!["eval", "--policy", "orca", "--episodes", "1", "--out", out];
        a.extend(args);
        let o = throng(&a);
        assert!(!o.status.success());
        let err = String::from_utf8_lossy(&o.stderr);
        let line = err.trim();
        assert!(line.contains(needle), "{a:?}: {line}");
        assert_eq!(line.lines().count(), 1, "{a:?}: {line}");
    }
}

#[test]
fn eval_on_the_fitted_crowd_differs_from_the_papers() {
    let dir = fresh_dir("crowd-params", "sweep");
    let run = |name: &str, crowd: Option<&str>| {
        let out = dir.join(name);
        let mut a = vec![
            "eval",
            "--policy",
            "orca",
            "--densities",
            "13",
            "--seeds",
            "9",
            "--episodes",
            "20",
            "--out",
            out.to_str().unwrap(),
        ];
        if let Some(c) = crowd {
            a.extend(["--crowd", c]);
        }
        let o = throng(&a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("episodes.csv")).unwrap()
    };
    assert_ne!(run("paper", None), run("fitted", Some(FITTED)));
}

#[test]
fn inspect_replay_commands_name_the_crowd() {
    let dir = fresh_dir("crowd-params", "inspect");
    let o = throng(&[
        "inspect",
        "--policy",
        "orca",
        "--crowd",
        FITTED,
        "--densities",
        "11",
        "--seeds",
        "9",
        "--episodes",
        "5",
        "--recordings",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let index = std::fs::read_to_string(dir.join("orca/index.md")).unwrap();
    // ORCA fails most episodes among the fitted crowd: every replay command carries the set
    let commands: Vec<&str> = index
        .lines()
        .filter(|l| l.contains("`throng record"))
        .collect();
    assert!(!commands.is_empty(), "{index}");
    assert!(
        commands
            .iter()
            .all(|l| l.contains(&format!("--crowd {FITTED}`"))),
        "{index}"
    );
}
