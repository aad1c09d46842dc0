//! The lidar's range in checkpoints: a lidar run records it (`lidar_range_m`), 115-input
//! checkpoints do not (their `checkpoint.toml` keeps its keys); `eval`, `record` and `inspect`
//! run a lidar checkpoint on a lidar of its range and refuse another range with one line before
//! writing anything; a checkpoint written before the range was recorded runs on any range; a mix
//! of two ranges and a resume on another range are refused; the shipped lidar policy records the
//! range of the files it was trained on.

mod common;

use common::cli::{
    LIDAR_SCENARIOS, assert_ok, assert_one_line, eval_one_episode as eval, inspect_one_episode,
    shipped_scenario as shipped, small_run_config, throng, train,
};
use std::path::{Path, PathBuf};
use throng::obs::{OBS_DIM, ObsNormalizer};
use throng::rl::checkpoint::{FORMAT_VERSION, OBS_LAYOUT};
use throng::rl::{ActorCritic, Architecture, Checkpoint, CheckpointMeta, DeviceKind};
use throng::sim::scenario_files::load_scenario_file;

fn dir(name: &str) -> PathBuf {
    common::cli::fresh_dir("lidar-range", name)
}

/// A copy of the shipped `lidar/<name>` in `d` with the lidar's range set to `range` (text as
/// written in TOML).
fn with_range(d: &Path, name: &str, range: &str) -> String {
    let text = std::fs::read_to_string(shipped(&format!("lidar/{name}"))).unwrap();
    assert!(text.contains("range = 3.0 }"), "{name}");
    let p = d.join(format!("{range}m_{name}"));
    std::fs::write(
        &p,
        text.replace("range = 3.0 }", &format!("range = {range} }}")),
    )
    .unwrap();
    p.display().to_string()
}

fn load(dir: &Path) -> Result<Checkpoint, String> {
    Checkpoint::load(dir, &DeviceKind::Flex.device()).map_err(|e| e.to_string())
}

#[test]
fn a_lidar_checkpoint_runs_on_its_range_only_and_an_old_one_on_any() {
    let d = dir("eval");
    let mix = format!(
        "file:{}:0.5,file:{}:0.5",
        shipped("lidar/doorway.toml"),
        shipped("lidar/crossing_flows.toml")
    );
    let run = d.join("run");
    assert_ok(&train(
        &small_run_config(&d, "lidar.toml", "mlp", &mix, 1),
        &run,
        3,
        &[],
    ));
    for part in ["final", "periodic"] {
        let text = std::fs::read_to_string(run.join(part).join("checkpoint.toml")).unwrap();
        assert!(
            text.contains("\nlidar_range_m = 3.0\n"),
            "{part}: no range in {text}"
        );
        let ck = load(&run.join(part)).unwrap();
        assert_eq!(
            (ck.meta.obs_dim, ck.meta.lidar_range_m),
            (147, Some(3.0)),
            "{part}"
        );
    }
    let fin = run.join("final");
    let doorway_5 = with_range(&d, "doorway.toml", "5.0");
    let crossing_5 = with_range(&d, "crossing_flows.toml", "5.0");
    let needles = [
        "policy Lidar was trained with a 3 m lidar",
        "scenario doorway_lidar has a 5 m one",
        "[observation] lidar = { rays = 32, range = 3.0 }",
        "or retrain it on this lidar",
    ];

    // eval: the same range runs (another copy of the file with `range = 3.0` too), another is
    // one line and leaves no --out
    let ok = d.join("eval_ok");
    assert_ok(&eval(&fin, &shipped("lidar/doorway.toml"), &ok));
    assert!(ok.join("per_seed.csv").is_file());
    assert_ok(&eval(
        &fin,
        &with_range(&d, "doorway.toml", "3.00"),
        &d.join("eval_ok3"),
    ));
    let bad = d.join("eval_bad");
    assert_one_line(&eval(&fin, &doorway_5, &bad), &needles);
    assert!(!bad.exists(), "a refused eval wrote {}", bad.display());
    let bad_near = d.join("eval_bad_near");
    assert_one_line(
        &eval(&fin, &with_range(&d, "doorway.toml", "3.01"), &bad_near),
        &["3 m lidar", "has a 3.01 m one", "range = 3.0 }"],
    );
    assert!(!bad_near.exists());
    // eval --record-failures refuses before its recordings folder too
    let recs = d.join("eval_recs");
    let out = throng(&[
        "eval",
        "--policy",
        fin.to_str().unwrap(),
        "--scenario",
        &doorway_5,
        "--seeds",
        "1",
        "--episodes",
        "1",
        "--out",
        bad.to_str().unwrap(),
        "--record-failures",
        "--recordings",
        recs.to_str().unwrap(),
    ]);
    assert_one_line(&out, &needles);
    assert!(!bad.exists() && !recs.exists());

    // record
    let record = |scenario: &str, rrd: &Path| {
        throng(&[
            "record",
            "--policy",
            fin.to_str().unwrap(),
            "--scenario",
            scenario,
            "--out",
            rrd.to_str().unwrap(),
        ])
    };
    let rrd = d.join("rec_ok").join("ep.rrd");
    assert_ok(&record(&shipped("lidar/doorway.toml"), &rrd));
    assert!(rrd.is_file());
    let rrd_bad = d.join("rec_bad").join("ep.rrd");
    assert_one_line(&record(&doorway_5, &rrd_bad), &needles);
    assert!(!d.join("rec_bad").exists());

    // inspect
    let inspect =
        |scenario: &str, recordings: &Path| inspect_one_episode(&fin, scenario, recordings);
    assert_ok(&inspect(
        &shipped("lidar/crossing_flows.toml"),
        &d.join("insp_ok"),
    ));
    let insp_bad = d.join("insp_bad");
    assert_one_line(
        &inspect(&crossing_5, &insp_bad),
        &[
            "3 m lidar",
            "scenario crossing_flows_lidar has a 5 m one",
            "range = 3.0 }",
        ],
    );
    assert!(!insp_bad.exists());

    // a lidar checkpoint from before the range was recorded: the line removed, it runs anywhere
    let old = d.join("old");
    std::fs::create_dir_all(&old).unwrap();
    for f in ["model.bpk", "normalizer.toml"] {
        std::fs::copy(fin.join(f), old.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(fin.join("checkpoint.toml")).unwrap();
    let stripped = text.replace("lidar_range_m = 3.0\n", "");
    assert_ne!(stripped, text);
    std::fs::write(old.join("checkpoint.toml"), stripped).unwrap();
    assert_eq!(load(&old).unwrap().meta.lidar_range_m, None);
    let old_out = d.join("eval_old");
    assert_ok(&eval(&old, &doorway_5, &old_out));
    assert!(old_out.join("per_seed.csv").is_file());
    // the ray count is still checked for it
    assert_one_line(
        &eval(&old, &shipped("doorway.toml"), &d.join("eval_old_plain")),
        &["147", "115 (no lidar)"],
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_mix_of_two_ranges_and_a_resume_on_another_range_are_refused() {
    let d = dir("train");
    let doorway_5 = with_range(&d, "doorway.toml", "5.0");
    let mix = format!(
        "file:{}:0.5,file:{doorway_5}:0.5",
        shipped("lidar/doorway.toml")
    );
    assert_one_line(
        &train(
            &small_run_config(&d, "mix.toml", "mlp", &mix, 1),
            &d.join("mixed"),
            3,
            &[],
        ),
        &[
            "has a 5 m lidar",
            "has a 3 m lidar",
            "needs the same [observation] lidar",
        ],
    );
    assert!(!d.join("mixed").join("periodic").exists());

    let run = d.join("run");
    let three = format!("file:{}:1.0", shipped("lidar/doorway.toml"));
    assert_ok(&train(
        &small_run_config(&d, "three.toml", "mlp", &three, 1),
        &run,
        3,
        &[],
    ));
    let five = format!("file:{doorway_5}:1.0");
    assert_one_line(
        &train(
            &small_run_config(&d, "five.toml", "mlp", &five, 1),
            &run,
            3,
            &["--resume", "--timesteps", "256"],
        ),
        &[
            "periodic/ holds a network trained with a 3 m lidar",
            "has a 5 m one",
            "resume with the same config",
        ],
    );
    let ck = load(&run.join("periodic")).unwrap();
    assert_eq!(
        ck.meta.num_timesteps,
        Some(128),
        "the refused resume trained"
    );
    // the same range resumes
    assert_ok(&train(
        &small_run_config(&d, "three.toml", "mlp", &three, 1),
        &run,
        3,
        &["--resume", "--timesteps", "256"],
    ));
    let ck = load(&run.join("periodic")).unwrap();
    assert_eq!(
        (ck.meta.num_timesteps, ck.meta.lidar_range_m),
        (Some(256), Some(3.0))
    );
    let _ = std::fs::remove_dir_all(&d);
}

fn meta_115() -> CheckpointMeta {
    CheckpointMeta {
        format_version: FORMAT_VERSION,
        architecture: "sb3_mlp_115_64x64_tanh".into(),
        obs_layout: OBS_LAYOUT.into(),
        obs_dim: OBS_DIM,
        lidar_range_m: None,
        kinematics: None,
        action_dim: 5,
        agent_name: "plain".into(),
        seed: Some(1),
        num_timesteps: Some(2),
        source: "test".into(),
    }
}

#[test]
fn a_115_input_checkpoint_toml_is_unchanged_and_a_range_without_a_lidar_is_refused() {
    let d = dir("plain");
    let ck = Checkpoint {
        net: ActorCritic::new(&DeviceKind::Flex.device()).into(),
        normalizer: ObsNormalizer::default(),
        meta: meta_115(),
    };
    let at = d.join("plain");
    ck.save(&at).unwrap();
    // the keys and their order as before the range was recorded
    assert_eq!(
        std::fs::read_to_string(at.join("checkpoint.toml")).unwrap(),
        "format_version = 1\narchitecture = \"sb3_mlp_115_64x64_tanh\"\n\
         obs_layout = \"pss_social_115\"\nobs_dim = 115\naction_dim = 5\nagent_name = \"plain\"\n\
         seed = 1\nnum_timesteps = 2\nsource = \"test\"\n"
    );
    assert_eq!(load(&at).unwrap().meta, meta_115());
    let text = std::fs::read_to_string(at.join("checkpoint.toml")).unwrap();
    for (line, needle) in [
        ("lidar_range_m = 3.0\n", "reads no lidar"),
        ("lidar_range_m = -1.0\n", "reads no lidar"),
    ] {
        std::fs::write(
            at.join("checkpoint.toml"),
            text.replace("action_dim", &format!("{line}action_dim")),
        )
        .unwrap();
        let e = load(&at).unwrap_err();
        assert!(e.contains(needle) && e.contains("lidar_range_m"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_lidar_checkpoint_with_a_range_that_is_no_distance_is_refused() {
    let root =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/policies/pss_social_lidar/seed_42");
    let d = dir("bad-range");
    let text = std::fs::read_to_string(root.join("checkpoint.toml")).unwrap();
    for f in ["model.bpk", "normalizer.toml"] {
        std::fs::copy(root.join(f), d.join(f)).unwrap();
    }
    for bad in ["0.0", "-3.0", "nan", "inf"] {
        std::fs::write(
            d.join("checkpoint.toml"),
            text.replace("lidar_range_m = 3.0", &format!("lidar_range_m = {bad}")),
        )
        .unwrap();
        let e = load(&d).unwrap_err();
        assert!(e.contains("must be a finite distance > 0 m"), "{bad}: {e}");
    }
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn the_shipped_lidar_policies_record_the_range_of_their_training_files() {
    let policies = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/policies");
    // (folder, network, required): the LSTM one ships once trained
    for (agent, arch, required) in [
        ("pss_social_lidar", Architecture::Mlp, true),
        ("lstm_rl_lidar", Architecture::Lstm, false),
    ] {
        let root = policies.join(agent);
        if !required && !root.exists() {
            continue;
        }
        let mut seeds = Vec::new();
        for entry in std::fs::read_dir(&root).unwrap() {
            let path = entry.unwrap().path();
            if !path.is_dir() {
                continue;
            }
            let ck = load(&path).unwrap();
            assert_eq!(ck.net.architecture(), arch, "{path:?}");
            assert_eq!(
                (ck.meta.obs_dim, ck.meta.lidar_range_m),
                (147, Some(3.0)),
                "{path:?}"
            );
            let seed = ck.meta.seed.expect("a trained checkpoint records its seed");
            assert_eq!(
                path.file_name().unwrap().to_str(),
                Some(&*format!("seed_{seed}"))
            );
            seeds.push(seed);
            for name in LIDAR_SCENARIOS {
                let f =
                    load_scenario_file(Path::new(&shipped(&format!("lidar/{name}.toml")))).unwrap();
                let lidar = f.lidar.unwrap();
                assert_eq!(
                    (OBS_DIM + lidar.rays, Some(lidar.range)),
                    (ck.meta.obs_dim, ck.meta.lidar_range_m),
                    "{path:?} on {name}"
                );
            }
        }
        assert!(
            seeds.contains(&42),
            "{agent}: the default lidar policy seed_42 is shipped: {seeds:?}"
        );
    }
}
