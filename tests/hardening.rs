//! Hardening, round 2: the inputs added since the last round (realism and calibrate flags, crowd
//! sets, kinematics, replays, SLURM job lists, training configs) never hang, panic, accept
//! garbage or write outside their folder. Each case is a class of bad input with the one line
//! it must get; every case is run, and a case that hangs fails by the harness's timeout.

mod common;

use common::cli::{assert_one_line, fresh_dir, small_run_config, stderr, throng, train};
use std::path::Path;

/// Runs `args` and expects one error line holding every needle.
fn refused(args: &[&str], needles: &[&str]) {
    let out = throng(args);
    assert_one_line(&out, needles);
}

#[test]
fn numeric_flags_are_bounded_where_the_arithmetic_stays_finite() {
    let out = fresh_dir("hardening", "numeric");
    let out = out.to_str().unwrap();
    for (flags, needle) in [
        (
            vec!["--scale=1e38"],
            "--scale 100000000000000000000000000000000000000",
        ),
        (vec!["--scale=1e308"], "scene units per metre"),
        (vec!["--scale=NaN"], "--scale NaN"),
        (vec!["--scale=-0.5"], "must lie in [0.01, 100]"),
        (vec!["--collision-distance=inf"], "--collision-distance inf"),
    ] {
        let mut args = vec![
            "realism", "--model", "sfm", "--scenes", "zara1", "--out", out,
        ];
        args.extend(flags.iter().copied());
        refused(&args, &[needle]);
        let mut args = vec![
            "calibrate",
            "--model",
            "sfm",
            "--scenes",
            "zara1,zara2",
            "--out",
            out,
        ];
        args.extend(flags.iter().copied());
        refused(&args, &[needle]);
    }
}

#[test]
fn count_flags_are_bounded_before_any_allocation() {
    let out = fresh_dir("hardening", "counts");
    let out = out.to_str().unwrap();
    for (flag, value) in [
        ("--population", "1000000000"),
        ("--population", "18446744073709551615"),
        ("--population", "1"),
        ("--generations", "0"),
        ("--generations", "18446744073709551615"),
        ("--stride", "0"),
        ("--stride", "18446744073709551615"),
    ] {
        refused(
            &[
                "calibrate",
                "--model",
                "sfm",
                "--scenes",
                "zara1,zara2",
                flag,
                value,
                "--out",
                out,
            ],
            &["--population 2..=1024"],
        );
    }
}

#[test]
fn a_repeated_scene_is_refused() {
    let out = fresh_dir("hardening", "repeat");
    let out = out.to_str().unwrap();
    refused(
        &[
            "calibrate",
            "--model",
            "sfm",
            "--scenes",
            "zara1,zara2,zara1",
            "--out",
            out,
        ],
        &["scene zara1 is named twice"],
    );
    refused(
        &[
            "realism", "--model", "cv", "--scenes", "univ,all", "--out", out,
        ],
        &["named twice"],
    );
}

#[test]
fn a_ship_name_is_a_plain_file_stem_checked_first() {
    let dir = fresh_dir("hardening", "ship");
    let out = dir.join("out");
    for (name, needle) in [
        ("a/b", "a file stem"),
        ("../escaped", "a file stem"),
        ("", "a file stem"),
        (".hidden", "a file stem"),
        (
            "sfm_without_uni_examples",
            "leave-one-out fit without uni_examples",
        ),
    ] {
        refused(
            &[
                "calibrate",
                "--model",
                "sfm",
                "--scenes",
                "uni_examples,crowds_zara03",
                "--ship-on",
                "uni_examples,crowds_zara03",
                "--ship-name",
                name,
                "--generations",
                "1",
                "--population",
                "2",
                "--out",
                out.to_str().unwrap(),
            ],
            &[needle],
        );
        // checked before anything is written
        assert!(!out.exists(), "{name}: --out was made");
    }
    assert!(!dir.join("escaped.toml").exists());
}

#[test]
fn values_with_a_newline_stay_on_one_line() {
    let out = fresh_dir("hardening", "newline");
    let out = out.to_str().unwrap();
    refused(
        &[
            "realism",
            "--model",
            "cv",
            "--scenes",
            "zara1\nzara9",
            "--out",
            out,
        ],
        &["unknown scene 'zara1\\nzara9'"],
    );
    refused(
        &[
            "realism", "--model", "sf\nm", "--scenes", "zara1", "--out", out,
        ],
        &["sf\\nm"],
    );
    refused(
        &[
            "reproduce",
            "--plan",
            "--slurm",
            "--time",
            "01:00:00\nx",
            "--runs",
            out,
        ],
        &["not [D-]HH:MM:SS"],
    );
    refused(
        &["eval", "--policy", "no/such\npolicy", "--episodes", "1"],
        &["no/such\\npolicy"],
    );
}

#[test]
fn slurm_time_and_seeds_are_refused_as_slurm_and_the_checker_would() {
    let dir = fresh_dir("hardening", "slurm");
    let runs = dir.join("runs");
    let runs = runs.to_str().unwrap();
    for t in [
        "+1:00:00",
        "+1-00:10:00",
        "18446744073709551615-00:00:00",
        "144115188075855872-00:10:00",
    ] {
        refused(
            &[
                "reproduce",
                "--plan",
                "--slurm",
                "--time",
                t,
                "--runs",
                runs,
            ],
            &["not [D-]HH:MM:SS"],
        );
    }
    refused(
        &[
            "reproduce",
            "--plan",
            "--slurm",
            "--seeds",
            "42,42",
            "--runs",
            runs,
        ],
        &["seed 42 twice"],
    );
    assert!(!Path::new(runs).exists(), "a refused plan wrote its folder");
}

/// A scenario file: the shipped zara01 replay with `edit` applied, its recording named by its
/// absolute path.
fn zara01_with(dir: &Path, edit: impl Fn(String) -> String) -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/assets/scenarios/real_crowds/zara01.toml"))
        .unwrap()
        .replace(
            "../../recorded_crowds/",
            &format!("{root}/assets/recorded_crowds/"),
        );
    let p = dir.join(format!(
        "z{}.toml",
        text.len() % 997 + edit(String::new()).len()
    ));
    std::fs::write(&p, edit(text)).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn garbage_in_files_is_an_error_not_exit_0() {
    let dir = fresh_dir("hardening", "garbage");
    let eval = |file: &str| -> Vec<String> {
        [
            "eval",
            "--policy",
            "orca",
            "--scenario",
            file,
            "--seeds",
            "42",
            "--episodes",
            "1",
            "--out",
        ]
        .iter()
        .map(|s| s.to_string())
        .chain([dir.join("o").to_str().unwrap().to_string()])
        .collect()
    };
    for (edit, needle) in [
        (
            ("distance = [1.8, 2.6]", "distance = [1.8, 2.6, \"junk\"]"),
            "crowd.replay.distance",
        ),
        (
            ("min = [-4.2, -3.5]", "min = [-4.2, -3.5, 99.0]"),
            "arena.min",
        ),
        (("scale = 0.5", "scale = 1e-308"), "crowd.replay.scale"),
        (
            (
                "[robot]",
                "[robot]\nkinematics = { model = \"holonomic\", v_max = -1.0 }",
            ),
            "takes no limits",
        ),
        (
            (
                "[robot]",
                "[robot]\nkinematics = { model = \"unicycle\", bogus = \"x\" }",
            ),
            "unknown field `bogus`",
        ),
        (
            (
                "[robot]",
                "[robot]\nkinematics = { model = \"unicycle\", v_max = 1e308 }",
            ),
            "v_max",
        ),
    ] {
        let file = zara01_with(&dir, |t| t.replacen(edit.0, edit.1, 1));
        let args = eval(&file);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        refused(&args, &[needle]);
    }
}

#[test]
fn training_configs_name_the_key_and_line_and_refuse_extreme_bases() {
    let dir = fresh_dir("hardening", "config");
    let base = small_run_config(&dir, "base.toml", "mlp", "random:1.0", 1);
    let text = std::fs::read_to_string(&base).unwrap();
    for (name, add, needles) in [
        (
            "type.toml",
            "learning_rate = \"0.5\"\n",
            vec![":3:", "learning_rate", "invalid type"],
        ),
        ("kin.toml", "", vec!["wheel_base"]),
    ] {
        let cfg = dir.join(name);
        let body = if name == "kin.toml" {
            text.replace(
                "[train]\n",
                "[train]\nkinematics = { model = \"diff_drive\", wheel_base = 5e-324 }\n",
            )
        } else {
            text.replace("[ppo]\n", &format!("[ppo]\n{add}"))
        };
        std::fs::write(&cfg, body).unwrap();
        let run = dir.join(format!("run-{name}"));
        let out = train(&cfg, &run, 1, &[]);
        assert_one_line(&out, &needles);
        assert!(!run.exists(), "{name}: a refused run left its folder");
    }
}

#[test]
fn a_non_finite_loss_is_one_error_line_naming_the_update() {
    let dir = fresh_dir("hardening", "nan");
    let base = small_run_config(&dir, "base.toml", "mlp", "random:1.0", 4);
    let text = std::fs::read_to_string(&base).unwrap();
    let cfg = dir.join("lr.toml");
    std::fs::write(
        &cfg,
        text.replace("[ppo]\n", "[ppo]\nlearning_rate = 1e30\n"),
    )
    .unwrap();
    let run = dir.join("run");
    let out = train(&cfg, &run, 1, &[]);
    assert_one_line(
        &out,
        &["gave a non-finite loss", "periodic/ keeps the last good"],
    );
    assert!(!stderr(&out).contains("panicked"));
}

#[test]
fn a_fifo_is_refused_not_read() {
    #[cfg(unix)]
    {
        let dir = fresh_dir("hardening", "fifo");
        let fifo = dir.join("crowd.toml");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        refused(
            &[
                "eval",
                "--policy",
                "orca",
                "--crowd",
                fifo.to_str().unwrap(),
                "--episodes",
                "1",
            ],
            &["not a regular file"],
        );
        let fifo_dir = dir.join("biwi");
        std::fs::create_dir_all(&fifo_dir).unwrap();
        let f = fifo_dir.join("biwi_eth.txt");
        let c = std::ffi::CString::new(f.to_str().unwrap()).unwrap();
        // SAFETY: as above.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        refused(
            &[
                "realism",
                "--model",
                "cv",
                "--scenes",
                "eth",
                "--biwi-dir",
                fifo_dir.to_str().unwrap(),
                "--out",
                dir.join("o").to_str().unwrap(),
            ],
            &["not a regular file"],
        );
    }
}

#[test]
fn a_crowd_file_type_error_names_its_line_and_key() {
    let dir = fresh_dir("hardening", "crowd");
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/assets/crowds/ucy_sfm.toml")).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        text.replacen("tau = 0.379", "tau = \"0.379", 1)
            .replacen("856\n", "856\"\n", 1),
    )
    .unwrap();
    refused(
        &[
            "eval",
            "--policy",
            "orca",
            "--crowd",
            bad.to_str().unwrap(),
            "--episodes",
            "1",
        ],
        &["line 6: key `tau`: invalid type"],
    );
    let dup = dir.join("dup.toml");
    std::fs::write(&dup, text.replacen("[sfm]\n", "[sfm]\ntau = 0.5\n", 1)).unwrap();
    refused(
        &[
            "eval",
            "--policy",
            "orca",
            "--crowd",
            dup.to_str().unwrap(),
            "--episodes",
            "1",
        ],
        &["line 7", "duplicate key"],
    );
}

/// Seeded mutations of the surfaces above, checked in-process: no panic, and every refusal one
/// line (the class stays fixed for inputs no table above lists).
mod fuzz {
    use super::common::fuzz_rng::Rng;
    use std::panic::catch_unwind;
    use throng::eval::reproduce::slurm_script::time_limit_s;
    use throng::sim::crowd_params::parse_crowd_params;
    use throng::sim::kinematics::Kinematics;
    use throng::sim::kinematics::{ACCEL_MAX, SPEED_MAX};

    const PIECES: [&str; 16] = [
        "0",
        "9",
        "-",
        ":",
        "+",
        "\n",
        "\r",
        "\t",
        "\u{a0}",
        "1e308",
        "NaN",
        "\"",
        "=",
        "[",
        "]",
        "18446744073709551615",
    ];

    fn mutate(base: &str, rng: &mut Rng) -> String {
        let mut s: Vec<char> = base.chars().collect();
        for _ in 0..1 + rng.below(4) {
            let at = rng.below(s.len() + 1);
            match rng.below(3) {
                0 if !s.is_empty() => {
                    s.remove(at.min(s.len() - 1));
                }
                1 => s
                    .splice(at..at, PIECES[rng.below(PIECES.len())].chars())
                    .for_each(drop),
                _ => s
                    .splice(at..at, [char::from(rng.below(128) as u8)])
                    .for_each(drop),
            }
        }
        s.into_iter().collect()
    }

    fn one_line(what: &str, case: usize, input: &str, e: &str) {
        let shown = throng::cli::one_line(e);
        assert_eq!(
            shown.lines().count(),
            1,
            "{what} case {case} {input:?}: {e}"
        );
    }

    #[test]
    fn time_limits_kinematics_and_crowd_files_never_panic() {
        let mut rng = Rng(37);
        let crowd = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/crowds/ucy_sfm.toml"
        ))
        .unwrap();
        let mut refused = 0;
        for case in 0..1500 {
            let t = mutate("1-12:30:00", &mut rng);
            match catch_unwind(|| time_limit_s(&t)).expect("time_limit_s panicked") {
                Ok(s) => assert!(s <= 365 * 86_400 + 86_399, "{t:?} gave {s}"),
                Err(e) => {
                    refused += 1;
                    one_line("time", case, &t, &e);
                }
            }
            let k = mutate(
                "kinematics = { model = \"unicycle\", v_max = 1.0, a_max = 5.0 }",
                &mut rng,
            );
            #[derive(serde::Deserialize)]
            #[allow(dead_code)]
            struct T {
                kinematics: Kinematics,
            }
            let parsed = catch_unwind(|| toml::from_str::<T>(&k).map(|t| t.kinematics.check()))
                .expect("kinematics panicked");
            // whatever a mutated table is taken as, its limits are in range
            if let Ok(Ok(())) = parsed
                && let Kinematics::Unicycle(u) = toml::from_str::<T>(&k).unwrap().kinematics
            {
                assert!(
                    u.v_max > 0.0 && u.v_max <= SPEED_MAX && u.a_max <= ACCEL_MAX,
                    "{k}"
                );
            }
            let c = mutate(&crowd, &mut rng);
            let p = std::path::Path::new("mutated.toml");
            if let Err(e) = catch_unwind(|| parse_crowd_params(&c, p)).expect("crowd panicked") {
                one_line("crowd", case, &c, &e.to_string());
            }
        }
        assert!(
            refused > 500,
            "the mutations should mostly be refused: {refused}"
        );
    }

    /// Protocol profiles (`--protocol`): a mutated profile is taken with its values in bounds, or
    /// refused with one line, never a panic.
    #[test]
    fn protocol_profiles_never_panic() {
        use throng::sim::protocol::{SPEED_CAP_BOUNDS, TimeLimit, parse_protocol};
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/protocols/holonomic_1p75.toml"
        ))
        .unwrap();
        let p = std::path::Path::new("mutated.toml");
        let mut rng = Rng(34);
        let mut refused = 0;
        for case in 0..1500 {
            let t = mutate(&text, &mut rng);
            match catch_unwind(|| parse_protocol(&t, p)).expect("protocol panicked") {
                Ok(profile) => {
                    let rules = profile.rules(0.5);
                    assert!(rules.goal_tolerance > 0.0 && rules.goal_tolerance.is_finite());
                    if let Some(v) = profile.speed_cap {
                        assert!(v >= SPEED_CAP_BOUNDS.0 && v <= SPEED_CAP_BOUNDS.1, "{t}");
                    }
                    if let TimeLimit::Fixed(s) | TimeLimit::Distance(s) = profile.time_limit {
                        assert!(s.is_finite() && s > 0.0, "{t}");
                    }
                    assert!(rules.max_steps(100, 2.0, 0.1) >= 1);
                }
                Err(e) => {
                    refused += 1;
                    one_line("protocol", case, &t, &e.to_string());
                }
            }
        }
        assert!(
            refused > 300,
            "the mutations should often be refused: {refused}"
        );
    }

    /// Task lists (`--tasks`): a mutated list is taken (its tasks inside the arena, their
    /// windows inside the recording) or refused with one line per bad row, never a panic.
    #[test]
    fn task_lists_never_panic() {
        use std::sync::Arc;
        use throng::env::{CrowdEnv, EnvConfig};
        use throng::sim::scenario_files::{load_scenario_file, parse_file_tasks};
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/assets/scenarios/real_crowds/zara03.toml"
        );
        let file = Arc::new(load_scenario_file(std::path::Path::new(path)).unwrap());
        let spec = file.replay.clone().unwrap();
        let mut env = CrowdEnv::new(EnvConfig::from_file(file.clone()), 42).unwrap();
        let mut text =
            String::from("recording,start_time_s,start_x,start_y,goal_x,goal_y,time_limit_s\n");
        for _ in 0..2 {
            env.reset(None);
            let t = env.replay_task().unwrap();
            let m = |q: glam::Vec2| q.as_dvec2() / spec.scale + spec.origin;
            let (a, b) = (m(t.start), m(t.goal));
            text.push_str(&format!(
                "crowds_zara03,{},{},{},{},{},{}\n",
                t.start_time,
                a.x,
                a.y,
                b.x,
                b.y,
                f64::from(t.max_steps) / 10.0
            ));
        }
        let p = std::path::Path::new("mutated.csv");
        assert!(parse_file_tasks(&file, &text, p).is_ok());
        let mut refused = 0;
        let mut rng = Rng(33);
        for case in 0..1500 {
            let t = mutate(&text, &mut rng);
            match catch_unwind(|| parse_file_tasks(&file, &t, p)).expect("task list panicked") {
                Ok(list) => {
                    assert!(!list.tasks.is_empty() && list.tasks.len() <= 6, "{t:?}");
                    for task in &list.tasks {
                        assert!(task.max_steps >= 1, "{t:?}");
                        assert!(
                            task.start_time + f64::from(task.max_steps) * 0.1
                                <= spec.recording.duration_s + 1e-6,
                            "{t:?}"
                        );
                        assert!(file.arena.contains_disc(task.start, file.robot.radius));
                        assert!(file.arena.contains_disc(task.goal, file.robot.radius));
                    }
                }
                Err(e) => {
                    refused += 1;
                    assert!(!e.lines.is_empty(), "{t:?}");
                    for line in &e.lines {
                        one_line("tasks", case, &t, line);
                        assert!(line.starts_with("mutated.csv"), "{line}");
                    }
                }
            }
        }
        assert!(
            refused > 300,
            "the mutations should often be refused: {refused}"
        );
    }

    /// The robot tables of a crowd file (`[sfm.robot] yield_share`, `[orca.robot]`), mutated:
    /// no panic, every refusal one line, and whatever is accepted is inside its bounds.
    #[test]
    fn robot_tables_of_crowd_files_never_panic() {
        use throng::sim::crowd_params::CrowdParams;
        let mut rng = Rng(41);
        let root = env!("CARGO_MANIFEST_DIR");
        let files = [
            "ucy_sfm_paper_robot_half_yield.toml",
            "ucy_orca_paper_robot.toml",
        ]
        .map(|f| std::fs::read_to_string(format!("{root}/assets/crowds/{f}")).unwrap());
        let mut refused = 0;
        for case in 0..1500 {
            let c = mutate(&files[case % 2], &mut rng);
            let p = std::path::Path::new("mutated.toml");
            match catch_unwind(|| parse_crowd_params(&c, p)).expect("crowd panicked") {
                Err(e) => {
                    refused += 1;
                    one_line("robot table", case, &c, &e.to_string());
                }
                Ok(CrowdParams::Sfm(s)) => {
                    if let Some(y) = s.robot.and_then(|r| r.yield_share) {
                        assert!((0.0..=1.0).contains(&y), "{c}");
                    }
                }
                Ok(CrowdParams::Orca(o)) => {
                    if let Some(r) = o.robot {
                        assert!((0.0..=1.0).contains(&r.responsibility), "{c}");
                        assert!((0.0..=1.0).contains(&r.clearance), "{c}");
                    }
                }
                Ok(CrowdParams::Ttc(_)) => {}
            }
        }
        assert!(
            refused > 300,
            "the mutations should often be refused: {refused}"
        );
    }

    /// The anticipatory model's crowd file (`[ttc]`), mutated: no panic, every refusal one
    /// line, and whatever is accepted is inside its bounds.
    #[test]
    fn ttc_crowd_files_never_panic() {
        use throng::sim::crowd_params::CrowdParams;
        let mut rng = Rng(35);
        let root = env!("CARGO_MANIFEST_DIR");
        let text =
            std::fs::read_to_string(format!("{root}/assets/crowds/ttc_published.toml")).unwrap();
        let mut refused = 0;
        for case in 0..1500 {
            let c = mutate(&text, &mut rng);
            let p = std::path::Path::new("mutated.toml");
            match catch_unwind(|| parse_crowd_params(&c, p)).expect("crowd panicked") {
                Err(e) => {
                    refused += 1;
                    one_line("ttc table", case, &c, &e.to_string());
                }
                Ok(params) => {
                    assert!(params.check().is_ok(), "{c}");
                    if let CrowdParams::Ttc(t) = params {
                        assert!(t.tau0 >= 0.1 && t.xi >= 0.05 && t.max_accel >= 0.1, "{c}");
                    }
                }
            }
        }
        assert!(
            refused > 300,
            "the mutations should often be refused: {refused}"
        );
    }
}
