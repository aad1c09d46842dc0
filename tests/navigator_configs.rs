//! Claim: the navigator's training keys do what docs/navigator.md says. `train.crowds` gives the
//! built-in envs their pedestrian sets round-robin (`"paper"`: the paper's constants) and leaves
//! the files' envs their own; `train.protocol` puts every training env under the profile (its
//! speed cap reaches the robot); both keys' bad values are one line. Every ablation config loads,
//! its envs validate, and none trains on a recording of the five standard test scenes.

use std::path::Path;
use throng::env::{CrowdEnv, EnvConfig};
use throng::rl::config::RunConfig;
use throng::rl::train::training_env_configs;
use throng::sim::crowd_params::load_crowd_params;
use throng::sim::pedestrian_model::PedestrianModel;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn asset(rel: &str) -> String {
    format!("{ROOT}/{rel}")
}

fn config(mix: &str) -> RunConfig {
    let mut cfg: RunConfig = toml::from_str("name = \"t\"").unwrap();
    cfg.ppo.n_envs = 8;
    cfg.train.scenario_mix = mix.to_string();
    cfg
}

#[test]
fn train_crowds_reach_the_built_in_envs_round_robin() {
    let orca = asset("assets/crowds/navigator/orca_walkers.toml");
    let ttc = asset("assets/crowds/ttc_published.toml");
    let doorway = asset("assets/scenarios/doorway.toml");
    let mut cfg = config(&format!("random:0.5,file:{doorway}:0.25,circle:0.25"));
    cfg.train.crowds = vec!["paper".into(), orca.clone(), ttc.clone()];
    let envs = training_env_configs(&cfg).unwrap();
    let orca = load_crowd_params(Path::new(&orca)).unwrap();
    let ttc = load_crowd_params(Path::new(&ttc)).unwrap();
    // envs 0-3 random, 4-5 the file, 6-7 circle: the built-ins take paper, orca, ttc, paper, orca, ttc
    let builtins: Vec<&EnvConfig> = envs.iter().filter(|e| e.file.is_none()).collect();
    assert_eq!(builtins.len(), 6);
    let expect = [None, Some(&orca), Some(&ttc)];
    for (i, e) in builtins.iter().enumerate() {
        assert_eq!(e.crowd.as_deref(), expect[i % 3], "built-in env {i}");
    }
    assert_eq!(
        builtins.iter().map(|e| e.pedestrians).collect::<Vec<_>>(),
        [
            PedestrianModel::Sfm,
            PedestrianModel::Orca,
            PedestrianModel::Ttc,
            PedestrianModel::Sfm,
            PedestrianModel::Orca,
            PedestrianModel::Ttc
        ]
    );
    assert!(
        envs.iter()
            .filter(|e| e.file.is_some())
            .all(|e| e.crowd.is_none())
    );
    // each set steers a crowd of its own: the three crowds walk apart from the same layout
    let paths: Vec<Vec<glam::Vec2>> = builtins[..3]
        .iter()
        .map(|c| {
            let mut env = CrowdEnv::new(EnvConfig::clone(c), 7).unwrap();
            env.reset(Some(3));
            for _ in 0..30 {
                env.step(&[0.0; 5]);
            }
            env.snapshot().ped_pos.clone()
        })
        .collect();
    assert_ne!(paths[0], paths[1]);
    assert_ne!(paths[1], paths[2]);
}

#[test]
fn bad_train_crowds_are_one_line() {
    let fitted = asset("assets/crowds/ucy_sfm.toml");
    let doorway = asset("assets/scenarios/doorway.toml");
    let mut both = config("random:1.0");
    both.train.crowd = Some(fitted.clone());
    both.train.crowds = vec!["paper".into(), fitted.clone()];
    let mut missing = config("random:1.0");
    missing.train.crowds = vec!["paper".into(), "no/such/set.toml".into()];
    let mut files_only = config(&format!("file:{doorway}:1.0"));
    files_only.train.crowds = vec![fitted];
    for (cfg, needle) in [
        (both, "both set"),
        (missing, "train.crowds"),
        (files_only, "only scenario files"),
    ] {
        let e = training_env_configs(&cfg).unwrap_err().to_string();
        assert!(e.contains(needle), "{e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}

#[test]
fn train_protocol_puts_every_env_under_the_profile() {
    let doorway = asset("assets/scenarios/doorway.toml");
    let mut cfg = config(&format!("random:0.5,file:{doorway}:0.5"));
    cfg.train.protocol = Some(asset("assets/protocols/holonomic_1p75.toml"));
    let envs = training_env_configs(&cfg).unwrap();
    for e in &envs {
        let p = e.protocol.as_ref().expect("every env under the profile");
        assert_eq!(p.name, "holonomic_1p75");
        // 1.75 m/s at the half-scale world's 0.5 units per metre
        assert_eq!(e.protocol_rules().speed_cap, Some(0.875));
    }
    // the cap reaches the robot: at full throttle it tops out at 0.875 units/s, above it without
    let top_speed = |cfg: EnvConfig| {
        let mut env = CrowdEnv::new(cfg, 1).unwrap();
        env.reset(Some(1));
        (0..20)
            .map(|_| {
                env.step(&[0.0, 1.0, 0.0, 1.0, 0.0]);
                env.snapshot().robot_vel.length()
            })
            .fold(0.0f32, f32::max)
    };
    let capped = top_speed(envs[0].clone());
    let free = top_speed(EnvConfig {
        protocol: None,
        ..envs[0].clone()
    });
    assert!(capped <= 0.875 + 1e-5, "{capped}");
    assert!(free > 0.9, "the uncapped robot reaches {free}");
    let mut bad = config("random:1.0");
    bad.train.protocol = Some("no/such/profile.toml".into());
    let e = training_env_configs(&bad).unwrap_err().to_string();
    assert!(e.contains("train.protocol"), "{e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

/// The five standard ETH/UCY test recordings: never trained on.
const TEST_RECORDINGS: [&str; 5] = [
    "biwi_eth",
    "biwi_hotel",
    "crowds_zara01",
    "crowds_zara02",
    "students003",
];

#[test]
fn every_ablation_config_loads_and_trains_on_no_test_scene() {
    let cwd = std::env::current_dir().unwrap();
    // NOTE: the configs name their files relative to the repository root, as `throng train` runs.
    std::env::set_current_dir(ROOT).unwrap();
    for name in [
        "navigator_ego",
        "navigator_range",
        "navigator_crowds",
        "navigator",
        "navigator_unicycle",
    ] {
        let cfg = RunConfig::load(Path::new(&format!("assets/configs/{name}.toml")))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(cfg.obs.frame, throng::obs::ObsFrame::Ego, "{name}");
        assert!(cfg.train.protocol.is_some(), "{name}");
        let envs = training_env_configs(&cfg).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(envs.len(), cfg.ppo.n_envs);
        for e in &envs {
            if let Some(spec) = e.file.as_ref().and_then(|f| f.replay.as_ref()) {
                let rec = &spec.recording.name;
                assert!(
                    !TEST_RECORDINGS.iter().any(|t| rec.contains(t)),
                    "{name} trains on test recording {rec}"
                );
            }
        }
    }
    std::env::set_current_dir(cwd).unwrap();
}
