//! A new user's first hour: what the docs tell them to run runs, a results folder is not
//! replaced by another run without a word, each table says what protocol it ran under, and the
//! errors name what is wrong (docs/evaluation.md, docs/training.md).

mod common;

use common::cli::{assert_one_line, fresh_dir, stderr, throng, throng_ok, train};
use std::path::Path;

const SMALL: [&str; 6] = ["--densities", "11", "--seeds", "42", "--episodes", "2"];

fn eval_args<'a>(extra: &[&'a str], out: &'a str) -> Vec<&'a str> {
    let mut a = vec!["eval"];
    a.extend_from_slice(extra);
    a.extend_from_slice(&SMALL);
    a.extend_from_slice(&["--out", out]);
    a
}

#[test]
fn a_folder_of_seed_checkpoints_runs_each_seed_on_its_own_layout_seed() {
    let dir = fresh_dir("first-hour", "seeds");
    let out = dir.join("set");
    let out_s = out.to_str().unwrap();
    let root = env!("CARGO_MANIFEST_DIR");
    let set = format!("{root}/assets/policies/pss_social");
    throng_ok(&[
        "eval",
        "--policy",
        &set,
        "--densities",
        "11",
        "--seeds",
        "9,42",
        "--episodes",
        "2",
        "--out",
        out_s,
    ]);
    let per_seed = std::fs::read_to_string(out.join("per_seed.csv")).unwrap();
    // the set evaluated on seed 42 is seed_42's model: the same rows as that folder alone
    let one = dir.join("one");
    throng_ok(&[
        "eval",
        "--policy",
        &format!("{set}/seed_42"),
        "--densities",
        "11",
        "--seeds",
        "42",
        "--episodes",
        "2",
        "--out",
        one.to_str().unwrap(),
    ]);
    let alone = std::fs::read_to_string(one.join("per_seed.csv")).unwrap();
    let row42 = |csv: &str| {
        csv.lines()
            .find(|l| l.contains(",42,"))
            .map(str::to_string)
            .unwrap()
    };
    assert_eq!(row42(&per_seed), row42(&alone));
    assert!(per_seed.lines().any(|l| l.contains(",9,")), "{per_seed}");
    // a seed the set has no model for is refused before any work, naming the seeds it has
    let e = throng(&[
        "eval",
        "--policy",
        &set,
        "--seeds",
        "7",
        "--episodes",
        "1",
        "--out",
        out_s,
    ]);
    assert_one_line(&e, &["not for seed 7", "9,10,42,123,456"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn another_runs_results_folder_is_refused_without_force() {
    let dir = fresh_dir("first-hour", "force");
    let out = dir.join("r");
    let out_s = out.to_str().unwrap();
    throng_ok(&eval_args(&["--policy", "orca"], out_s));
    // the same command again replaces its own results
    throng_ok(&eval_args(&["--policy", "orca"], out_s));
    let e = throng(&eval_args(&["--policy", "sfm"], out_s));
    assert_one_line(
        &e,
        &["holds the results of another run", "--force", "policy orca"],
    );
    let mut forced = eval_args(&["--policy", "sfm"], out_s);
    forced.push("--force");
    throng_ok(&forced);
    let per_seed = std::fs::read_to_string(out.join("per_seed.csv")).unwrap();
    assert!(
        per_seed.contains("SFM") && !per_seed.contains("ORCA"),
        "{per_seed}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn tables_say_their_protocol_and_the_paper_is_compared_only_under_its_own() {
    let dir = fresh_dir("first-hour", "protocol");
    let paper = dir.join("paper");
    let stdout = throng_ok(&eval_args(&["--policy", "orca"], paper.to_str().unwrap()));
    assert!(stdout.contains("beside the paper"), "{stdout}");
    assert!(stdout.starts_with("Protocol: scenario random"), "{stdout}");
    assert!(
        stdout.contains("mean ± sample std"),
        "the ± has a legend: {stdout}"
    );
    let summary = std::fs::read_to_string(paper.join("summary.md")).unwrap();
    assert!(
        summary.contains("scenario random, holonomic base, crowd the paper's SFM, K-cap 16")
            && summary.contains("(the paper's protocol)"),
        "{summary}"
    );
    for (name, extra) in [
        ("unicycle", ["--kinematics", "unicycle"]),
        ("crowd", ["--crowd", "assets/crowds/ucy_sfm.toml"]),
    ] {
        let out = dir.join(name);
        let mut args = eval_args(&["--policy", "orca"], out.to_str().unwrap());
        args.extend_from_slice(&extra);
        let stdout = String::from_utf8_lossy(
            &std::process::Command::new(env!("CARGO_BIN_EXE_throng"))
                .args(&args)
                .current_dir(env!("CARGO_MANIFEST_DIR"))
                .output()
                .unwrap()
                .stdout,
        )
        .into_owned();
        assert!(!stdout.contains("beside the paper"), "{name}: {stdout}");
        let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
        assert!(
            summary.contains("(not the paper's protocol)"),
            "{name}: {summary}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_budget_below_one_update_is_said_before_training() {
    let dir = fresh_dir("first-hour", "budget");
    let run = dir.join("run");
    let cfg = format!(
        "{}/assets/configs/pss_social.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let small = ["--timesteps", "1000", "--n-envs", "2"];
    let out = train(Path::new(&cfg), &run, 1, &small);
    assert!(out.status.success(), "{}", stderr(&out));
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains(
            "1000 transitions is less than one update of 4096 (2 envs × 2048 steps); training 1 update"
        ),
        "{stdout}"
    );
    // piped, the bar gives way to a line per update
    assert!(stdout.contains("update 1 | 4096 steps"), "{stdout}");
    // resuming the finished run says there is nothing left, instead of heading for 12 M
    let again = train(
        Path::new(&cfg),
        &run,
        1,
        &[&small[..], &["--resume"]].concat(),
    );
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(
        said.contains("the run is at 4096 transitions, already --timesteps (1000)"),
        "{said}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn errors_name_the_missing_path() {
    let e = throng(&["eval", "--policy", "runs/no/such/best", "--episodes", "1"]);
    assert_one_line(&e, &["runs/no/such/best: no such file or folder"]);
    let e = throng(&[
        "realism",
        "--model",
        "cv",
        "--scenes",
        "eth",
        "--biwi-dir",
        "/no/such/biwi",
        "--out",
        "/tmp/throng-first-hour-never",
    ]);
    assert_one_line(&e, &["/no/such/biwi is not a folder", "biwi_eth.txt"]);
    assert!(!stderr(&e).contains("os error"), "{}", stderr(&e));
}

#[test]
fn help_names_scenario_files_and_the_density_range() {
    let help = throng_ok(&["eval", "--help"]);
    assert!(help.contains("scenario file"), "{help}");
    assert!(help.contains("0..=24"), "{help}");
    let help = throng_ok(&["record", "--help"]);
    assert!(
        help.contains("scenario file") && help.contains("0..=24"),
        "{help}"
    );
}

/// zara02 with its shop-front outlines, the recording named by its absolute path, plus `extra`.
fn zara02_with(extra: &str) -> (std::path::PathBuf, String) {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!(
        "{root}/assets/scenarios/real_crowds/outlined/zara02.toml"
    ))
    .unwrap()
    .replace(
        "../../../recorded_crowds/",
        &format!("{root}/assets/recorded_crowds/"),
    );
    let dir = fresh_dir("first-hour", &format!("zara02-{}", extra.len()));
    let path = dir.join("zara02.toml");
    std::fs::write(&path, format!("{text}\n{extra}")).unwrap();
    (path, text)
}

#[test]
fn an_obstacle_over_a_recorded_walkway_is_warned_about() {
    use throng::sim::scenario_files::{load_scenario_file, walkway_warning};
    let (shipped, _) = zara02_with("");
    let file = load_scenario_file(&shipped).unwrap();
    assert_eq!(
        walkway_warning(&file),
        None,
        "the shipped outlines stay off the walkway"
    );
    // a pillar in the middle of the walked pavement
    let (pillar, _) =
        zara02_with("[[obstacle]]\nkind = \"circle\"\ncenter = [0.0, 0.0]\nradius = 0.6\n");
    let file = load_scenario_file(&pillar).unwrap();
    let w = walkway_warning(&file).expect("a warning");
    assert!(
        w.contains("obstacle 3 ([[obstacle]] number 4)") && w.contains("walk through it"),
        "{w}"
    );
    // and the command line prints it, once, and goes on
    let out = throng(&[
        "eval",
        "--policy",
        "orca",
        "--scenario",
        pillar.to_str().unwrap(),
        "--seeds",
        "42",
        "--episodes",
        "1",
        "--out",
        pillar.with_extension("out").to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stderr(&out).contains("walk through it"), "{}", stderr(&out));
}

#[test]
fn a_box_over_the_arena_is_named_when_no_robot_task_fits() {
    let (boxed, _) = zara02_with(
        "[[obstacle]]\nkind = \"polyline\"\nclosed = true\npoints = [[-4.2, -3.8], [4.2, -3.8], [4.2, 3.8], [-4.2, 3.8]]\n",
    );
    let e = throng(&[
        "eval",
        "--policy",
        "orca",
        "--scenario",
        boxed.to_str().unwrap(),
        "--episodes",
        "1",
    ]);
    assert_one_line(
        &e,
        &[
            "no free robot start",
            "[[obstacle]] number 4",
            "% of the arena",
        ],
    );
}
