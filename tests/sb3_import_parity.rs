//! The authors' SB3 checkpoint, read in Rust, is the network they evaluated (docs/reference-mode.md §9, §10.1,
//! §13): tensors equal `exported.json`, actions equal the golden trace's, and the sweep
//! reproduces their seed-42 PSS_Social rows.

mod common;

use std::path::PathBuf;
use throng::agents::CheckpointSpec;
use throng::eval::{PolicySpec, SweepConfig, run_sweep};
use throng::rl::checkpoint::sb3::read::{read_sb3_zip, read_vecnormalize};
use throng::rl::{ActorCritic, Checkpoint, DeviceKind, import_sb3};

fn checkpoint_dir(test: &str) -> Option<PathBuf> {
    common::reference_dir(test).map(|d| d.join("checkpoints/pss_social_seed42"))
}

fn exported(dir: &std::path::Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("exported.json")).unwrap()).unwrap()
}

fn flat(v: &serde_json::Value) -> Vec<f64> {
    match v {
        serde_json::Value::Array(a) => a.iter().flat_map(flat).collect(),
        x => vec![x.as_f64().unwrap()],
    }
}

/// The numbers of the first JSON array after `key`, parsed with `str::parse::<f64>`.
fn exact_array(text: &str, key: &str) -> Vec<f64> {
    let start = text.find(key).unwrap() + key.len();
    let open = start + text[start..].find('[').unwrap() + 1;
    let close = open + text[open..].find(']').unwrap();
    text[open..close]
        .split(',')
        .map(|s| s.trim().parse::<f64>().unwrap())
        .collect()
}

#[test]
fn importer_reads_exactly_the_exported_tensors_and_statistics() {
    let Some(dir) = checkpoint_dir("importer_reads_exactly_the_exported_tensors_and_statistics")
    else {
        return;
    };
    let ex = exported(&dir);
    let (sd, meta) = read_sb3_zip(&dir.join("best_model.zip")).unwrap();
    assert_eq!(
        meta.policy_class,
        "stable_baselines3.common.policies.ActorCriticPolicy"
    );
    assert_eq!(meta.seed, Some(42));
    let want = ex["state_dict"].as_object().unwrap();
    assert_eq!(sd.len(), want.len());
    for (name, t) in want {
        let got = &sd[name];
        let values = flat(t.get("data").unwrap_or(t));
        assert_eq!(got.values.len(), values.len(), "{name}");
        for (g, w) in got.values.iter().zip(&values) {
            assert_eq!(*g, *w as f32, "{name}");
        }
    }
    let vn = read_vecnormalize(&dir.join("best_vecnorm.pkl")).unwrap();
    let ev = &ex["vecnormalize"];
    // NOTE: serde_json's default float parser is not correctly rounded (off by one ulp at
    // times), so the f64 statistics are parsed from the JSON text with Rust's exact parser.
    let text = std::fs::read_to_string(dir.join("exported.json")).unwrap();
    assert_eq!(vn.mean, exact_array(&text, "\"mean\""));
    assert_eq!(vn.var, exact_array(&text, "\"var\""));
    assert_eq!(vn.count, ev["count"].as_f64().unwrap());
    assert_eq!(
        (vn.epsilon, vn.clip),
        (
            ev["epsilon"].as_f64().unwrap(),
            ev["clip_obs"].as_f64().unwrap()
        )
    );
}

#[test]
fn network_reproduces_the_traced_actions_and_normalisation() {
    let Some(dir) = checkpoint_dir("network_reproduces_the_traced_actions_and_normalisation")
    else {
        return;
    };
    let device = DeviceKind::Flex.device();
    let ckpt = import_sb3(
        &dir.join("best_model.zip"),
        &dir.join("best_vecnorm.pkl"),
        None,
        &device,
    )
    .unwrap();
    assert_eq!(ckpt.meta.agent_name, "PSS_Social");
    let g = common::golden();
    let (mut worst_a, mut worst_n) = (0.0f32, 0.0f32);
    for ep in g["eval_trace"]["episodes"].as_array().unwrap() {
        let mut raw: Vec<f32> = ep["init_obs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap() as f32)
            .collect();
        for s in ep["steps"].as_array().unwrap() {
            let norm_want: Vec<f32> = s["norm_obs"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap() as f32)
                .collect();
            for (a, b) in ckpt.normalizer.normalize(&raw).iter().zip(&norm_want) {
                worst_n = worst_n.max((a - b).abs());
            }
            let act = ckpt.net.deterministic_actions(&norm_want, &device)[0];
            for (k, w) in s["action"].as_array().unwrap().iter().enumerate() {
                worst_a = worst_a.max((act[k] - w.as_f64().unwrap() as f32).abs());
            }
            if let Some(o) = s["obs"].as_array() {
                raw = o.iter().map(|x| x.as_f64().unwrap() as f32).collect();
            }
        }
    }
    eprintln!("worst |Δ| action {worst_a:e}, normalised obs {worst_n:e}");
    assert!(worst_a <= 1e-5, "actions differ by {worst_a}");
    assert!(
        worst_n <= 1e-5,
        "normalised observations differ by {worst_n}"
    );
}

#[test]
fn throng_checkpoint_round_trips_on_both_devices() {
    let Some(dir) = checkpoint_dir("throng_checkpoint_round_trips_on_both_devices") else {
        return;
    };
    let flex = DeviceKind::Flex.device();
    let ckpt = import_sb3(
        &dir.join("best_model.zip"),
        &dir.join("best_vecnorm.pkl"),
        None,
        &flex,
    )
    .unwrap();
    let out = std::env::temp_dir().join(format!("throng-ckpt-{}", std::process::id()));
    ckpt.save(&out).unwrap();
    let obs: Vec<[f32; 115]> = (0..4)
        .map(|i| std::array::from_fn(|k| ((i * 115 + k) % 17) as f32 / 8.0 - 1.0))
        .collect();
    let want = ckpt.act_batch(&obs, &flex);
    for kind in [DeviceKind::Flex, DeviceKind::Ndarray] {
        let device = kind.device();
        let back = Checkpoint::load(&out, &device).unwrap();
        assert_eq!(back.meta, ckpt.meta);
        assert_eq!(back.normalizer, ckpt.normalizer);
        let got = back.act_batch(&obs, &device);
        for (g, w) in got.iter().zip(&want) {
            for k in 0..5 {
                assert!((g[k] - w[k]).abs() <= 1e-6, "{kind:?}: {g:?} vs {w:?}");
            }
        }
    }
}

#[test]
fn unsupported_architectures_are_rejected_naming_the_tensor() {
    let device = DeviceKind::Flex.device();
    let mut sd = throng::rl::networks::state_dict::StateDict::new();
    sd.insert(
        "mlp_extractor.policy_net.0.weight".into(),
        throng::rl::networks::state_dict::NamedTensor {
            shape: vec![64, 64],
            values: vec![0.0; 64 * 64],
        },
    );
    let err = ActorCritic::from_sb3_state_dict(&sd, &device)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("'mlp_extractor.policy_net.0.weight' has shape [64, 64], expected [64, 115]"),
        "{err}"
    );
    let err = ActorCritic::from_sb3_state_dict(&Default::default(), &device)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("'mlp_extractor.policy_net.0.weight' is missing"),
        "{err}"
    );
}

#[test]
fn eval_reproduces_the_authors_seed_42_rows() {
    let Some(dir) = checkpoint_dir("eval_reproduces_the_authors_seed_42_rows") else {
        return;
    };
    let device = DeviceKind::Flex;
    let ckpt = import_sb3(
        &dir.join("best_model.zip"),
        &dir.join("best_vecnorm.pkl"),
        None,
        &device.device(),
    )
    .unwrap();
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
        .filter(|r| &r[0] == "PSS_Social" && &r[3] == "42")
        .collect();
    let mut exact = 0;
    for c in &cells {
        let r = rows
            .iter()
            .find(|r| r[1].parse::<usize>().unwrap() == c.density)
            .unwrap();
        let f = |i: usize| r[i].parse::<f64>().unwrap();
        let m = &c.metrics;
        assert!(
            (m.success_rate - f(4)).abs() <= 0.01 + 1e-9,
            "N={}: success {} vs {}",
            c.density,
            m.success_rate,
            f(4)
        );
        assert!(
            (m.safe_success_rate - f(5)).abs() <= 0.01 + 1e-9,
            "N={}: safe {} vs {}",
            c.density,
            m.safe_success_rate,
            f(5)
        );
        assert!(
            (m.collision_per_episode - f(6)).abs() <= 0.01 + 1e-9,
            "N={}: coll {} vs {}",
            c.density,
            m.collision_per_episode,
            f(6)
        );
        let same = m.success_rate == f(4)
            && m.safe_success_rate == f(5)
            && m.collision_per_episode == f(6)
            && m.avg_episode_length == f(7)
            && m.freezing_rate == f(10)
            && (m.avg_jerk - f(8)).abs() < 1e-4
            && (m.avg_min_dist - f(9)).abs() < 1e-4;
        assert!(
            (m.avg_episode_length - f(7)).abs() <= 1.0,
            "N={}: mean length {} vs {}",
            c.density,
            m.avg_episode_length,
            f(7)
        );
        exact += usize::from(same);
    }
    eprintln!(
        "PSS_Social seed 42: {exact}/{} rows match exactly",
        cells.len()
    );
    // README: 6 of 7 rows exactly; N = 23 has one episode 5 steps longer.
    assert_eq!(cells.len(), 7);
    assert_eq!(exact, 6, "rows that match the authors' exactly");
}
