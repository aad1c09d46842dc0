//! A `throng train` killed with SIGKILL between two periodic checkpoints, then resumed, leaves
//! the `metrics.csv` an uninterrupted run leaves: one row per update, the same numbers (timings
//! aside); and `--resume` keeps when `best/` was written.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// 4 envs × 64 steps = 256 transitions per update; a periodic checkpoint every 6 updates.
const CONFIG: &str = "name = \"Tiny\"\n[ppo]\nn_envs = 4\nn_steps = 64\nbatch_size = 64\nn_epochs = 1\n\
     [train]\ntotal_timesteps = 6144\ncheckpoint_every = 1536\nn_slots = 4\nmin_active = 2\nmax_active = 4\n";
const UPDATES: usize = 24;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("throng-kill-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::write(d.join("tiny.toml"), CONFIG).unwrap();
    d
}

fn train(d: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_throng"));
    c.args(["train", "--seed", "7", "--config"])
        .arg(d.join("tiny.toml"))
        .arg("--out")
        .arg(d.join("run"))
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

fn run_to_end(d: &Path, extra: &[&str]) -> String {
    let out = train(d, extra).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Updates in `periodic/trainer.toml`, if it is there.
fn periodic_updates(d: &Path) -> Option<usize> {
    let text = std::fs::read_to_string(d.join("run/periodic/trainer.toml")).ok()?;
    let v: toml::Value = toml::from_str(&text).ok()?;
    v.get("updates")?.as_integer().map(|u| u as usize)
}

fn metrics_rows(d: &Path) -> usize {
    std::fs::read_to_string(d.join("run/metrics.csv"))
        .map(|t| t.lines().count().saturating_sub(1))
        .unwrap_or(0)
}

/// The metrics without the timing columns (fps, rollout_s, update_s).
fn metrics_without_timings(d: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(d.join("run/metrics.csv")).unwrap();
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !(2..=4).contains(i))
                .map(|(_, f)| f.to_string())
                .collect()
        })
        .collect()
}

/// Starts a run and kills it (SIGKILL) once it has written rows past its first periodic
/// checkpoint; returns the checkpoint's update and the rows written.
fn killed_between_checkpoints(d: &Path) -> Option<(usize, usize)> {
    let mut child = train(d, &[]).spawn().unwrap();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(60) {
        if let Some(u) = periodic_updates(d)
            && metrics_rows(d) >= u + 2
        {
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    let _ = child.kill(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    let (u, rows) = (periodic_updates(d)?, metrics_rows(d));
    (!status.success() && rows > u && u < UPDATES).then_some((u, rows))
}

#[test]
fn a_run_killed_between_checkpoints_resumes_with_one_row_per_update() {
    let whole = dir("whole");
    run_to_end(&whole, &[]);
    assert_eq!(metrics_rows(&whole), UPDATES);

    // The race between polling and the kill rarely lands on a checkpoint; then try again.
    let killed = dir("killed");
    let (at, rows) = (0..5)
        .find_map(|_| {
            let _ = std::fs::remove_dir_all(killed.join("run"));
            killed_between_checkpoints(&killed)
        })
        .expect("a run killed between two periodic checkpoints");
    assert!(rows > at, "{rows} rows written, checkpoint at update {at}");
    run_to_end(&killed, &["--resume"]);

    let (got, want) = (
        metrics_without_timings(&killed),
        metrics_without_timings(&whole),
    );
    let updates: Vec<&str> = got[1..].iter().map(|r| r[0].as_str()).collect();
    let expected: Vec<String> = (1..=UPDATES).map(|u| u.to_string()).collect();
    assert_eq!(
        updates, expected,
        "killed after {rows} rows, checkpoint at update {at}"
    );
    assert_eq!(
        got, want,
        "resumed metrics differ from the uninterrupted run's"
    );
    // the rewrite went through a temp file, renamed into place
    assert!(!std::fs::read_dir(killed.join("run")).unwrap().any(|e| {
        e.unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".metrics.csv.tmp")
    }));
    let _ = std::fs::remove_dir_all(&whole);
    let _ = std::fs::remove_dir_all(&killed);
}

#[test]
fn resume_keeps_when_best_was_written() {
    let d = dir("best");
    std::fs::write(
        d.join("tiny.toml"),
        CONFIG.replace("total_timesteps = 6144", "total_timesteps = 512"),
    )
    .unwrap();
    run_to_end(&d, &[]);
    // As if `best/` had been written at 256 steps with a rolling safe success of 0.5.
    let path = d.join("run/periodic/trainer.toml");
    let mut state: toml::Table = toml::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    state.insert("best_score".into(), toml::Value::Float(0.5));
    state.insert("best_at".into(), toml::Value::Integer(256));
    std::fs::write(&path, toml::to_string(&state).unwrap()).unwrap();
    let stdout = run_to_end(&d, &["--resume"]);
    assert!(
        stdout.contains("best rolling safe success 0.500 at 256 steps"),
        "{stdout}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
