//! A recorded crowd as a scenario (`[crowd] replay`): the pedestrians are where the recording
//! has them whatever the robot does, the task rule is seeded, and bad replay tables are one line.

mod common;

use common::cli::{assert_one_line, fresh_dir, shipped_scenario, throng};
use std::path::Path;
use std::sync::Arc;
use throng::env::{CrowdEnv, EnvConfig};
use throng::sim::recorded_crowds::ReplayCrowd;
use throng::sim::recorded_crowds::tasks::step_limit;
use throng::sim::scenario_files::load_scenario_file;

fn env(name: &str, seed: u64) -> CrowdEnv {
    let file = load_scenario_file(Path::new(&shipped_scenario(&format!(
        "real_crowds/{name}.toml"
    ))))
    .unwrap_or_else(|e| panic!("{e}"));
    CrowdEnv::new(EnvConfig::from_file(Arc::new(file)), seed).unwrap()
}

/// Every active slot is at its track's interpolated point at the replay's time, moving at the
/// track's velocity over the last step; every other slot parked and inactive.
fn assert_on_record(env: &CrowdEnv, step: u32) -> usize {
    let crowd = env.world().resource::<ReplayCrowd>();
    let t = crowd.time_at(step);
    let snap = env.snapshot();
    let mut active = 0;
    for (slot, present) in crowd.present.iter().enumerate() {
        match present {
            Some(k) => {
                let tr = &crowd.spec.recording.tracks[*k];
                assert_eq!(Some(snap.ped_pos[slot]), crowd.spec.scene_position(*k, t));
                let v = (tr.velocity_at(t, 0.1).unwrap() * crowd.spec.scale).as_vec2();
                assert_eq!(snap.ped_vel[slot], v, "slot {slot} at {t}");
                assert!(snap.ped_active[slot]);
                active += 1;
            }
            None => assert!(!snap.ped_active[slot] && snap.ped_pos[slot].x >= 100.0),
        }
    }
    active
}

#[test]
fn the_robot_never_moves_a_recorded_pedestrian() {
    // Two robots with opposite commands in the same episode: the crowd is the same, step for
    // step, and on its recorded tracks.
    let (mut a, mut b) = (env("students003", 7), env("students003", 7));
    a.reset(None);
    b.reset(None);
    assert_eq!(a.replay_task(), b.replay_task());
    let mut met = 0;
    for step in 1..=a.episode_max_steps() {
        let (sa, sb) = (
            a.step(&[-1.0, 1.0, -1.0, -1.0, -1.0]),
            b.step(&[-1.0, -1.0, 1.0, -1.0, 1.0]),
        );
        assert_eq!(a.snapshot().ped_pos, b.snapshot().ped_pos, "step {step}");
        assert_eq!(a.snapshot().ped_vel, b.snapshot().ped_vel, "step {step}");
        if step > 1 {
            assert_ne!(a.snapshot().robot_pos, b.snapshot().robot_pos);
        }
        met += sa.info.collisions + sb.info.collisions;
        assert_on_record(&a, step);
        if sa.terminated || sa.truncated || sb.terminated || sb.truncated {
            break;
        }
    }
    eprintln!("contacts met by the two robots: {met}");
}

/// Counts, after each step, the active pedestrians within the local-density radius of the
/// robot, independently of the recorder; at the end, what the recorder made of the episode.
struct NearCount(
    std::sync::Arc<std::sync::Mutex<Vec<(u64, u64, f64)>>>,
    u64,
    u64,
);

impl throng::eval::sweep::StepObserver for NearCount {
    fn on_step(&mut self, env: &CrowdEnv, _: &[f32; 5], _: &throng::env::Step) {
        let s = env.snapshot();
        let r = throng::eval::metrics::LOCAL_DENSITY_RADIUS;
        self.1 += (0..s.ped_pos.len())
            .filter(|&i| s.ped_active[i] && (s.ped_pos[i] - s.robot_pos).length() <= r)
            .count() as u64;
        self.2 += 1;
    }
    fn on_end(&mut self, _: &CrowdEnv, record: &throng::eval::EpisodeRecord) {
        self.0
            .lock()
            .unwrap()
            .push((self.1, self.2, record.local_density));
    }
}

#[test]
fn local_density_is_the_mean_count_near_the_robot_per_square_metre() {
    use throng::eval::{Baseline, BaselineSpec};
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let mut e = env("students003", 9);
    let records = throng::eval::sweep::run_episodes(
        &BaselineSpec::new(Baseline::Orca),
        &mut e,
        4,
        |_| Some(Box::new(NearCount(seen.clone(), 0, 0))),
        &|| {},
    );
    let seen = seen.lock().unwrap();
    assert_eq!(seen.len(), 4);
    let area =
        std::f64::consts::PI * f64::from(throng::eval::metrics::LOCAL_DENSITY_RADIUS).powi(2);
    for ((near, steps, local), rec) in seen.iter().zip(&records) {
        assert_eq!(*steps, u64::from(rec.steps));
        assert_eq!(*local, rec.local_density);
        let want = *near as f64 / *steps as f64 / area;
        assert!(
            (rec.local_density - want).abs() < 1e-12,
            "{rec:?} vs {want}"
        );
    }
    // students003 is dense: the robot meets people in every episode of these four
    assert!(records.iter().all(|r| r.local_density > 0.0), "{records:?}");
}

#[test]
fn pedestrians_enter_and_leave_as_in_the_recording() {
    let mut e = env("zara01", 3);
    let mut counts = Vec::new();
    for _ in 0..5 {
        e.reset(None);
        counts.push(assert_on_record(&e, 0));
        for step in 1..=e.episode_max_steps() {
            let s = e.step(&[0.0; 5]);
            counts.push(assert_on_record(&e, step));
            if s.terminated || s.truncated {
                break;
            }
        }
    }
    let (lo, hi) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
    assert!(lo < hi, "the crowd never changed: {lo}..{hi}");
}

#[test]
fn same_seed_same_episodes_and_each_task_follows_the_rule() {
    let tasks = |seed| {
        let mut e = env("students001", seed);
        (0..12)
            .map(|_| {
                e.reset(None);
                let task = e.replay_task().unwrap();
                let crowd = e.world().resource::<ReplayCrowd>();
                let snap = e.snapshot();
                // free start: no recorded pedestrian within contact distance
                let r = crowd.spec.body_radius() + 0.15;
                for (p, on) in snap.ped_pos.iter().zip(&snap.ped_active) {
                    assert!(!on || p.distance(task.start) > r, "{task:?}");
                }
                let d = task.start.distance(task.goal);
                assert!((1.8 - 1e-4..=2.6 + 1e-4).contains(&d), "{d}");
                assert_eq!(task.max_steps, step_limit(d));
                assert_eq!(e.episode_max_steps(), task.max_steps);
                assert!((task.start + task.goal).distance(task.busiest * 2.0) < 1e-4);
                (task, snap.ped_pos.clone())
            })
            .collect::<Vec<_>>()
    };
    let first = tasks(42);
    assert_eq!(first, tasks(42));
    assert_ne!(first, tasks(43));
    let starts: Vec<_> = first.iter().map(|t| t.0.start_time).collect();
    assert!(starts.windows(2).any(|w| w[0] != w[1]));
}

fn replay_file(dir: &Path, replay: &str) -> String {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/recorded_crowds/ucy");
    let text = format!(
        "schema = \"throng.scenario/1\"\nname = \"bad\"\nmax_steps = 120\n[arena]\nmin = [-4.2, -3.5]\nmax = [4.2, 3.5]\n[robot]\n[crowd]\nreplay = {}\n",
        replay.replace("DATA", &data.display().to_string())
    );
    let p = dir.join("bad.toml");
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

fn rejected(dir: &Path, replay: &str, needles: &[&str]) {
    let p = replay_file(dir, replay);
    let e = load_scenario_file(Path::new(&p)).unwrap_err().to_string();
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(e.starts_with(&p), "{e}");
    for n in needles {
        assert!(e.contains(n), "no '{n}' in: {e}");
    }
    // the CLI: one line, nothing written
    let out_dir = dir.join("out");
    let out = throng(&[
        "eval",
        "--policy",
        "orca",
        "--scenario",
        &p,
        "--out",
        out_dir.to_str().unwrap(),
    ]);
    assert_one_line(&out, needles);
    assert!(!out_dir.exists(), "{} was written", out_dir.display());
}

#[test]
fn bad_replay_tables_are_one_line_naming_the_file_and_the_problem() {
    let d = fresh_dir("replay", "bad");
    rejected(
        &d,
        "{ file = \"DATA/crowds_zara01.txt\", scale = 0.0 }",
        &["crowd.replay.scale", "positive", "got 0"],
    );
    rejected(
        &d,
        "{ file = \"DATA/crowds_zara01.txt\", scale = -0.5 }",
        &["crowd.replay.scale", "got -0.5"],
    );
    rejected(
        &d,
        "{ file = \"DATA/crowds_zara01.txt\", t0 = 300.0, duration = 200.0 }",
        &[
            "crowd.replay",
            "lies outside the recording crowds_zara01.txt",
            "0–360.4 s",
        ],
    );
    rejected(
        &d,
        "{ file = \"DATA/crowds_zara01.txt\", t0 = -1.0 }",
        &["lies outside the recording"],
    );
    rejected(
        &d,
        "{ file = \"DATA/nowhere/crowds_zara01.txt\" }",
        &["crowd.replay.file", "cannot read the recording"],
    );
    let altered = d.join("students003.txt");
    let mut bytes = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/recorded_crowds/ucy/students003.txt"),
    )
    .unwrap();
    bytes.truncate(bytes.len() - 40);
    std::fs::write(&altered, bytes).unwrap();
    rejected(
        &d,
        &format!("{{ file = \"{}\" }}", altered.display()),
        &["students003.txt: SHA-256 is", "altered"],
    );
    rejected(
        &d,
        "{ file = \"DATA/crowds_zara01.txt\", distance = [2.0, 1.0] }",
        &["crowd.replay.distance"],
    );
    rejected(
        &d,
        "{ file = \"DATA/crowds_zara01.txt\", speed = 1.0 }",
        &["unknown field `speed`"],
    );
}

#[test]
fn eval_record_and_inspect_run_on_a_replay() {
    let d = fresh_dir("replay", "cli");
    let sc = shipped_scenario("real_crowds/zara02.toml");
    let out = throng(&[
        "eval",
        "--policy",
        "orca",
        "--scenario",
        &sc,
        "--seeds",
        "9",
        "--episodes",
        "5",
        "--out",
        d.join("eval").to_str().unwrap(),
    ]);
    common::cli::assert_ok(&out);
    let episodes = std::fs::read_to_string(d.join("eval/episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 6, "{episodes}");
    // the local density is the last column, and a replay's robot meets people
    let header = episodes.lines().next().unwrap();
    assert!(header.ends_with(",local_density"), "{header}");
    let densities: Vec<f64> = episodes
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        densities.iter().all(|d| d.is_finite() && *d >= 0.0),
        "{episodes}"
    );
    assert!(densities.iter().any(|d| *d > 0.0), "{episodes}");
    let out = throng(&[
        "record",
        "--policy",
        "orca",
        "--scenario",
        &sc,
        "--seed",
        "9",
        "--episode",
        "1",
        "--out",
        d.join("r.rrd").to_str().unwrap(),
    ]);
    common::cli::assert_ok(&out);
    assert!(std::fs::metadata(d.join("r.rrd")).unwrap().len() > 1000);
    // the recorded paths ahead: one faint strip per recorded pedestrian in the scene, from
    // where it is (non-reactive: its body) along its track, a point per 0.4 s up to 4 s
    let rrd = common::rrd::read(&d.join("r.rrd"));
    let strips = rrd.rows::<rerun::components::LineStrip2D>(
        "world/pedestrians/recorded_ahead",
        rerun::archetypes::LineStrips2D::descriptor_strips().component,
    );
    let bodies = rrd.rows::<rerun::components::Position2D>(
        "world/pedestrians/bodies",
        rerun::archetypes::Points2D::descriptor_positions().component,
    );
    assert!(strips.len() > 10, "{} steps with paths ahead", strips.len());
    let mut longest = 0;
    for (step, row) in &strips {
        let at = &bodies[step];
        for strip in row {
            let pts = &strip.0;
            assert!(
                !pts.is_empty() && pts.len() <= 12,
                "step {step}: {}",
                pts.len()
            );
            longest = longest.max(pts.len());
            let start = glam::Vec2::from(pts[0].0);
            assert!(
                at.iter()
                    .any(|b| glam::Vec2::from(b.0.0).distance(start) < 1e-6),
                "step {step}: a path ahead starts at no pedestrian"
            );
        }
        let present = at.iter().filter(|b| b.0.0[0] < 100.0).count();
        assert_eq!(row.len(), present, "step {step}");
    }
    assert!(longest >= 10, "{longest}");
    let out = throng(&[
        "inspect",
        "--policy",
        "sfm",
        "--scenario",
        &sc,
        "--seeds",
        "9",
        "--episodes",
        "5",
        "--recordings",
        d.join("inspect").to_str().unwrap(),
    ]);
    common::cli::assert_ok(&out);
    let rrds = std::fs::read_dir(d.join("inspect/sfm"))
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "rrd")
        })
        .count();
    assert!(rrds > 0, "SFM failed nowhere in 5 zara02 episodes?");
}

#[test]
fn bench_replay_times_the_replay_and_an_sfm_crowd_of_its_size_in_one_run() {
    let sc = shipped_scenario("real_crowds/zara01.toml");
    let out = common::cli::throng_ok(&[
        "bench",
        "replay",
        "--scenario",
        &sc,
        "--seconds",
        "0.2",
        "--json",
    ]);
    let v: serde_json::Value =
        serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{e}: {out}"));
    // zara01's slot count, as its eval rows give it
    assert_eq!(v["pedestrians"], 20, "{v}");
    assert_eq!(v["against"], "the paper's random scenario", "{v}");
    let (r, s) = (
        v["env_steps_per_s"]["replay"].as_f64().unwrap(),
        v["env_steps_per_s"]["sfm"].as_f64().unwrap(),
    );
    assert!(r > 0.0 && s > 0.0, "{v}");
    assert!(
        (v["replay_over_sfm"].as_f64().unwrap() - r / s).abs() < 1e-9 * (r / s),
        "{v}"
    );
    // bad uses: one line each, no panic
    let big = shipped_scenario("real_crowds/students001.toml");
    for (args, needle) in [
        (vec!["bench", "replay"], "needs --scenario"),
        (
            vec!["bench", "replay", "--scenario", "random"],
            "built-in scenario",
        ),
        (
            vec!["bench", "replay", "--scenario", &big],
            "give --against",
        ),
        (
            vec!["bench", "env", "--scenario", &sc, "--seconds", "0.1"],
            "cannot be resized to --densities; time it with `throng bench replay",
        ),
        (
            vec!["bench", "replay", "--scenario", &sc, "--against", &big],
            "is a replay",
        ),
        (
            vec!["bench", "replay", "--scenario", &sc, "--seconds", "0"],
            "--seconds",
        ),
    ] {
        assert_one_line(&throng(&args), &[needle]);
    }
    let plaza = shipped_scenario("plaza_64.toml");
    let out = common::cli::throng_ok(&[
        "bench",
        "replay",
        "--scenario",
        &big,
        "--against",
        &plaza,
        "--seconds",
        "0.1",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["pedestrians"], 75, "{v}");
    assert!(
        v["against"]
            .as_str()
            .unwrap()
            .ends_with("plaza_64.toml resized to 75"),
        "{v}"
    );
}

#[test]
fn the_task_density_is_the_same_for_every_agent_and_the_robot_path_density_is_not() {
    use throng::eval::{Baseline, BaselineSpec};
    // ORCA and SFM on the same reactive cell: their robots go different ways (and the
    // hand-over moves different people), the recording in the task's corridor does not
    let path = shipped_scenario("real_crowds/reactive/students003.toml");
    let file = Arc::new(load_scenario_file(Path::new(&path)).unwrap());
    let run = |b: Baseline| {
        let mut e = CrowdEnv::new(EnvConfig::from_file(file.clone()), 9).unwrap();
        throng::eval::sweep::run_episodes(&BaselineSpec::new(b), &mut e, 6, |_| None, &|| {})
    };
    let (orca, sfm) = (run(Baseline::Orca), run(Baseline::Sfm));
    for (a, b) in orca.iter().zip(&sfm) {
        assert_eq!(a.task_density, b.task_density, "episode {}", a.episode);
        assert!(a.task_density > 0.0, "students003 is dense: {a:?}");
    }
    assert!(
        orca.iter()
            .zip(&sfm)
            .any(|(a, b)| a.local_density != b.local_density),
        "the robot-path density depends on the robot"
    );
}
