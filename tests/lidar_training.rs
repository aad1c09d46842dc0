//! `throng train` on scenario files with `[observation] lidar` (the MLP and the LSTM): a few
//! updates give checkpoints of 115 + 32 inputs whose normaliser saw the rays, which `eval`,
//! `record` and `inspect` run on the lidar file and refuse elsewhere with one line; `--resume`
//! keeps the width; runs are the same on one or two threads; the networks that read 115 values
//! only (SARL, DS-RNN) and mixes of several widths are refused with one line; the shipped lidar
//! files and config are the plain ones plus the lidar.

mod common;

use common::cli::{
    LIDAR_SCENARIOS, assert_ok, assert_one_line, eval_one_episode, inspect_one_episode,
    shipped_scenario as shipped, small_run_config, throng, throng_with, train,
};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use throng::agents::CheckpointSpec;
use throng::env::{CrowdEnv, EnvConfig};
use throng::eval::PolicySpec;
use throng::obs::ObsNormalizer;
use throng::rl::checkpoint::{FORMAT_VERSION, obs_layout};
use throng::rl::config::RunConfig;
use throng::rl::train::training_env_configs;
use throng::rl::{Architecture, Checkpoint, CheckpointMeta, DeviceKind, Network};
use throng::sim::scenario_files::{LidarConfig, load_scenario_file};

fn dir(name: &str) -> PathBuf {
    common::cli::fresh_dir("lidar-train", name)
}

/// The two small lidar files (doorway: 10 pedestrians, crossing flows: 16).
fn lidar_mix() -> String {
    format!(
        "file:{}:0.5,file:{}:0.5",
        shipped("lidar/doorway.toml"),
        shipped("lidar/crossing_flows.toml")
    )
}

fn load(dir: &Path) -> Checkpoint {
    Checkpoint::load(dir, &DeviceKind::Flex.device()).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_lidar_mix_trains_a_147_input_mlp_that_runs_on_the_lidar_file_only() {
    trains_a_147_input_network("mlp", Architecture::Mlp);
}

#[test]
fn a_lidar_mix_trains_a_147_input_lstm_that_runs_on_the_lidar_file_only() {
    trains_a_147_input_network("lstm", Architecture::Lstm);
}

fn trains_a_147_input_network(network: &str, arch: Architecture) {
    let d = dir(&format!("train-{network}"));
    let cfg = small_run_config(&d, "lidar.toml", network, &lidar_mix(), 2);
    let run = d.join("run");
    assert_ok(&train(&cfg, &run, 5, &[]));
    for part in ["final", "periodic"] {
        let ck = load(&run.join(part));
        assert_eq!(ck.net.architecture(), arch, "{part}");
        assert_eq!(ck.meta.obs_dim, 147, "{part}");
        assert_eq!(ck.meta.obs_layout, "pss_social_115+lidar32", "{part}");
        assert_eq!(ck.net.obs_dim(), 147, "{part}");
        // the rays reached the normaliser: ranges in (0, 3] m move every mean off its 0
        let rays = &ck.normalizer.mean[115..];
        assert_eq!(rays.len(), 32);
        assert!(rays.iter().all(|m| *m > 0.1 && *m <= 3.0), "{rays:?}");
    }
    let fin = run.join("final");
    let fin = fin.to_str().unwrap();
    let eval = |scenario: &str| eval_one_episode(Path::new(fin), scenario, &d.join("eval"));
    assert_ok(&eval(&shipped("lidar/doorway.toml")));
    let fix = "[observation] lidar = { rays = 32";
    assert_one_line(
        &eval(&shipped("doorway.toml")),
        &["147", "115 (no lidar)", fix],
    );
    assert_one_line(&eval("random"), &["147", "scenario random", fix]);
    let rays16 = d.join("doorway_16.toml");
    let text = std::fs::read_to_string(shipped("lidar/doorway.toml"))
        .unwrap()
        .replace("rays = 32", "rays = 16");
    std::fs::write(&rays16, text).unwrap();
    assert_one_line(
        &eval(rays16.to_str().unwrap()),
        &["147", "131 (115 + 16 lidar rays)", fix],
    );
    let rrd = d.join("ep.rrd");
    let record = |scenario: &str| {
        throng(&[
            "record",
            "--policy",
            fin,
            "--scenario",
            scenario,
            "--out",
            rrd.to_str().unwrap(),
        ])
    };
    assert_ok(&record(&shipped("lidar/doorway.toml")));
    assert!(rrd.is_file());
    assert_one_line(&record(&shipped("doorway.toml")), &["147", fix]);
    let recordings = d.join("recordings");
    let inspect = |scenario: &str| inspect_one_episode(Path::new(fin), scenario, &recordings);
    // inspect replays each failure and checks it reproduces the sweep: the rays are fed the same
    assert_ok(&inspect(&shipped("lidar/crossing_flows.toml")));
    assert_one_line(&inspect(&shipped("crossing_flows.toml")), &["147", fix]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn resuming_a_lidar_run_keeps_its_width() {
    for network in ["mlp", "lstm"] {
        resumes_at_its_width(network);
    }
}

fn resumes_at_its_width(network: &str) {
    let d = dir(&format!("resume-{network}"));
    let cfg = small_run_config(&d, "lidar.toml", network, &lidar_mix(), 1);
    let run = d.join("run");
    assert_ok(&train(&cfg, &run, 5, &[]));
    assert_ok(&train(&cfg, &run, 5, &["--resume", "--timesteps", "256"]));
    let ck = load(&run.join("periodic"));
    assert_eq!((ck.meta.obs_dim, ck.meta.num_timesteps), (147, Some(256)));
    let metrics = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    let updates: Vec<&str> = metrics
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(updates, ["1", "2"], "{metrics}");
    // the same run folder with a mix of another width
    let plain = small_run_config(
        &d,
        "plain.toml",
        network,
        &format!("file:{}:1.0", shipped("doorway.toml")),
        1,
    );
    assert_one_line(
        &train(&plain, &run, 5, &["--resume", "--timesteps", "384"]),
        &[
            "147 observation values (115 + 32 lidar rays)",
            "gives 115 observation values",
            "resume with the same config",
        ],
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn lidar_training_is_the_same_on_one_or_two_threads() {
    for network in ["mlp", "lstm"] {
        the_same_on_one_or_two_threads(network);
    }
}

fn the_same_on_one_or_two_threads(network: &str) {
    let d = dir(&format!("threads-{network}"));
    let cfg = small_run_config(&d, "lidar.toml", network, &lidar_mix(), 2);
    let trained = |threads: &str| {
        let run = d.join(format!("run{threads}"));
        let args = [
            "train",
            "--seed",
            "8",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ];
        assert_ok(&throng_with(&args, &[("RAYON_NUM_THREADS", threads)]));
        // NOTE: model.bpk holds random parameter ids; the tensors are what must agree
        let ck = load(&run.join("final"));
        (ck.net.to_sb3_state_dict(), ck.normalizer)
    };
    let (w1, n1) = trained("1");
    let (w2, n2) = trained("2");
    assert!(w1 == w2, "{network}: the weights differ");
    assert_eq!(n1, n2, "{network}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn other_networks_and_mixed_widths_are_refused_with_one_line() {
    let d = dir("refuse");
    for network in ["sarl", "ds_rnn"] {
        let cfg = small_run_config(&d, "net.toml", network, &lidar_mix(), 1);
        assert_one_line(
            &train(&cfg, &d.join("run"), 5, &[]),
            &[
                &format!("network = \"{network}\""),
                "147 observation values (115 + 32 lidar rays)",
                "network = \"mlp\"",
            ],
        );
    }
    let rays16 = d.join("doorway_16.toml");
    let text = std::fs::read_to_string(shipped("lidar/doorway.toml"))
        .unwrap()
        .replace("rays = 32", "rays = 16");
    std::fs::write(&rays16, text).unwrap();
    for mix in [
        format!(
            "file:{}:0.5,file:{}:0.5",
            shipped("lidar/doorway.toml"),
            shipped("doorway.toml")
        ),
        format!("file:{}:0.5,random:0.5", shipped("lidar/doorway.toml")),
        format!(
            "file:{}:0.5,file:{}:0.5",
            shipped("lidar/doorway.toml"),
            rays16.display()
        ),
    ] {
        let cfg = small_run_config(&d, "mix.toml", "mlp", &mix, 1);
        assert_one_line(
            &train(&cfg, &d.join("run"), 5, &[]),
            &["needs the same [observation] lidar"],
        );
    }
    assert!(
        !d.join("run").join("periodic").exists(),
        "a refused run wrote no checkpoint"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_lidar_files_are_the_shipped_scenarios_with_a_32_ray_lidar() {
    for name in LIDAR_SCENARIOS {
        let plain = load_scenario_file(Path::new(&shipped(&format!("{name}.toml")))).unwrap();
        let mut lidar =
            load_scenario_file(Path::new(&shipped(&format!("lidar/{name}.toml")))).unwrap();
        assert_eq!(plain.lidar, None);
        assert_eq!(
            lidar.lidar,
            Some(LidarConfig {
                rays: 32,
                range: 3.0
            })
        );
        assert_eq!(lidar.name, format!("{name}_lidar"));
        lidar.lidar = None;
        lidar.name = plain.name.clone();
        lidar.path = plain.path.clone();
        assert!(
            lidar == plain,
            "{name}: the lidar copy drifted from the file"
        );
    }
}

#[test]
fn the_shipped_lidar_config_is_pss_social_files_on_the_lidar_files() {
    let root = env!("CARGO_MANIFEST_DIR");
    let cfg =
        RunConfig::load(&Path::new(root).join("assets/configs/pss_social_lidar.toml")).unwrap();
    let files =
        RunConfig::load(&Path::new(root).join("assets/configs/pss_social_files.toml")).unwrap();
    assert_eq!(
        cfg.train.scenario_mix,
        files
            .train
            .scenario_mix
            .replace("scenarios/", "scenarios/lidar/")
    );
    let mut same = cfg.clone();
    same.name = files.name.clone();
    same.train.scenario_mix = files.train.scenario_mix.clone();
    assert!(same == files, "only the name and the mix differ");
    // the mix names paths relative to the repository root, where `throng train` runs
    let mut here = cfg.clone();
    here.train.scenario_mix = cfg
        .train
        .scenario_mix
        .replace("file:", &format!("file:{root}/"));
    let envs = training_env_configs(&here).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(envs.len(), 64);
    assert!(envs.iter().all(|e| e.obs.obs_dim() == 147));
}

#[test]
fn a_lidar_checkpoint_acts_on_the_rays_the_env_gives() {
    let device = DeviceKind::Flex.device();
    let file = load_scenario_file(Path::new(&shipped("lidar/doorway.toml"))).unwrap();
    // burn's random init: every input moves the action a little
    let net = Network::with_obs_dim(Architecture::Mlp, 147, &device).unwrap();
    let ck = || Checkpoint {
        net: net.clone(),
        normalizer: ObsNormalizer::new(147),
        meta: CheckpointMeta {
            format_version: FORMAT_VERSION,
            architecture: Architecture::Mlp.name().into(),
            obs_layout: obs_layout(147),
            obs_dim: 147,
            lidar_range_m: None,
            kinematics: None,
            action_dim: 5,
            agent_name: "lidar".into(),
            seed: None,
            num_timesteps: None,
            source: "test".into(),
        },
    };
    let mut env = CrowdEnv::new(EnvConfig::from_file(Arc::new(file)), 3).unwrap();
    let mut policy = CheckpointSpec::new(ck(), None, DeviceKind::Flex).build();
    let mut obs = env.reset(None);
    let reference = ck();
    for _ in 0..5 {
        let a = policy.act(&env, &obs);
        let seen = reference.act_batch(&[[&obs[..], env.lidar()].concat()], &device)[0];
        // the same 115 values with nothing in range on every ray
        let blind = reference.act_batch(&[[&obs[..], &[3.0f32; 32][..]].concat()], &device)[0];
        assert_eq!(a, seen);
        assert_ne!(a, blind, "the doorway's walls are within 3 m");
        obs = env.step(&a).obs;
    }
}
