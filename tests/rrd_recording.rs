//! A recording, read back with Rerun's own decoder, holds exactly the episode the evaluation
//! sweep ran: its entity paths, one row per step, and the simulated positions, rewards and
//! observation slots.

mod common;

use common::rrd::{self, Rrd};
use glam::Vec2;
use rerun::components::{LineStrip2D, Position2D, Scalar};
use rerun::{LineStrips2D, Points2D, Scalars};
use throng::env::{CrowdEnv, Step};
use throng::eval::sweep::SweepConfig;
use throng::eval::{Baseline, BaselineSpec, PolicySpec};
use throng::obs::layout::slot;
use throng::reward::PssParams;
use throng::viz::rerun_recording::entity_paths as paths;
use throng::viz::rerun_recording::social_field::proxemic_cost;
use throng::viz::{EpisodeMeta, RecordRequest, record_cell};

// An episode with contacts (Σ C_t = 11) and more pedestrians than the K-cap.
const DENSITY: usize = 21;
const SEED: u64 = 42;
const EPISODE: usize = 12;

/// What the simulation did at each step of the episode, from a run without any recorder.
struct Truth {
    robot: Vec<Vec2>,
    peds: Vec<Vec<Vec2>>,
    steps: Vec<Step>,
}

/// Runs the cell the way the sweep does (one env seeded with the seed, consecutive episodes,
/// one policy instance) and keeps episode `EPISODE`.
fn simulate(spec: &BaselineSpec, cfg: &SweepConfig) -> Truth {
    let mut env = CrowdEnv::new(cfg.env_config(DENSITY), SEED).unwrap();
    let mut policy = spec.build();
    for e in 0..=EPISODE {
        let mut obs = env.reset(None);
        policy.reset();
        let snap = |env: &CrowdEnv| {
            let s = env.snapshot();
            (s.robot_pos, s.ped_pos.clone())
        };
        let (r, p) = snap(&env);
        let mut truth = Truth {
            robot: vec![r],
            peds: vec![p],
            steps: Vec::new(),
        };
        loop {
            let action = policy.act(&env, &obs);
            let step = env.step(&action);
            let (r, p) = snap(&env);
            truth.robot.push(r);
            truth.peds.push(p);
            obs = step.obs;
            let done = step.done();
            truth.steps.push(step);
            if done {
                break;
            }
        }
        if e == EPISODE {
            return truth;
        }
    }
    unreachable!()
}

fn record(dir: &std::path::Path) -> (Rrd, Truth, throng::eval::EpisodeRecord) {
    let spec = BaselineSpec::new(Baseline::Orca);
    let cfg = SweepConfig {
        densities: vec![DENSITY],
        seeds: vec![SEED],
        episodes: EPISODE + 1,
        ..SweepConfig::default()
    };
    let meta = EpisodeMeta::of_sweep("orca", &spec.name, &cfg, DENSITY, SEED, EPISODE);
    let path = dir.join(meta.file_name());
    let (records, written) =
        record_cell(&spec, &cfg, DENSITY, SEED, &[RecordRequest { meta, path }]).unwrap();
    assert_eq!(written.len(), 1);
    assert_eq!(records.len(), EPISODE + 1);
    let rrd = rrd::read(&written[0].path);
    (rrd, simulate(&spec, &cfg), records[EPISODE].clone())
}

fn v(p: &rerun::datatypes::Vec2D) -> Vec2 {
    Vec2::new(p.0[0], p.0[1])
}

#[test]
fn recording_read_back_matches_the_simulated_episode() {
    let dir = std::env::temp_dir().join(format!("throng-rrd-{}", std::process::id()));
    let (rrd, truth, record) = record(&dir);
    let steps = truth.steps.len();
    assert_eq!(steps, record.steps as usize);
    assert_eq!(rrd.recordings, 1, "one recording store");
    assert!(
        rrd.blueprint_messages > 0,
        "the blueprint travels with the file"
    );

    // Entity paths: the data model.
    let present = rrd.entity_paths();
    for p in [
        paths::WORLD,
        paths::OBS,
        paths::ARENA,
        paths::GOAL,
        paths::ROBOT_BODY,
        paths::ROBOT_VELOCITY,
        paths::ROBOT_ACTION_FORCE,
        paths::ROBOT_ORCA_VELOCITY,
        paths::ROBOT_ZONES,
        paths::PED_BODIES,
        paths::PED_VELOCITY,
        paths::PED_SFM_FORCE,
        paths::PED_GOALS,
        paths::OBS_SLOTS,
        paths::REWARD_ENV,
        paths::REWARD_PHI,
        paths::REWARD_PSS,
        paths::REWARD_DENSITY,
        paths::METRICS_ROBOT,
        paths::METRICS_CONTACT,
        paths::METRICS_TTC,
        paths::ROBOT_COST_FIELD,
        paths::EVENTS,
        paths::EPISODE_SUMMARY,
        &paths::trail_block(paths::ROBOT_TRAIL, 0),
        &paths::trail_block(paths::PED_TRAILS, 0),
    ] {
        assert!(
            present.contains(&format!("/{p}")),
            "missing {p} in {present:?}"
        );
    }

    // One row per step on the `step` timeline, 0 = after reset, positions as simulated.
    let robot = rrd.rows::<Position2D>(
        paths::ROBOT_BODY,
        Points2D::descriptor_positions().component,
    );
    assert_eq!(
        robot.keys().copied().collect::<Vec<_>>(),
        (0..=steps as i64).collect::<Vec<_>>()
    );
    let peds = rrd.rows::<Position2D>(
        paths::PED_BODIES,
        Points2D::descriptor_positions().component,
    );
    for t in 0..=steps {
        assert_eq!(
            v(&robot[&(t as i64)][0].0),
            truth.robot[t],
            "robot at step {t}"
        );
        let logged: Vec<Vec2> = peds[&(t as i64)].iter().map(|p| v(&p.0)).collect();
        assert_eq!(logged, truth.peds[t], "pedestrians at step {t}");
    }

    // The time-to-collision series, from step 1: its smallest value is the episode's min_ttc.
    let ttc = rrd.rows::<Scalar>(paths::METRICS_TTC, Scalars::descriptor_scalars().component);
    assert_eq!(ttc.len(), steps);
    let logged_min = ttc
        .values()
        .map(|r| r[0].0.0)
        .filter(|x| !x.is_nan())
        .min_by(f64::total_cmp);
    assert_eq!(logged_min, record.social.min_ttc);
    assert!(logged_min.is_some(), "an episode with contacts comes close");

    // The cost field: in every frame, points within r_s = 1 m of the robot where the reward's
    // proxemic cost is positive, and the robot's own centre among them whenever a pedestrian is
    // inside d_P = 0.5 m.
    let field = rrd.rows::<Position2D>(
        paths::ROBOT_COST_FIELD,
        Points2D::descriptor_positions().component,
    );
    let pss = PssParams::default();
    let mut shown = 0;
    for t in 0..=steps {
        let pts: Vec<Vec2> = field
            .get(&(t as i64))
            .map(|r| r.iter().map(|p| v(&p.0)).collect())
            .unwrap_or_default();
        let robot = truth.robot[t];
        for p in &pts {
            assert!(
                p.distance(robot) <= 1.0 + 1e-4,
                "step {t}: {p} far from {robot}"
            );
            assert!(
                proxemic_cost(*p, &truth.peds[t], &pss) > 0.0,
                "step {t}: {p}"
            );
        }
        let near = truth.peds[t].iter().any(|q| q.distance(robot) < 0.5);
        assert_eq!(
            near,
            pts.iter().any(|p| p.distance(robot) < 1e-5),
            "step {t}: the robot's own cell"
        );
        shown += pts.len();
    }
    assert!(shown > 0);

    // r_env (last series of reward/env) and Φ per step, from step 1.
    let env = rrd.rows::<Scalar>(paths::REWARD_ENV, Scalars::descriptor_scalars().component);
    let phi = rrd.rows::<Scalar>(paths::REWARD_PHI, Scalars::descriptor_scalars().component);
    assert_eq!(env.len(), steps);
    for (t, step) in truth.steps.iter().enumerate() {
        let row = &env[&(t as i64 + 1)];
        assert_eq!(row.len(), paths::REWARD_ENV_SERIES.len());
        assert_eq!(
            row[5].0.0,
            step.reward.extrinsic.total,
            "r_env at step {}",
            t + 1
        );
        assert_eq!(row[1].0.0, step.reward.extrinsic.distance);
        assert_eq!(
            phi[&(t as i64 + 1)][3].0.0,
            f64::from(step.reward.potential.phi)
        );
    }

    // Observation slots: robot → neighbour, whose offset is the slot's feature in the obs.
    let slots = rrd.rows::<LineStrip2D>(
        paths::OBS_SLOTS,
        LineStrips2D::descriptor_strips().component,
    );
    for (t, step) in truth.steps.iter().enumerate() {
        let lines = &slots[&(t as i64 + 1)];
        assert_eq!(
            lines.len(),
            DENSITY.min(16),
            "K-cap slots at step {}",
            t + 1
        );
        for (k, line) in lines.iter().enumerate() {
            let offset = v(&line.0[1]) - v(&line.0[0]);
            let feat = Vec2::new(step.obs[slot(k, 0)], step.obs[slot(k, 1)]);
            assert_eq!(offset, feat, "slot {k} at step {}", t + 1);
        }
    }

    // Trails: the latest strip of every block, joined, is the path so far.
    let t_end = steps as i64;
    let mut path: Vec<Vec2> = Vec::new();
    for b in 0.. {
        let block = rrd.rows::<LineStrip2D>(
            &paths::trail_block(paths::ROBOT_TRAIL, b),
            LineStrips2D::descriptor_strips().component,
        );
        let Some((_, strip)) = block.range(..=t_end).next_back() else {
            break;
        };
        let pts: Vec<Vec2> = strip[0].0.iter().map(v).collect();
        if let Some(last) = path.last() {
            assert_eq!(*last, pts[0], "blocks join");
            path.pop();
        }
        path.extend(pts);
    }
    assert_eq!(path, truth.robot, "robot trail at the last step");

    // Metadata as recording properties.
    let prop = |key: &'static str| {
        rrd.text("__properties/episode", key.into())
            .unwrap_or_else(|| panic!("property {key}"))
    };
    assert_eq!(prop("policy"), "orca");
    assert_eq!(prop("density"), DENSITY.to_string());
    assert_eq!(prop("seed"), SEED.to_string());
    assert_eq!(prop("episode"), EPISODE.to_string());
    assert_eq!(prop("outcome"), record.outcome.name());
    assert_eq!(
        prop("replay"),
        format!(
            "throng record --policy orca --density {DENSITY} --seed {SEED} --episode {EPISODE}"
        )
    );
    let events = rrd.texts(paths::EVENTS, rerun::TextLog::descriptor_text().component);
    assert!(events[0].contains("replay: throng record"), "{events:?}");
    // Contact events: one "begins" per pedestrian entering contact, with its id.
    let mut begins = Vec::new();
    let mut prev: &[usize] = &[];
    for step in &truth.steps {
        begins.extend(
            step.info
                .touching
                .iter()
                .filter(|j| !prev.contains(j))
                .map(|j| format!("p{j}")),
        );
        prev = &step.info.touching;
    }
    assert!(!begins.is_empty(), "the chosen episode has contacts");
    let logged: Vec<String> = events
        .iter()
        .filter_map(|e| e.strip_prefix("contact begins with pedestrian "))
        .map(|e| e.split(' ').next().unwrap_or_default().to_string())
        .collect();
    assert_eq!(logged, begins);
    assert!(
        events
            .iter()
            .any(|e| e.starts_with("contact ends with pedestrian p"))
    );
    let last = events.last().expect("events");
    assert!(
        last.contains("goal reached") || last.contains("timeout"),
        "the episode's end is an event: {last}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
