//! Claim: the non-holonomic robot bases of docs/kinematics.md. Through the env: each step moves
//! the robot along the exact arc of its (v, ω) and its limits are never exceeded over random
//! actions; it is not pushed by contacts while pedestrians are; it appends (cos θ, sin θ, v, ω);
//! the holonomic robot is the default and unchanged. Checkpoints record the base and are refused
//! on another one with one line; a unicycle run resumed from `periodic/` equals an
//! uninterrupted one; ORCA and SFM drive every base to its goal.

mod common;

use common::fuzz_rng::Rng;
use common::metrics::metrics_without_timings;
use glam::{DVec2, Vec2};
use throng::agents::CheckpointSpec;
use throng::env::{CrowdEnv, EnvConfig};
use throng::eval::{BaselineSpec, PolicySpec, SweepConfig, run_sweep};
use throng::obs::ObsNormalizer;
use throng::rl::checkpoint::{FORMAT_VERSION, obs_layout_with};
use throng::rl::config::RunConfig;
use throng::rl::{Architecture, Checkpoint, CheckpointMeta, DeviceKind, Network};
use throng::sim::WorldState;
use throng::sim::builtin_scenarios::Scenario;
use throng::sim::kinematics::{
    DiffDriveLimits, Kinematics, KinematicsKind, UnicycleLimits, arc_step,
};

fn env(kinematics: Kinematics, n: usize, seed: u64) -> CrowdEnv {
    let cfg = EnvConfig {
        kinematics,
        ..EnvConfig::evaluation(Scenario::Random, n)
    };
    let mut e = CrowdEnv::new(cfg, seed).unwrap();
    e.reset(None);
    e
}

/// A number in [0, 1).
fn unit(rng: &mut Rng) -> f64 {
    (rng.next() >> 11) as f64 / (1u64 << 53) as f64
}

/// An action in [−1.2, 1.2]⁵ (beyond [−1, 1] too: the native mapping clips it).
fn random_action(rng: &mut Rng) -> [f32; 5] {
    std::array::from_fn(|_| (unit(rng) * 2.4 - 1.2) as f32)
}

#[test]
fn every_step_follows_the_closed_form_arc_of_its_velocity() {
    for kind in [KinematicsKind::Unicycle, KinematicsKind::DiffDrive] {
        let mut e = env(kind.with_defaults(), 0, 3);
        let mut rng = Rng(11);
        for _ in 0..60 {
            let before = e.robot_base().unwrap();
            let p0 = e.snapshot().robot_pos;
            let step = e.step(&random_action(&mut rng));
            let after = e.robot_base().unwrap();
            let p1 = e.snapshot().robot_pos;
            if p1.x.abs() >= 2.0 || p1.y.abs() >= 2.0 || step.terminated {
                break; // the arena clamp moved it
            }
            // the closed form p + (v/ω)(sin θ' − sin θ, cos θ − cos θ') of the new (v, ω)
            let (v, w, th) = (after.v as f64, after.w as f64, before.heading as f64);
            let th2 = th + w * 0.1;
            let expected = if w.abs() > 1e-9 {
                p0.as_dvec2() + (v / w) * DVec2::new(th2.sin() - th.sin(), th.cos() - th2.cos())
            } else {
                p0.as_dvec2() + v * 0.1 * DVec2::new(th.cos(), th.sin())
            };
            assert!(
                (p1.as_dvec2() - expected).length() < 1e-5,
                "{kind}: {p1} vs {expected}"
            );
            let (_, h) = arc_step(p0.as_dvec2(), th, v, w, 0.1);
            assert!((after.heading as f64 - h).abs() < 1e-6, "{kind}");
            // the world velocity is v along the new heading
            let vel = e.snapshot().robot_vel;
            let along = Vec2::from_angle(after.heading) * after.v;
            assert!((vel - along).length() < 1e-6, "{vel} vs {along}");
        }
    }
}

#[test]
fn limits_are_never_exceeded_over_random_actions() {
    let uni = UnicycleLimits {
        v_max: 0.7,
        w_max: 2.0,
        a_max: 1.5,
        alpha_max: 6.0,
        reverse: false,
    };
    let rev = UnicycleLimits {
        reverse: true,
        ..uni
    };
    let dd = DiffDriveLimits {
        wheel_base: 0.2,
        wheel_speed_max: 0.6,
        wheel_accel_max: 2.0,
    };
    let eps = 1e-5;
    for (k, seed) in [
        (Kinematics::Unicycle(uni), 1u64),
        (Kinematics::Unicycle(rev), 2),
        (Kinematics::DiffDrive(dd), 3),
    ] {
        let mut e = env(k, 8, seed);
        let mut rng = Rng(seed);
        let mut reversed = false;
        for _ in 0..2000 {
            let b0 = e.robot_base().unwrap();
            let mut a = random_action(&mut rng);
            if unit(&mut rng) < 0.02 {
                a[rng.below(5)] = f32::NAN; // a NaN commands a stop, never a NaN state
            }
            let step = e.step(&a);
            let b1 = e.robot_base().unwrap();
            assert!(b1.v.is_finite() && b1.w.is_finite() && b1.heading.is_finite());
            match k {
                Kinematics::Unicycle(u) => {
                    let lo = if u.reverse { -u.v_max } else { 0.0 };
                    assert!(
                        b1.v as f64 >= lo - eps && b1.v as f64 <= u.v_max + eps,
                        "{b1:?}"
                    );
                    assert!((b1.w as f64).abs() <= u.w_max + eps, "{b1:?}");
                    assert!(((b1.v - b0.v) as f64).abs() <= u.a_max * 0.1 + eps);
                    assert!(((b1.w - b0.w) as f64).abs() <= u.alpha_max * 0.1 + eps);
                    reversed |= b1.v < 0.0;
                }
                Kinematics::DiffDrive(d) => {
                    let wheels = |b: throng::sim::kinematics::BaseState| {
                        let h = 0.5 * d.wheel_base;
                        (b.v as f64 - b.w as f64 * h, b.v as f64 + b.w as f64 * h)
                    };
                    let (l0, r0) = wheels(b0);
                    let (l1, r1) = wheels(b1);
                    for (x0, x1) in [(l0, l1), (r0, r1)] {
                        assert!(x1.abs() <= d.wheel_speed_max + eps, "{b1:?}");
                        assert!((x1 - x0).abs() <= d.wheel_accel_max * 0.1 + eps, "{b1:?}");
                    }
                }
                Kinematics::Holonomic => unreachable!(),
            }
            if step.done() {
                e.reset(None);
                assert_eq!(
                    (e.robot_base().unwrap().v, e.robot_base().unwrap().w),
                    (0.0, 0.0)
                );
            }
        }
        assert_eq!(
            reversed,
            matches!(k, Kinematics::Unicycle(u) if u.reverse),
            "{k:?}"
        );
    }
}

#[test]
fn a_base_is_not_pushed_by_contacts_but_pushes_pedestrians() {
    let mut e = env(KinematicsKind::Unicycle.with_defaults(), 1, 0);
    // a pedestrian overlapping the robot at rest (0.2 m apart, contact at 0.3)
    let state = WorldState {
        pos: vec![Vec2::ZERO, Vec2::new(0.2, 0.0)],
        vel: vec![Vec2::ZERO; 2],
        goal: vec![Vec2::new(0.0, 1.5), Vec2::new(0.2, 0.0)],
    };
    e.reset_to_state(&state, 1);
    // facing its goal (+y); the zero action commands v = ω = 0
    assert!((e.robot_base().unwrap().heading - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    let step = e.step(&[-1.0; 5]);
    assert_eq!(
        e.snapshot().robot_pos,
        Vec2::ZERO,
        "the soft contact force moved the base"
    );
    assert!(
        e.snapshot().ped_pos[0].x == 0.2,
        "pushed from the next step on"
    );
    assert_eq!(
        step.info.collisions, 1,
        "collisions count as for the holonomic robot"
    );
    e.step(&[-1.0; 5]);
    assert!(
        e.snapshot().ped_pos[0].x > 0.2,
        "{}",
        e.snapshot().ped_pos[0]
    );
    assert_eq!(e.snapshot().robot_pos, Vec2::ZERO);
    // the holonomic robot in the same state is pushed away
    let mut h = env(Kinematics::Holonomic, 1, 0);
    h.reset_to_state(&state, 1);
    h.step(&[-1.0; 5]);
    h.step(&[-1.0; 5]);
    assert!(h.snapshot().robot_pos.x < 0.0, "{}", h.snapshot().robot_pos);
}

#[test]
fn a_base_appends_its_heading_and_velocity_and_the_holonomic_robot_nothing() {
    let mut u = env(KinematicsKind::Unicycle.with_defaults(), 11, 42);
    assert_eq!(u.obs_dim(), 119);
    let b = u.robot_base().unwrap();
    let a = u.appended();
    assert_eq!(a.len(), 4);
    assert!((a[0] - b.heading.cos()).abs() < 1e-6 && (a[1] - b.heading.sin()).abs() < 1e-6);
    assert_eq!(&a[2..], &[0.0, 0.0], "at rest after reset");
    u.step(&[0.0, -1.0, 1.0, -1.0, 0.0]);
    let a = u.appended();
    let b = u.robot_base().unwrap();
    assert_eq!((a[2], a[3]), (b.v, b.w));
    assert!(b.v > 0.0 && b.w > 0.0, "{b:?}");

    // the default is the paper's robot: no base, nothing appended, the same episodes
    let mut d = CrowdEnv::new(EnvConfig::evaluation(Scenario::Random, 11), 42).unwrap();
    let mut h = env(Kinematics::Holonomic, 11, 42);
    let o = d.reset(None);
    assert_eq!(
        EnvConfig::evaluation(Scenario::Random, 11).kinematics,
        Kinematics::Holonomic
    );
    assert_eq!(d.obs_dim(), 115);
    assert!(d.appended().is_empty() && d.robot_base().is_none());
    let mut rng = Rng(5);
    let _ = o;
    h.reset(Some(42));
    d.reset(Some(42));
    for _ in 0..50 {
        let a = random_action(&mut rng);
        assert_eq!(d.step(&a).obs, h.step(&a).obs);
    }
    // the base starts where the holonomic robot does (its start draws nothing)
    let mut u2 = env(KinematicsKind::DiffDrive.with_defaults(), 11, 42);
    u2.reset(Some(42));
    h.reset(Some(42));
    assert_eq!(u2.state(), h.state());
}

fn base_checkpoint(kinematics: Option<&str>, obs_dim: usize) -> Checkpoint {
    let device = DeviceKind::Flex.device();
    let kind = kinematics.map_or(KinematicsKind::Holonomic, |k| {
        KinematicsKind::from_name(k).unwrap()
    });
    Checkpoint {
        net: Network::with_obs_dim(Architecture::Mlp, obs_dim, &device).unwrap(),
        normalizer: ObsNormalizer::new(obs_dim),
        meta: CheckpointMeta {
            format_version: FORMAT_VERSION,
            architecture: Architecture::Mlp.name().into(),
            obs_layout: obs_layout_with(obs_dim, kind),
            obs_dim,
            lidar_range_m: None,
            kinematics: kinematics.map(str::to_string),
            action_dim: 5,
            agent_name: "base".into(),
            seed: None,
            num_timesteps: None,
            source: "test".into(),
        },
    }
}

#[test]
fn checkpoints_record_their_base_and_are_refused_on_another_with_one_line() {
    let d = common::cli::fresh_dir("kinematics", "checkpoints");
    let ck = base_checkpoint(Some("unicycle"), 119);
    assert_eq!(ck.meta.obs_layout, "pss_social_115+base4");
    ck.save(&d.join("uni")).unwrap();
    let device = DeviceKind::Flex.device();
    let back = Checkpoint::load(&d.join("uni"), &device).unwrap();
    assert_eq!(back.meta.kinematics.as_deref(), Some("unicycle"));
    let spec = CheckpointSpec::new(back, None, DeviceKind::Flex);
    let sweep = |k: Option<Kinematics>| SweepConfig {
        densities: vec![5],
        seeds: vec![1],
        episodes: 1,
        kinematics: k,
        ..SweepConfig::default()
    };
    let e = sweep(None).check_policy(&spec).unwrap_err().to_string();
    assert!(
        e.contains("unicycle")
            && e.contains("holonomic")
            && e.contains("--kinematics unicycle")
            && !e.contains('\n'),
        "{e}"
    );
    let e = sweep(Some(KinematicsKind::DiffDrive.with_defaults()))
        .check_policy(&spec)
        .unwrap_err()
        .to_string();
    assert!(e.contains("diff_drive"), "{e}");
    let on_unicycle = sweep(Some(KinematicsKind::Unicycle.with_defaults()));
    on_unicycle.check_policy(&spec).unwrap();
    // the same base but a lidar it was not trained with: the message counts the base's values
    let lidar = throng::sim::scenario_files::load_scenario_file(std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/scenarios/lidar/doorway.toml"
    )))
    .unwrap();
    let rays = lidar.lidar.unwrap().rays;
    let e = SweepConfig {
        file: Some(std::sync::Arc::new(lidar)),
        ..on_unicycle.clone()
    }
    .check_policy(&spec)
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("reads 119 observation values (115 + 4 base-state values, no lidar)")
            && e.contains(&format!("(115 + 4 base-state values + {rays} lidar rays)")),
        "{e}"
    );
    let cells = run_sweep(
        &[Box::new(spec) as Box<dyn PolicySpec>],
        &on_unicycle,
        &|| {},
    )
    .unwrap();
    assert_eq!(cells[0].episodes.len(), 1);

    // a holonomic checkpoint cannot drive a base
    let holo = CheckpointSpec::new(base_checkpoint(None, 115), None, DeviceKind::Flex);
    let e = on_unicycle.check_policy(&holo).unwrap_err().to_string();
    assert!(e.contains("trained on a holonomic robot"), "{e}");

    // bad metadata: one line each
    let text = std::fs::read_to_string(d.join("uni/checkpoint.toml")).unwrap();
    for (from, to, needle) in [
        (
            "kinematics = \"unicycle\"",
            "kinematics = \"tank\"",
            "unknown kinematics 'tank'",
        ),
        (
            "obs_layout = \"pss_social_115+base4\"",
            "obs_layout = \"pss_social_115+lidar4\"",
            "expected 'pss_social_115+base4'",
        ),
    ] {
        let bad = d.join("bad");
        let _ = std::fs::remove_dir_all(&bad);
        ck.save(&bad).unwrap();
        assert!(text.contains(from), "{text}");
        std::fs::write(bad.join("checkpoint.toml"), text.replace(from, to)).unwrap();
        let e = Checkpoint::load(&bad, &device).unwrap_err().to_string();
        assert!(e.contains(needle) && !e.contains('\n'), "{e}");
    }
    let short = base_checkpoint(None, 115);
    let bad = d.join("short");
    short.save(&bad).unwrap();
    let t = std::fs::read_to_string(bad.join("checkpoint.toml")).unwrap();
    std::fs::write(
        bad.join("checkpoint.toml"),
        t.replace("action_dim", "kinematics = \"unicycle\"\naction_dim"),
    )
    .unwrap();
    let e = Checkpoint::load(&bad, &device).unwrap_err().to_string();
    assert!(e.contains("obs_dim = 115") && !e.contains('\n'), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn oracles_drive_every_base_to_its_goal() {
    for kind in KinematicsKind::ALL {
        let cfg = SweepConfig {
            densities: vec![5],
            seeds: vec![42],
            episodes: 20,
            kinematics: Some(kind.with_defaults()),
            ..SweepConfig::default()
        };
        for b in [throng::eval::Baseline::Orca, throng::eval::Baseline::Sfm] {
            let spec: Box<dyn PolicySpec> = Box::new(BaselineSpec::new(b));
            let cell = &run_sweep(&[spec], &cfg, &|| {}).unwrap()[0];
            let reached = cell.metrics.success_rate;
            eprintln!("{kind} {b:?}: success {reached:.2}");
            assert!(reached >= 0.5, "{kind} {b:?}: success {reached}");
        }
    }
}

fn tiny_unicycle_config() -> RunConfig {
    let mut cfg = common::train::tiny_resume_config("tiny_unicycle");
    cfg.train.kinematics = KinematicsKind::Unicycle.with_defaults();
    cfg
}

#[test]
fn a_resumed_unicycle_run_equals_an_uninterrupted_one() {
    let cfg = tiny_unicycle_config();
    let base = common::cli::fresh_dir("kinematics", "resume");
    let (straight, resumed) = common::train::straight_and_resumed(&cfg, 7, &base, 2, Some(1));
    let a = metrics_without_timings(&straight.join("metrics.csv"));
    let b = metrics_without_timings(&resumed.join("metrics.csv"));
    assert_eq!(a.len(), 5, "header + 4 updates");
    assert_eq!(a, b);
    let device = DeviceKind::Flex.device();
    let fa = Checkpoint::load(&straight.join("final"), &device).unwrap();
    let fb = Checkpoint::load(&resumed.join("final"), &device).unwrap();
    assert_eq!(fa.meta.kinematics.as_deref(), Some("unicycle"));
    assert_eq!(
        (fa.meta.obs_dim, fa.meta.obs_layout.as_str()),
        (119, "pss_social_115+base4")
    );
    assert_eq!(fa.net.to_sb3_state_dict(), fb.net.to_sb3_state_dict());
    assert_eq!(fa.normalizer, fb.normalizer);
    // the base state reached the normaliser: cos θ and sin θ vary
    assert!(
        fa.normalizer.var[115] > 0.01 && fa.normalizer.var[116] > 0.01,
        "{:?}",
        &fa.normalizer.var[115..]
    );

    // resuming with another base is refused with one line
    let mut holo = cfg.clone();
    holo.train.kinematics = Kinematics::Holonomic;
    holo.train.total_timesteps *= 2;
    let e = throng::rl::train::train(
        &holo,
        &throng::rl::train::TrainOptions {
            resume: true,
            ..common::train::options(7, resumed.clone())
        },
        &mut |_| {},
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        e.contains("unicycle") && e.contains("holonomic") && !e.contains('\n'),
        "{e}"
    );
    let _ = std::fs::remove_dir_all(&base);
}

#[test]
fn recordings_draw_the_heading_and_the_commanded_and_achieved_velocity() {
    use throng::eval::Baseline;
    use throng::viz::{EpisodeMeta, RecordRequest, record_cell};
    let dir = common::cli::fresh_dir("kinematics", "rrd");
    let paths_of = |k: Option<KinematicsKind>| {
        let cfg = SweepConfig {
            densities: vec![6],
            seeds: vec![3],
            episodes: 1,
            kinematics: k.map(KinematicsKind::with_defaults),
            ..SweepConfig::default()
        };
        let spec = BaselineSpec::new(Baseline::Orca);
        let meta = EpisodeMeta::of_sweep("orca", &spec.name, &cfg, 6, 3, 0);
        let path = dir.join(format!("{k:?}.rrd"));
        let (_, written) = record_cell(&spec, &cfg, 6, 3, &[RecordRequest { meta, path }]).unwrap();
        let rrd = common::rrd::read(&written[0].path);
        let heading = rrd.rows::<rerun::components::Vector2D>(
            "world/robot/heading",
            rerun::archetypes::Arrows2D::descriptor_vectors().component,
        );
        (
            rrd.entity_paths(),
            heading,
            written[0].record.steps as usize,
        )
    };
    let (paths, heading, steps) = paths_of(Some(KinematicsKind::Unicycle));
    let has = |p: &str| paths.iter().any(|q| q.ends_with(p));
    assert!(
        has("world/robot/heading") && has("metrics/base"),
        "{paths:?}"
    );
    assert!(
        !has("world/robot/action_force"),
        "a base's action is no force"
    );
    // one 0.3 m arrow per step from 0 (the state after reset) to the last
    assert_eq!(heading.len(), steps + 1);
    for arrows in heading.values() {
        let v = arrows[0].0;
        assert!((Vec2::new(v.x(), v.y()).length() - 0.3).abs() < 1e-5);
    }
    let (paths, heading, _) = paths_of(None);
    assert!(!paths.iter().any(|p| p.ends_with("metrics/base")) && heading.is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn turns_in_place_are_counted_apart_and_triage_does_not_call_them_freezing() {
    use throng::eval::Baseline;
    use throng::eval::metrics::TURNING_IN_PLACE;
    use throng::viz::triage::{FailureKind, failure_kinds};
    let sweep = |k: Kinematics| SweepConfig {
        densities: vec![11],
        seeds: vec![9],
        episodes: 30,
        kinematics: Some(k),
        ..SweepConfig::default()
    };
    let sfm: Vec<Box<dyn PolicySpec>> = vec![Box::new(BaselineSpec::new(Baseline::Sfm))];
    // the SFM robot on a unicycle turns on the spot often (docs/kinematics.md §6)
    let uni = KinematicsKind::Unicycle.with_defaults();
    let cells = run_sweep(&sfm, &sweep(uni), &|| {}).unwrap();
    let eps = &cells[0].episodes;
    assert!(eps.iter().all(|e| e.turning_steps <= e.freezing_steps));
    let turning: u32 = eps.iter().map(|e| e.turning_steps).sum();
    assert!(turning > 0, "no turn in place in {} episodes", eps.len());
    // the count is the frozen steps at |ω| ≥ 0.5, counted by hand on the same first episode
    let mut e = CrowdEnv::new(sweep(uni).env_config(11), 9).unwrap();
    let mut policy = sfm[0].build();
    let mut obs = e.reset(None);
    let (mut frozen, mut turns) = (0, 0);
    loop {
        let step = e.step(&policy.act(&e, &obs));
        if step.info.freezing {
            frozen += 1;
            turns += u32::from(e.robot_base().unwrap().w.abs() >= TURNING_IN_PLACE);
        }
        let done = step.done();
        obs = step.obs;
        if done {
            break;
        }
    }
    assert_eq!(
        (frozen, turns),
        (eps[0].freezing_steps, eps[0].turning_steps)
    );
    // the holonomic robot has no turn rate: its frozen steps stay frozen
    let holo = run_sweep(&sfm, &sweep(Kinematics::Holonomic), &|| {}).unwrap();
    assert!(holo[0].episodes.iter().all(|e| e.turning_steps == 0));
    assert!(holo[0].episodes.iter().any(|e| e.freezing_steps > 0));
    // triage: half the steps frozen is freezing unless the base was turning through them
    let mut rec = eps[0].clone();
    (
        rec.steps,
        rec.freezing_steps,
        rec.turning_steps,
        rec.collisions,
    ) = (100, 50, 0, 0);
    assert!(failure_kinds(&rec, 0.2).contains(&FailureKind::Freezing));
    rec.turning_steps = 45;
    assert!(!failure_kinds(&rec, 0.2).contains(&FailureKind::Freezing));
}
