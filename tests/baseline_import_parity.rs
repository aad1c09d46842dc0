//! The authors' SARL and DS-RNN checkpoints (docs/reference-mode.md §11.3, §11.4, §13), read in Rust, are the
//! networks they evaluated: the zip's classes pick the network, every tensor equals
//! `exported.json`, actions equal the independent forward pass of `baseline-actions.json` on
//! both devices, and the sweep reproduces their seed-42 rows of `results_random.csv`.

mod common;

use std::path::{Path, PathBuf};
use throng::agents::CheckpointSpec;
use throng::eval::{PolicySpec, SweepConfig, run_sweep};
use throng::rl::checkpoint::sb3::read::read_sb3_zip;
use throng::rl::networks::state_dict::StateDictError;
use throng::rl::{Architecture, Checkpoint, DeviceKind, Network, import_sb3};

/// (checkpoint folder, architecture, agent name in the CSVs).
const AGENTS: [(&str, Architecture, &str); 2] = [
    ("sarl_seed42", Architecture::Sarl, "SARL"),
    ("ds_rnn_seed42", Architecture::DsRnn, "DS_RNN"),
];

fn reference(test: &str) -> Option<PathBuf> {
    common::reference_dir(test)
}

fn import(dir: &Path, kind: DeviceKind) -> Checkpoint {
    import_sb3(
        &dir.join("best_model.zip"),
        &dir.join("best_vecnorm.pkl"),
        None,
        &kind.device(),
    )
    .unwrap()
}

/// The numbers of the first JSON array after byte `from`, parsed with Rust's exact
/// `str::parse::<f64>` (serde_json's default float parser can be one ulp off).
fn exact_array_at(text: &str, from: usize) -> Vec<f64> {
    let open = from + text[from..].find('[').unwrap() + 1;
    let close = open + text[open..].find(']').unwrap();
    text[open..close]
        .split(',')
        .map(|s| s.trim().parse::<f64>().unwrap())
        .collect()
}

/// `(shape, values)` of `state_dict[name]` in an `exported.json` text, parsed exactly.
fn exported_tensor(text: &str, name: &str) -> (Vec<usize>, Vec<f64>) {
    let sd = text.find("\"state_dict\"").unwrap();
    let at = sd + text[sd..].find(&format!("\"{name}\"")).unwrap();
    let shape_at = at + text[at..].find("\"shape\"").unwrap();
    let data_at = at + text[at..].find("\"data\"").unwrap();
    let shape = exact_array_at(text, shape_at)
        .into_iter()
        .map(|x| x as usize)
        .collect();
    (shape, exact_array_at(text, data_at))
}

#[test]
fn zip_classes_pick_the_network_and_every_tensor_equals_the_export() {
    let Some(root) = reference("zip_classes_pick_the_network_and_every_tensor_equals_the_export")
    else {
        return;
    };
    for (folder, arch, _) in AGENTS {
        let dir = root.join("checkpoints").join(folder);
        let text = std::fs::read_to_string(dir.join("exported.json")).unwrap();
        let ex: serde_json::Value = serde_json::from_str(&text).unwrap();
        let (sd, meta) = read_sb3_zip(&dir.join("best_model.zip")).unwrap();
        let detected = Architecture::from_sb3_classes(
            &meta.policy_class,
            meta.features_extractor_class.as_deref(),
        )
        .unwrap();
        assert_eq!(detected, arch, "{folder}: {meta:?}");
        let want = ex["state_dict"].as_object().unwrap();
        assert_eq!(sd.len(), want.len(), "{folder}");
        for name in want.keys() {
            let (shape, values) = exported_tensor(&text, name);
            let got = &sd[name];
            assert_eq!(got.shape, shape, "{folder} {name}");
            assert_eq!(got.values.len(), values.len(), "{folder} {name}");
            for (g, w) in got.values.iter().zip(&values) {
                // f32 values printed with 17 digits: the f64 is exact, so is its cast.
                assert_eq!(f64::from(*g), *w, "{folder} {name}");
            }
        }
        // The module keeps one copy of the extractor and writes all three back.
        let net = Network::from_sb3_state_dict(arch, &sd, &DeviceKind::Flex.device()).unwrap();
        assert_eq!(net.architecture(), arch);
        assert!(net.to_sb3_state_dict() == sd, "{folder}: export differs");
    }
}

#[test]
fn attention_networks_reproduce_the_independent_forward_pass_on_both_devices() {
    let Some(root) =
        reference("attention_networks_reproduce_the_independent_forward_pass_on_both_devices")
    else {
        return;
    };
    let golden: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("golden/baseline-actions.json")).unwrap(),
    )
    .unwrap();
    let raw: Vec<[f32; 115]> = golden["raw_obs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| {
            let o = o.as_array().unwrap();
            assert_eq!(o.len(), 115);
            std::array::from_fn(|k| o[k].as_f64().unwrap() as f32)
        })
        .collect();
    assert_eq!(raw.len(), 39);
    for (folder, _, _) in AGENTS {
        let want: Vec<Vec<f64>> = golden["agents"][folder]
            .as_array()
            .unwrap()
            .iter()
            .map(|a| {
                a.as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap())
                    .collect()
            })
            .collect();
        for kind in [DeviceKind::Flex, DeviceKind::Ndarray] {
            let device = kind.device();
            let ckpt = import(&root.join("checkpoints").join(folder), kind);
            // One batch of 39 and one observation at a time (as the sweep calls it).
            let batch = ckpt.act_batch(&raw, &device);
            let mut worst = 0.0f64;
            for (i, (row, w)) in batch.iter().zip(&want).enumerate() {
                let single = ckpt.act_batch(std::slice::from_ref(&raw[i]), &device)[0];
                for k in 0..5 {
                    worst = worst
                        .max((f64::from(row[k]) - w[k]).abs())
                        .max((f64::from(single[k]) - w[k]).abs());
                }
            }
            eprintln!("{folder} on {kind:?}: worst |Δ action| {worst:e} over 39 observations");
            assert!(
                worst <= 1e-5,
                "{folder} on {kind:?}: actions differ by {worst}"
            );
        }
    }
}

#[test]
fn attention_checkpoints_round_trip_through_the_throng_format_on_both_devices() {
    let Some(root) =
        reference("attention_checkpoints_round_trip_through_the_throng_format_on_both_devices")
    else {
        return;
    };
    let obs: Vec<[f32; 115]> = (0..5)
        .map(|i| std::array::from_fn(|k| ((i * 115 + k) % 19) as f32 / 6.0 - 1.5))
        .collect();
    for (folder, arch, agent) in AGENTS {
        let flex = DeviceKind::Flex.device();
        let ckpt = import(&root.join("checkpoints").join(folder), DeviceKind::Flex);
        assert_eq!(ckpt.meta.architecture, arch.name());
        assert_eq!(ckpt.meta.agent_name, agent);
        let out = std::env::temp_dir().join(format!("throng-{folder}-{}", std::process::id()));
        ckpt.save(&out).unwrap();
        let want = ckpt.act_batch(&obs, &flex);
        for kind in [DeviceKind::Flex, DeviceKind::Ndarray] {
            let device = kind.device();
            let back = Checkpoint::load(&out, &device).unwrap();
            assert_eq!(back.meta, ckpt.meta);
            assert_eq!(back.net.architecture(), arch);
            assert!(
                back.net.to_sb3_state_dict() == ckpt.net.to_sb3_state_dict(),
                "{folder}: tensors changed through model.bpk"
            );
            let got = back.act_batch(&obs, &device);
            for (g, w) in got.iter().zip(&want) {
                for k in 0..5 {
                    assert!((g[k] - w[k]).abs() <= 1e-6, "{kind:?}: {g:?} vs {w:?}");
                }
            }
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}

#[test]
fn unshared_extractor_aliases_and_foreign_dicts_are_rejected_by_name() {
    let Some(root) = reference("unshared_extractor_aliases_and_foreign_dicts_are_rejected_by_name")
    else {
        return;
    };
    let device = DeviceKind::Flex.device();
    let (mut sd, _) = read_sb3_zip(&root.join("checkpoints/sarl_seed42/best_model.zip")).unwrap();
    sd.get_mut("vf_features_extractor.W_a.weight")
        .unwrap()
        .values[3] += 1.0;
    let err = Network::from_sb3_state_dict(Architecture::Sarl, &sd, &device).unwrap_err();
    assert_eq!(
        err,
        StateDictError::AliasMismatch {
            name: "vf_features_extractor.W_a.weight".into(),
            canonical: "features_extractor.W_a.weight".into(),
        }
    );
    // A DS-RNN dict is not a SARL one: the first missing SARL tensor is named.
    let (sd, _) = read_sb3_zip(&root.join("checkpoints/ds_rnn_seed42/best_model.zip")).unwrap();
    let err = Network::from_sb3_state_dict(Architecture::Sarl, &sd, &device)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("'features_extractor.hard_mask' is missing"),
        "{err}"
    );
}

#[test]
fn unknown_policy_and_extractor_classes_are_one_line_naming_them() {
    let ac = throng::rl::networks::SB3_ACTOR_CRITIC;
    assert_eq!(
        Architecture::from_sb3_classes(ac, None),
        Ok(Architecture::Mlp)
    );
    assert_eq!(
        Architecture::from_sb3_classes(ac, Some("__main__.SARLFeatureExtractor")),
        Ok(Architecture::Sarl)
    );
    assert_eq!(
        Architecture::from_sb3_classes(ac, Some("ds_rnn.DSRNNFeaturesExtractor")),
        Ok(Architecture::DsRnn)
    );
    let err = Architecture::from_sb3_classes(ac, Some("my.GraphExtractor")).unwrap_err();
    assert!(
        err.contains("'my.GraphExtractor'") && !err.contains('\n'),
        "{err}"
    );
    let err =
        Architecture::from_sb3_classes("sb3_contrib.RecurrentActorCriticPolicy", None).unwrap_err();
    assert!(
        err.contains("'sb3_contrib.RecurrentActorCriticPolicy'") && !err.contains('\n'),
        "{err}"
    );
}

/// Runs the seed-42 sweep (random scenario, N = 11…23, 100 episodes, reference RNG) of one
/// imported checkpoint on `device` and returns how many rows match the authors' exactly.
fn exact_rows(root: &Path, folder: &str, agent: &str, device: DeviceKind) -> (usize, usize) {
    let ckpt = import(&root.join("checkpoints").join(folder), device);
    let specs: Vec<Box<dyn PolicySpec>> = vec![Box::new(CheckpointSpec::new(ckpt, None, device))];
    let cfg = SweepConfig {
        densities: vec![11, 13, 15, 17, 19, 21, 23],
        seeds: vec![42],
        ..SweepConfig::default()
    };
    let cells = run_sweep(&specs, &cfg, &|| {}).unwrap();
    let mut rdr = csv::Reader::from_path(common::data_path("results_random.csv")).unwrap();
    let rows: Vec<csv::StringRecord> = rdr
        .records()
        .map(Result::unwrap)
        .filter(|r| &r[0] == agent && &r[3] == "42")
        .collect();
    assert_eq!(rows.len(), 7, "{agent}: the CSV's seed-42 rows");
    let mut exact = 0;
    for c in &cells {
        let r = rows
            .iter()
            .find(|r| r[1].parse::<usize>().unwrap() == c.density)
            .unwrap();
        let f = |i: usize| r[i].parse::<f64>().unwrap();
        let m = &c.metrics;
        let d = [
            m.success_rate - f(4),
            m.safe_success_rate - f(5),
            m.collision_per_episode - f(6),
            m.avg_episode_length - f(7),
        ];
        if d == [0.0; 4] {
            exact += 1;
        } else {
            eprintln!(
                "{agent} on {device:?} N={}: Δ success {:+.4}, safe {:+.4}, collisions {:+.4}, length {:+.4}",
                c.density, d[0], d[1], d[2], d[3]
            );
        }
        // The rows that do not match exactly differ by one episode or a few contact steps
        // (f32 rounding against torch, amplified over long crowded episodes).
        let tol = [0.01 + 1e-9, 0.01 + 1e-9, 0.05 + 1e-9, 0.5];
        for (k, name) in ["success", "safe success", "collisions", "length"]
            .iter()
            .enumerate()
        {
            assert!(
                d[k].abs() <= tol[k],
                "{agent} N={}: {name} off by {}",
                c.density,
                d[k]
            );
        }
    }
    eprintln!(
        "{agent} on {device:?} seed 42: {exact}/{} rows match exactly",
        cells.len()
    );
    (exact, cells.len())
}

/// The rows that match exactly depend on the device's f32 rounding (the trajectories of long
/// crowded episodes amplify it), so each device has its measured floor.
fn assert_exact_rows(root: &Path, folder: &str, agent: &str, floors: [(DeviceKind, usize); 2]) {
    for (device, floor) in floors {
        let (exact, total) = exact_rows(root, folder, agent, device);
        assert_eq!(total, 7);
        assert!(
            exact >= floor,
            "{agent} on {device:?}: only {exact}/7 rows match exactly (measured {floor})"
        );
    }
}

#[test]
fn eval_reproduces_the_authors_sarl_seed_42_rows() {
    let Some(root) = reference("eval_reproduces_the_authors_sarl_seed_42_rows") else {
        return;
    };
    // Measured: Flex 5/7 (N = 17, 21 off by 1 and 3 contact steps), NdArray 4/7 (also N = 19).
    let floors = [(DeviceKind::Flex, 5), (DeviceKind::Ndarray, 4)];
    assert_exact_rows(&root, "sarl_seed42", "SARL", floors);
}

#[test]
fn eval_reproduces_the_authors_ds_rnn_seed_42_rows() {
    let Some(root) = reference("eval_reproduces_the_authors_ds_rnn_seed_42_rows") else {
        return;
    };
    // Measured: 5/7 on both (N = 21 one episode 1–2 steps longer, N = 23 one success fewer).
    let floors = [(DeviceKind::Flex, 5), (DeviceKind::Ndarray, 5)];
    assert_exact_rows(&root, "ds_rnn_seed42", "DS_RNN", floors);
}

#[test]
fn a_zip_with_an_unknown_extractor_class_is_one_error_line_naming_it() {
    use std::io::Write;
    let Some(root) = reference("a_zip_with_an_unknown_extractor_class_is_one_error_line_naming_it")
    else {
        return;
    };
    let dir = root.join("checkpoints/sarl_seed42");
    let out = std::env::temp_dir().join(format!(
        "throng-unknown-extractor-{}.zip",
        std::process::id()
    ));
    {
        let file = std::fs::File::open(dir.join("best_model.zip")).unwrap();
        let mut src = zip::ZipArchive::new(file).unwrap();
        let mut dst = zip::ZipWriter::new(std::fs::File::create(&out).unwrap());
        for i in 0..src.len() {
            let f = src.by_index(i).unwrap();
            if f.name().unwrap() == "data" {
                let mut data: serde_json::Value = serde_json::from_reader(f).unwrap();
                data["policy_kwargs"]["features_extractor_class"] =
                    "<class 'my.GraphExtractor'>".into();
                dst.start_file("data", zip::write::SimpleFileOptions::default())
                    .unwrap();
                dst.write_all(&serde_json::to_vec(&data).unwrap()).unwrap();
            } else {
                dst.raw_copy_file(f).unwrap();
            }
        }
        dst.finish().unwrap();
    }
    let err = import_sb3(
        &out,
        &dir.join("best_vecnorm.pkl"),
        None,
        &DeviceKind::Flex.device(),
    )
    .unwrap_err()
    .to_string();
    let _ = std::fs::remove_file(&out);
    assert!(
        err.contains("features extractor class 'my.GraphExtractor' is not supported")
            && !err.contains('\n'),
        "{err}"
    );
}

#[test]
fn checkpoint_folders_load_by_their_architecture_name() {
    use throng::obs::ObsNormalizer;
    use throng::rl::CheckpointMeta;
    let device = DeviceKind::Flex.device();
    let base = std::env::temp_dir().join(format!("throng-arch-{}", std::process::id()));
    let obs: Vec<[f32; 115]> = vec![std::array::from_fn(|k| (k % 5) as f32 * 0.3 - 0.6)];
    for arch in Architecture::ALL {
        let ckpt = Checkpoint {
            net: Network::new(arch, &device),
            normalizer: ObsNormalizer::default(),
            meta: CheckpointMeta {
                format_version: throng::rl::checkpoint::FORMAT_VERSION,
                architecture: arch.name().into(),
                obs_layout: throng::rl::checkpoint::OBS_LAYOUT.into(),
                obs_dim: 115,
                lidar_range_m: None,
                kinematics: None,
                action_dim: 5,
                agent_name: format!("{arch}"),
                seed: None,
                num_timesteps: None,
                source: "test".into(),
            },
        };
        let dir = base.join(arch.name());
        ckpt.save(&dir).unwrap();
        let back = Checkpoint::load(&dir, &device).unwrap();
        assert_eq!(back.net.architecture(), arch);
        assert_eq!(back.act_batch(&obs, &device), ckpt.act_batch(&obs, &device));
    }
    // Another network's tensors under this name do not load.
    let sarl = base.join(Architecture::Sarl.name());
    let toml_path = sarl.join("checkpoint.toml");
    let text = std::fs::read_to_string(&toml_path).unwrap();
    std::fs::write(
        &toml_path,
        text.replace(Architecture::Sarl.name(), Architecture::DsRnn.name()),
    )
    .unwrap();
    let err = Checkpoint::load(&sarl, &device).unwrap_err().to_string();
    assert!(!err.contains('\n'), "{err}");
    // Also where no shape disagrees: burn refuses a file with only some of SARL's tensors.
    #[derive(burn::module::Module, Debug)]
    struct OnlyPolicyHead {
        pi1: burn::nn::Linear,
    }
    let partial = OnlyPolicyHead {
        pi1: burn::nn::LinearConfig::new(64, 64).init(&device),
    };
    let mut store = burn::store::BurnpackStore::from_file(sarl.join("model.bpk")).overwrite(true);
    burn::store::ModuleSnapshot::save_into(&partial, &mut store).unwrap();
    std::fs::write(&toml_path, &text).unwrap();
    let err = Checkpoint::load(&sarl, &device).unwrap_err().to_string();
    assert!(
        // the message is cut to one bounded line, so it names the first missing tensors
        err.contains("Missing tensors") && err.contains("action.bias") && !err.contains('\n'),
        "{err}"
    );
    // An unknown name is one line listing the known ones.
    std::fs::write(
        &toml_path,
        text.replace(Architecture::Sarl.name(), "transformer_9000"),
    )
    .unwrap();
    let err = Checkpoint::load(&sarl, &device).unwrap_err().to_string();
    assert!(
        err.contains("transformer_9000")
            && err.contains(Architecture::DsRnn.name())
            && !err.contains('\n'),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&base);
}
