//! `throng reproduce --plan --slurm` and `--submit`, without a cluster: `sinfo` and `sbatch`
//! are stand-ins on PATH (or absent), so the folder, the script and every bad input are checked
//! anywhere. The real cluster runs in tools/slurm/test.sh.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("throng-slurm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A PATH folder holding only the named stand-ins.
fn fake_bin(dir: &Path, scripts: &[(&str, &str)]) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    for (name, body) in scripts {
        let p = bin.join(name);
        std::fs::write(&p, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    bin
}

fn throng(path: &Path, args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_throng"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("PATH", path)
        .output()
        .expect("run throng");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn one_line_error(err: &str, needle: &str) {
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(err.contains(needle), "'{needle}' not in: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

const SINFO: &str = "printf 'debug\\nlong\\n'";

fn plan(path: &Path, runs: &Path, extra: &[&str]) -> (bool, String, String) {
    let mut args = vec![
        "reproduce",
        "--plan",
        "--slurm",
        "--seeds",
        "42",
        "--timesteps",
        "8192",
        "--n-envs",
        "2",
        "--runs",
        runs.to_str().unwrap(),
    ];
    args.extend(extra);
    throng(path, &args)
}

#[test]
fn the_plan_folder_holds_the_job_list_and_an_array_script_over_it() {
    let d = tmp("write");
    let bin = fake_bin(&d, &[("sinfo", SINFO)]);
    let runs = d.join("runs");
    let (ok, out, err) = plan(
        &bin,
        &runs,
        &["--partition", "long", "--time", "02:00:00", "--cpus", "3"],
    );
    assert!(ok, "{err}");
    assert!(
        out.contains("submit with: throng reproduce --submit"),
        "{out}"
    );
    let jobs = std::fs::read_to_string(runs.join("jobs.txt")).unwrap();
    let lines: Vec<&str> = jobs.lines().collect();
    assert_eq!(lines.len(), 6, "{jobs}");
    let configs = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/configs");
    assert_eq!(
        lines[3],
        format!(
            "throng train --config {}/lstm_rl.toml --seed 42 --out {}/lstm_rl/seed_42 --timesteps 8192 --n-envs 2",
            configs.display(),
            runs.display()
        )
    );
    let script = std::fs::read_to_string(runs.join("train.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=1-6",
        "#SBATCH --partition=long",
        "#SBATCH --time=02:00:00",
        "#SBATCH --cpus-per-task=3",
        "#SBATCH --requeue",
        "#SBATCH --signal=B:USR1@300",
    ] {
        assert!(
            script.lines().any(|l| l == line),
            "no '{line}' in:\n{script}"
        );
    }
    assert!(runs.join("slurm").is_dir(), "SLURM's log folder");
    // the same plan again: the folder now holds it
    let (ok, _, err) = plan(&bin, &runs, &[]);
    assert!(!ok);
    one_line_error(&err, "already holds files");
    // an empty folder is taken
    let empty = d.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let (ok, _, err) = plan(&bin, &empty, &[]);
    assert!(ok, "{err}");
    assert!(empty.join("jobs.txt").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_plans_get_one_error_and_write_nothing() {
    let d = tmp("bad");
    let bin = fake_bin(&d, &[("sinfo", SINFO)]);
    let taken = d.join("taken");
    std::fs::create_dir_all(&taken).unwrap();
    std::fs::write(taken.join("notes.txt"), "mine").unwrap();
    let (ok, _, err) = plan(&bin, &taken, &[]);
    assert!(!ok);
    one_line_error(
        &err,
        "already holds files (e.g. 'notes.txt'); write the plan to a new or empty folder",
    );
    assert_eq!(
        std::fs::read_dir(&taken).unwrap().count(),
        1,
        "nothing added"
    );

    let runs = d.join("runs");
    for (extra, needle) in [
        (
            &["--partition", "gpu"][..],
            "--partition gpu: no such partition on this cluster (sinfo lists debug, long); pass one of them",
        ),
        (&["--partition", "a;b"][..], "is not a partition name"),
        (&["--time", "4h"][..], "--time 4h: not [D-]HH:MM:SS"),
        (&["--time", "00:09:59"][..], "at least --time 00:10:00"),
        (&["--cpus", "0"][..], "--cpus 0"),
    ] {
        let (ok, _, err) = plan(&bin, &runs, extra);
        assert!(!ok, "{extra:?}");
        one_line_error(&err, needle);
        assert!(!runs.exists(), "{extra:?} wrote {}", runs.display());
    }
    let (ok, _, err) = plan(&bin, &d.join("two words"), &[]);
    assert!(!ok);
    one_line_error(&err, "the path holds a blank");
    let (ok, _, err) = throng(
        &bin,
        &["reproduce", "--slurm", "--runs", runs.to_str().unwrap()],
    );
    assert!(!ok);
    one_line_error(&err, "--plan");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn without_sinfo_the_partition_is_written_unchecked_and_said_so() {
    let d = tmp("nosinfo");
    let bin = fake_bin(&d, &[]);
    let runs = d.join("runs");
    let (ok, _, err) = plan(&bin, &runs, &["--partition", "gpu"]);
    assert!(ok, "{err}");
    assert!(
        err.contains("note: --partition gpu not checked: sinfo is not on PATH here; sbatch checks it when the plan is submitted"),
        "{err}"
    );
    let script = std::fs::read_to_string(runs.join("train.sbatch")).unwrap();
    assert!(script.contains("#SBATCH --partition=gpu\n"));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn submit_checks_every_line_before_sbatch_and_sizes_the_array_to_them() {
    let d = tmp("submit");
    let log = d.join("sbatch.args");
    let bin = fake_bin(
        &d,
        &[
            ("sinfo", SINFO),
            (
                "sbatch",
                &format!("echo \"$@\" > '{}'\necho 77", log.display()),
            ),
        ],
    );
    let runs = d.join("runs");
    assert!(plan(&bin, &runs, &[]).0);
    let dir = runs.to_str().unwrap();
    let jobs = runs.join("jobs.txt");
    let good = std::fs::read_to_string(&jobs).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    for (broken, needle) in [
        (
            format!(
                "{}\n{}\n",
                lines[0],
                lines[1].replace(" --seed 42", " --seed")
            ),
            "jobs.txt line 2: ",
        ),
        (
            format!("{}\n\n{}\n", lines[0], lines[1]),
            "jobs.txt line 2 is empty; delete it",
        ),
        (
            format!("{}\nthrong trian --seed 4\n", lines[0]),
            "jobs.txt line 2 does not start with 'throng train'",
        ),
        (
            format!("{}\n{}\n", lines[0], lines[0]),
            "jobs.txt lines 1 and 2 both write to",
        ),
        (
            format!("{}\n{} --resume\n", lines[0], lines[1]),
            "jobs.txt line 2 has --resume",
        ),
    ] {
        std::fs::write(&jobs, &broken).unwrap();
        let (ok, _, err) = throng(&bin, &["reproduce", "--submit", dir]);
        assert!(!ok, "{broken}");
        one_line_error(&err, needle);
        assert!(!log.exists(), "sbatch ran on a broken list: {err}");
    }
    // three lines left of six: the array follows the list
    std::fs::write(&jobs, lines[..3].join("\n") + "\n").unwrap();
    let (ok, out, err) = throng(&bin, &["reproduce", "--submit", dir]);
    assert!(ok, "{err}");
    assert!(out.starts_with("submitted job 77: 3 tasks"), "{out}");
    assert_eq!(
        std::fs::read_to_string(&log).unwrap().trim(),
        format!(
            "--parsable --array=1-3 {}",
            runs.join("train.sbatch").display()
        )
    );
    let (ok, _, err) = throng(&bin, &["reproduce", "--submit", d.to_str().unwrap()]);
    assert!(!ok);
    one_line_error(&err, "no jobs.txt and train.sbatch there");
    let no_sbatch = fake_bin(&d.join("none"), &[]);
    let (ok, _, err) = throng(&no_sbatch, &["reproduce", "--submit", dir]);
    assert!(!ok);
    one_line_error(&err, "sbatch not found");
    let _ = std::fs::remove_dir_all(&d);
}
