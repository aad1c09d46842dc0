//! The realism harness (`src/eval/realism`, docs/realism.md): the constant-velocity floor
//! against a hand computation and against Schöller et al. (2020)'s published numbers, a lone
//! SFM pedestrian against the closed form of throng's step, leave-one-scene-out, the fit's
//! determinism, and every bad input refused with one line.

use glam::DVec2;
use std::path::{Path, PathBuf};
use std::process::Command;
use throng::eval::calibration::ablation::{METRICS, ablate};
use throng::eval::calibration::fit::{
    FitSpec, Objective, decode, dimensions, fit, leave_one_out, objective, on_bounds,
    scene_objective,
};
use throng::eval::calibration::fit::{start_params, with_value};
use throng::eval::realism::prediction::{
    PredictionScore, WindowScore, predict_window, scene_windows, score_windows, shares_within,
};
use throng::eval::realism::report::{CrowdComparison, compare_crowd};
use throng::eval::realism::scenes::parse_scene_list;
use throng::eval::realism::walker::sfm_free_speed;
use throng::eval::realism::windows::PresenceIndex;
use throng::eval::realism::{DataDirs, Predictor, Scene, check_scene, load_scene, score_scene};
use throng::sim::crowd_params::{CrowdParams, SfmCrowd};
use throng::sim::pedestrian_model::PedestrianModel;
use throng::sim::recorded_crowds::Recording;
use throng::sim::resources::WorldParams;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn dirs() -> DataDirs {
    DataDirs::from_env(&root())
}

/// A recording of `tracks` (id → points, one a row from frame 0), 0.4 s a row.
fn recording(tracks: &[(i64, Vec<(f64, f64)>)]) -> Recording {
    let rows = tracks.iter().map(|t| t.1.len()).max().unwrap_or(0);
    let mut text = String::new();
    for r in 0..rows {
        for (id, pts) in tracks {
            if let Some((x, y)) = pts.get(r) {
                text.push_str(&format!("{}\t{id}\t{x}\t{y}\n", 10 * r));
            }
        }
    }
    Recording::from_text(&text, Path::new("synthetic.txt"), 0.4).unwrap()
}

#[test]
fn constant_velocity_errors_equal_the_hand_computation() {
    // Observed rows wander; the last two are 0.5 m apart along x. The future turns: row j
    // after the last observed one is at (3.5 + 0.5 j, 0.1 j). CV predicts (3.5 + 0.5 j, 0),
    // so the error at row j is 0.1 j: ADE = 0.1 · (1 + … + 12)/12 = 0.65 m, FDE = 1.2 m.
    let mut pts = vec![
        (0.0, 0.3),
        (0.4, -0.2),
        (1.1, 0.5),
        (1.4, 0.0),
        (2.2, 0.1),
        (2.6, -0.1),
    ];
    pts.push((3.0, 0.0));
    pts.push((3.5, 0.0));
    pts.extend((1..=12).map(|j| (3.5 + 0.5 * j as f64, 0.1 * j as f64)));
    let rec = recording(&[(1, pts)]);
    let recs = [rec];
    let windows = scene_windows(&recs, 1);
    assert_eq!(windows.len(), 1);
    let s = score_windows(&recs, &windows, &Predictor::ConstantVelocity, 0.2);
    assert!((s.ade - 0.65).abs() < 1e-12, "{s:?}");
    assert!((s.fde - 1.2).abs() < 1e-12, "{s:?}");
    assert_eq!(s.collision_share, 0.0);
}

#[test]
fn a_lone_sfm_pedestrian_walks_as_the_closed_form_says() {
    // Observed at 0.3 m/s along x (0.15 scene units/s at scale 0.5). The paper's SFM (v0 0.5,
    // τ 0.5) with throng's step (damping 0.25, sensitivity 5, dt 0.1) and no force clip active:
    //   v_{k+1} = 0.75 v_k + 0.5 (0.5 − v_k)/0.5 = −0.25 v_k + 0.5,  v* = 0.4,
    //   v_k = v* + (v_0 − v*)(−0.25)^k,   x_k = Σ_{i<k} v_i · 0.1   (scene units).
    let world = WorldParams::default();
    assert!((sfm_free_speed(0.5, 0.5, &world) - 0.4).abs() < 1e-12);
    let pts: Vec<(f64, f64)> = (0..20).map(|r| (0.12 * r as f64, 1.0)).collect();
    let rec = recording(&[(7, pts)]);
    let recs = [rec];
    let w = scene_windows(&recs, 1)[0];
    let index = PresenceIndex::new(&recs[0]);
    let predictor = Predictor::Model {
        params: CrowdParams::Sfm(SfmCrowd::paper()),
        scale: 0.5,
    };
    let got = predict_window(&recs[0], &index, w, &predictor);
    let last = DVec2::new(0.12 * 7.0, 1.0);
    let (v_star, v0) = (0.4f64, 0.15f64);
    for (j, p) in got.iter().enumerate() {
        let steps = 4 * (j + 1);
        let x: f64 = (0..steps)
            .map(|k| (v_star + (v0 - v_star) * (-0.25f64).powi(k as i32)) * 0.1)
            .sum();
        let want = last + DVec2::new(x / 0.5, 0.0);
        assert!(p.distance(want) < 1e-5, "row {j}: {p} vs {want}");
    }
    // it settles at 0.8 m/s, not the 1.0 m/s its v0 names
    let speed = (got[11].x - got[10].x) / 0.4;
    assert!((speed - 0.8).abs() < 1e-4, "{speed}");
}

/// Published CVM errors (Schöller et al. 2020, RA-L 5(2), Table I, OUR): the one value per
/// test set that their benchmark entries list, to the centimetre.
const PUBLISHED: [(&str, &str, f64); 5] = [
    ("eth", "fde", 2.28),
    ("hotel", "ade", 0.32),
    ("univ", "ade", 0.52),
    ("zara1", "ade", 0.43),
    ("zara2", "ade", 0.32),
];

#[test]
fn constant_velocity_reproduces_the_published_numbers_to_the_centimetre() {
    let dirs = dirs();
    for (scene, metric, want) in PUBLISHED {
        if dirs.biwi.is_none() && matches!(scene, "eth" | "hotel") {
            eprintln!(
                "SKIPPED {scene}: THRONG_BIWI_DIR is not set (biwi_eth.txt and biwi_hotel.txt are not redistributed; see assets/recorded_crowds/README.md)"
            );
            continue;
        }
        let s = load_scene(scene, &dirs).unwrap_or_else(|e| panic!("{e}"));
        let r = score_scene(&s, "cv", &Predictor::ConstantVelocity, 0.2, false).prediction;
        let got = if metric == "ade" { r.ade } else { r.fde };
        eprintln!(
            "{scene}: CV ADE {:.4} FDE {:.4} over {} windows",
            r.ade, r.fde, r.windows
        );
        assert_eq!(
            (got * 100.0).round() / 100.0,
            want,
            "{scene} {metric}: {got:.4} vs published {want}"
        );
    }
}

/// Three small synthetic scenes of crossing walkers, each with windows.
fn small_scenes() -> Vec<Scene> {
    (0..3)
        .map(|k| {
            let tracks: Vec<(i64, Vec<(f64, f64)>)> = (0..3)
                .map(|i| {
                    let dir = if i % 2 == 0 { 1.0 } else { -1.0 };
                    let y0 = 0.8 * i as f64 + 0.2 * k as f64;
                    let pts = (0..24)
                        .map(|r| (dir * (-5.0 + 0.45 * r as f64), y0 + 0.02 * r as f64))
                        .collect();
                    (i as i64 + 1, pts)
                })
                .collect();
            Scene {
                name: format!("s{k}"),
                recordings: vec![recording(&tracks)],
            }
        })
        .collect()
}

fn quick_spec(seed: u64) -> FitSpec {
    FitSpec {
        generations: 3,
        population: 4,
        stride: 1,
        ..FitSpec::standard(PedestrianModel::Sfm, seed, 0.5)
    }
}

#[test]
fn leave_one_out_never_fits_on_the_scene_it_scores() {
    let scenes = small_scenes();
    let fits = leave_one_out(&scenes, |training| fit(training, &quick_spec(3)).unwrap());
    assert_eq!(fits.len(), 3);
    for (held_out, f) in &fits {
        assert_eq!(f.fitted_on.len(), 2, "{held_out}: {:?}", f.fitted_on);
        assert!(
            !f.fitted_on.contains(held_out),
            "{held_out} in {:?}",
            f.fitted_on
        );
    }
    let held: Vec<&str> = fits.iter().map(|(h, _)| h.as_str()).collect();
    assert_eq!(held, ["s0", "s1", "s2"]);
}

#[test]
fn the_same_seed_gives_the_same_fit() {
    // a training recording: no fit, not even a test's, sees a test scene
    let uni = load_scene("uni_examples", &dirs()).unwrap();
    let spec = |seed| FitSpec {
        stride: 20,
        ..quick_spec(seed)
    };
    let a = fit(&[&uni], &spec(11)).unwrap();
    let b = fit(&[&uni], &spec(11)).unwrap();
    let c = fit(&[&uni], &spec(12)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.params, c.params);
    assert_eq!(a.evaluations, 12);
}

#[test]
fn the_protocol_refuses_scenes_it_cannot_score_and_optimiser_nans() {
    // windows shorter than 8 + 12 rows
    let short = Scene {
        name: "short".into(),
        recordings: vec![recording(&[(
            1,
            (0..19).map(|r| (r as f64, 0.0)).collect(),
        )])],
    };
    let e = check_scene(&short).unwrap_err().to_string();
    assert!(
        e.contains("short") && e.contains("20 consecutive rows"),
        "{e}"
    );
    assert!(
        fit(&[&short], &quick_spec(1))
            .unwrap_err()
            .to_string()
            .contains("no window")
    );
    let empty = Scene {
        name: "empty".into(),
        recordings: vec![],
    };
    assert!(
        check_scene(&empty)
            .unwrap_err()
            .to_string()
            .contains("no pedestrians")
    );
    assert!(fit(&[], &quick_spec(1)).is_err());
    // a NaN or runaway candidate is refused by the parameter check and costs the penalty
    let nan = decode(PedestrianModel::Sfm, &[f64::NAN; 5]);
    assert!(nan.check().unwrap_err().contains("not a number"));
    let scenes = small_scenes();
    let with = vec![(&scenes[0], scene_windows(&scenes[0].recordings, 1))];
    assert_eq!(objective(&with, &nan, &quick_spec(1)), 1e6);
    let fine = decode(PedestrianModel::Sfm, &[0.0; 5]);
    assert!(objective(&with, &fine, &quick_spec(1)) < 1e6);
}

fn throng(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_throng"))
        .args(args)
        .current_dir(root())
        .env_remove("THRONG_BIWI_DIR")
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bad_flags_and_files_are_one_error_line() {
    let dir = std::env::temp_dir().join(format!("throng-realism-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let unknown = dir.join("unknown_key.toml");
    std::fs::write(
        &unknown,
        CrowdParams::Sfm(SfmCrowd::paper())
            .to_toml("x")
            .replace("force_clip", "force_clipp"),
    )
    .unwrap();
    let out = dir.join("out");
    let out = out.to_str().unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (
            vec![
                "realism",
                "--model",
                "sfm",
                "--params",
                unknown.to_str().unwrap(),
                "--scenes",
                "zara1",
                "--out",
                out,
            ],
            "force_clipp",
        ),
        (
            vec![
                "realism", "--model", "xyz", "--scenes", "zara1", "--out", out,
            ],
            "unknown pedestrian model",
        ),
        (
            vec![
                "realism", "--model", "cv", "--scenes", "zara9", "--out", out,
            ],
            "unknown scene 'zara9'",
        ),
        (
            vec!["realism", "--model", "cv", "--scenes", "eth", "--out", out],
            "THRONG_BIWI_DIR",
        ),
        (
            vec![
                "realism", "--model", "sfm", "--scale", "0", "--scenes", "zara1", "--out", out,
            ],
            "--scale",
        ),
        (
            vec![
                "calibrate",
                "--model",
                "sfm",
                "--scenes",
                "zara1",
                "--out",
                out,
            ],
            "at least two scenes",
        ),
        (
            vec![
                "calibrate",
                "--model",
                "sfm",
                "--scenes",
                "train,zara1",
                "--out",
                out,
            ],
            "scene zara1 is a test scene",
        ),
        (
            vec![
                "calibrate",
                "--model",
                "sfm",
                "--ship-on",
                "students003",
                "--out",
                out,
            ],
            "scene students003 is a test scene",
        ),
        (
            vec![
                "calibrate",
                "--model",
                "sfm",
                "--objective",
                "ade",
                "--out",
                out,
            ],
            "unknown objective 'ade'",
        ),
        (
            vec![
                "realism",
                "--model",
                "cv",
                "--scenes",
                "univ,students003",
                "--out",
                out,
            ],
            "both hold students003.txt",
        ),
        (
            vec![
                "realism",
                "--model",
                "cv",
                "--scenes",
                "students002",
                "--out",
                out,
            ],
            "unknown scene 'students002'",
        ),
    ];
    for (args, needle) in cases {
        let (ok, _, err) = throng(&args);
        assert!(!ok, "{args:?} succeeded");
        let err = err.trim();
        assert!(err.contains(needle), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_cli_writes_the_csv_and_summary() {
    let dir = std::env::temp_dir().join(format!("throng-realism-cli-{}", std::process::id()));
    let out = dir.to_str().unwrap();
    let (ok, stdout, err) = throng(&[
        "realism", "--model", "cv", "--scenes", "zara1", "--out", out,
    ]);
    assert!(ok, "{err}");
    assert!(
        stdout.contains("| cv | zara1 | 4.8 | 2356 | 0.43 | 0.95 |"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(dir.join("realism.csv")).unwrap();
    assert!(
        csv.starts_with("model,scene,") && csv.contains("\ncv,zara1,0.400000,4.800,2356,"),
        "{csv}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_scenario_file_names_a_fitted_crowd() {
    use throng::sim::crowd_params::load_crowd_params;
    use throng::sim::scenario_files::{load_scenario_file, parse_scenario};
    let base = root().join("assets/scenarios/crossing_flows.toml");
    let plain = load_scenario_file(&base).unwrap();
    let fitted = root().join("assets/crowds/ucy_sfm.toml");
    let params = load_crowd_params(&fitted).unwrap();
    let text = std::fs::read_to_string(&base).unwrap();
    let with = format!("{text}\n[crowd]\nparams = \"{}\"\n", fitted.display());
    let file = parse_scenario(&with, &base).unwrap();
    assert_eq!(file.crowd_params.as_ref(), Some(&params));
    let rule = params.speed_rule();
    for (g, p) in file.groups.iter().zip(&plain.groups) {
        assert_eq!(g.speed, rule.speed(p.speed), "{}", g.name);
        assert_ne!(g.speed, p.speed);
    }
    // a parameter file with an unknown key is one line naming both files
    let dir = std::env::temp_dir().join(format!("throng-crowd-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(&fitted)
            .unwrap()
            .replace("tau", "tao"),
    )
    .unwrap();
    let e = parse_scenario(
        &format!("{text}\n[crowd]\nparams = \"{}\"\n", bad.display()),
        &base,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("crowd.params") && e.contains("tao") && !e.contains('\n'),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn scores_do_not_depend_on_the_thread_count() {
    let zara1 = load_scene("zara1", &dirs()).unwrap();
    let predictor = Predictor::Model {
        params: CrowdParams::Sfm(SfmCrowd::paper()),
        scale: 0.5,
    };
    let windows = scene_windows(&zara1.recordings, 7);
    let on = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| score_windows(&zara1.recordings, &windows, &predictor, 0.2))
    };
    assert_eq!(on(1), on(3));
}

#[test]
fn the_scene_list_names_single_recordings_and_the_train_and_test_groups() {
    let names = |v: &[&str]| parse_scene_list(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>());
    assert_eq!(
        names(&["train"]).unwrap(),
        ["students001", "crowds_zara03", "uni_examples"]
    );
    assert_eq!(
        names(&["test"]).unwrap(),
        [
            "biwi_eth",
            "biwi_hotel",
            "crowds_zara01",
            "crowds_zara02",
            "students003"
        ]
    );
    // the training and test recordings are disjoint, and univ holds a training file
    assert!(names(&["train", "test"]).is_ok());
    assert!(
        names(&["train", "univ"])
            .unwrap_err()
            .to_string()
            .contains("students001.txt")
    );
    let uni = load_scene("uni_examples", &dirs()).unwrap();
    assert_eq!(uni.recordings.len(), 1);
    assert!(uni.recordings[0].tracks.len() > 10);
}

/// A window score whose prediction and recorded future came `p` and `r` metres from a neighbour.
fn closest(p: f64, r: f64) -> WindowScore {
    WindowScore {
        predicted_min_m: p,
        recorded_min_m: r,
        ..WindowScore::default()
    }
}

#[test]
fn collision_shares_count_windows_strictly_closer_than_each_distance() {
    let scores = [
        closest(0.1, 0.5),
        closest(0.3, 0.7),
        closest(0.45, 0.44),
        closest(f64::INFINITY, 0.19),
    ];
    assert_eq!(shares_within(&scores, 0.2), (0.25, 0.25));
    // 0.45 is not closer than 0.45
    assert_eq!(shares_within(&scores, 0.45), (0.5, 0.5));
    assert_eq!(shares_within(&scores, 0.6), (0.75, 0.75));
    assert_eq!(shares_within(&[], 0.6), (0.0, 0.0));
}

#[test]
fn the_interaction_objective_adds_each_term_at_its_stated_weight() {
    let s = PredictionScore {
        windows: 10,
        ade: 0.5,
        collision_share: 0.10,
        recorded_collision_share: 0.02,
        shares_at: [(0.10, 0.02), (0.20, 0.25), (0.50, 0.40)],
        ..PredictionScore::default()
    };
    let c = CrowdComparison {
        w1_nearest: 0.2,
        ks_energy: 0.1,
        // the speed and the energy's W1 are reported, not fitted
        w1_speed: 9.0,
        w1_energy: 9.0,
        ..CrowdComparison::default()
    };
    // 0.5 + 1·0.2 + 1·0.1 + 2·(0.08 + 0.05 + 0.10)
    let j = scene_objective(Objective::Interaction, 2.0, &s, Some(&c));
    assert!((j - 1.26).abs() < 1e-12, "{j}");
    // the first pass's: 0.5 + 2·0.08, blind to the crowd and to the wider distances
    let old = scene_objective(Objective::AdeCollision, 2.0, &s, Some(&c));
    assert!((old - 0.66).abs() < 1e-12, "{old}");
    let wider = PredictionScore {
        shares_at: [(0.10, 0.02), (0.60, 0.25), (0.50, 0.40)],
        ..s.clone()
    };
    assert_eq!(
        scene_objective(Objective::AdeCollision, 2.0, &wider, None),
        old
    );
    let jw = scene_objective(Objective::Interaction, 2.0, &wider, Some(&c));
    assert!((jw - j - 2.0 * 0.30).abs() < 1e-12, "{jw}");
    // a crowd that keeps its neighbours 0.3 m farther than people costs 0.3 m
    let far = CrowdComparison {
        w1_nearest: 0.5,
        ..c.clone()
    };
    let jf = scene_objective(Objective::Interaction, 2.0, &s, Some(&far));
    assert!((jf - j - 0.3).abs() < 1e-12);
    // without a simulated crowd the interaction objective has nothing to compare: the penalty
    assert_eq!(scene_objective(Objective::Interaction, 2.0, &s, None), 1e6);
}

#[test]
fn the_interaction_objective_on_a_recording_is_its_terms_measured_apart() {
    let uni = load_scene("uni_examples", &dirs()).unwrap();
    let windows = scene_windows(&uni.recordings, 20);
    let params = decode(PedestrianModel::Sfm, &[0.3, -0.5, 0.2, -1.0, 0.0]);
    let spec = FitSpec {
        objective: Objective::Interaction,
        stride: 20,
        ..quick_spec(1)
    };
    let with = vec![(&uni, windows.clone())];
    let j = objective(&with, &params, &spec);
    let predictor = Predictor::Model {
        params: params.clone(),
        scale: 0.5,
    };
    let s = score_windows(&uni.recordings, &windows, &predictor, 0.2);
    let c = compare_crowd(&uni, &predictor).unwrap();
    let gaps: f64 = s.shares_at.iter().map(|(p, r)| (p - r).abs()).sum();
    let want = s.ade + c.w1_nearest + c.ks_energy + 2.0 * gaps;
    assert!((j - want).abs() < 1e-12, "{j} vs {want}");
    // the crowd terms are really there: a model crowd is not the recording
    assert!(c.w1_nearest > 0.0 && c.ks_energy > 0.0, "{c:?}");
    assert!(j > s.ade + 2.0 * (s.collision_share - s.recorded_collision_share).abs());
    // the 0.2 m share is the one the old objective used
    assert_eq!(
        s.shares_at[0],
        (s.collision_share, s.recorded_collision_share)
    );
}

#[test]
fn a_fitted_value_on_its_search_bound_is_flagged() {
    for model in [
        PedestrianModel::Sfm,
        PedestrianModel::Orca,
        PedestrianModel::Ttc,
    ] {
        // the box's middle: nothing on a bound
        assert!(on_bounds(&decode(model, &[0.0; 5])).is_empty(), "{model:?}");
        // far out on the logistic: every parameter on a bound
        let low = on_bounds(&decode(model, &[-20.0; 5]));
        assert_eq!(low.len(), 5, "{model:?} {low:?}");
        assert!(low.iter().all(|n| n.ends_with("=lo")));
        let high = on_bounds(&decode(model, &[20.0, 0.0, 0.0, 0.0, 0.0]));
        assert_eq!(high, ["desired_speed.observed=hi"], "{model:?}");
    }
    // the second pass's box reaches below the first pass's binding B of 0.05 units
    let b = dimensions(PedestrianModel::Sfm)[3];
    assert_eq!(b.name, "repulsion_range");
    assert!(b.lo <= 0.005 && b.hi >= 1.5);
}

#[test]
fn an_ablation_sets_one_parameter_back_at_a_time_and_measures_every_metric() {
    let uni = load_scene("uni_examples", &dirs()).unwrap();
    let start = start_params(PedestrianModel::Sfm);
    // a set that differs from the defaults in A only
    let fitted = with_value(&start, "repulsion", 12.0);
    let rows = ablate(std::slice::from_ref(&uni), &fitted, 0.5, 0.2);
    let names: Vec<&str> = rows.iter().map(|r| r.parameter).collect();
    assert_eq!(
        names,
        [
            "desired_speed.observed",
            "tau",
            "repulsion",
            "repulsion_range",
            "force_clip"
        ]
    );
    for r in &rows {
        assert_eq!(r.with_fit.len(), METRICS.len());
        if r.parameter == "repulsion" {
            // A back to 3: the paper's set with the observed speed, scored afresh
            assert_eq!((r.fitted, r.default), (12.0, 3.0));
            assert_ne!(r.ablated, r.with_fit, "A changed nothing");
            let back = Predictor::Model {
                params: start.clone(),
                scale: 0.5,
            };
            let direct = score_scene(&uni, "x", &back, 0.2, true);
            assert_eq!(r.ablated[0], direct.prediction.ade);
            assert_eq!(r.ablated[6], direct.crowd.unwrap().w1_nearest);
        } else {
            // already at its default: setting it back changes nothing
            assert_eq!(r.ablated, r.with_fit, "{}", r.parameter);
        }
    }
}

#[test]
fn the_shipped_second_pass_sets_saw_only_the_training_recordings() {
    for set in ["sfm", "sfm_ade_collision", "orca", "ttc"] {
        let path = root().join(format!("assets/crowds/train_{set}.toml"));
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(
            text.contains("on students001, crowds_zara03, uni_examples\""),
            "{set}: {text}"
        );
        let p = throng::sim::crowd_params::load_crowd_params(&path).unwrap();
        assert!(on_bounds(&p).is_empty(), "{set}: {:?}", on_bounds(&p));
        // the set is the calibration's fit on all three (its `none` row)
        let fits = std::fs::read_to_string(root().join(format!(
            "assets/results/realism/calibrate_train_{set}/fits.csv"
        )))
        .unwrap();
        let row: Vec<&str> = fits
            .lines()
            .find(|l| l.starts_with("none,"))
            .unwrap()
            .split(',')
            .collect();
        let values = p.named_values();
        for (k, d) in dimensions(p.model()).iter().enumerate() {
            let v = values.iter().find(|(n, _)| *n == d.name).unwrap().1;
            let want: f64 = row[2 + k].parse().unwrap();
            assert!((v - want).abs() < 1e-6, "{set} {}: {v} vs {want}", d.name);
        }
    }
}
