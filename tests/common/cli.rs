//! Running the `throng` binary from a test, and the folders and shipped files tests hand it.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// `throng ARGS` with extra environment variables; the output whatever the exit status.
pub fn throng_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_throng"))
        .args(args)
        .envs(env.iter().copied())
        .output()
        .expect("run throng")
}

/// `throng ARGS`; the output whatever the exit status.
pub fn throng(args: &[&str]) -> Output {
    throng_with(args, &[])
}

/// `throng ARGS`, which must succeed; its stdout.
pub fn throng_ok(args: &[&str]) -> String {
    let out = throng(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// An empty folder of its own under the temp dir (`throng-<suite>-<pid>-<name>`).
pub fn fresh_dir(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("throng-{suite}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The four scenario files `assets/scenarios/lidar/` gives a lidar (and the lidar policy trains on).
pub const LIDAR_SCENARIOS: [&str; 4] = [
    "doorway",
    "corridor_pillars",
    "crossing_flows",
    "bottleneck_40",
];

/// A file of `assets/scenarios/`, as an absolute path.
pub fn shipped_scenario(name: &str) -> String {
    format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// What the command wrote to stderr.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The command succeeded (else its stderr is the failure).
pub fn assert_ok(out: &Output) {
    assert!(out.status.success(), "{}", stderr(out));
}

/// The command failed with one line that holds every needle, and did not panic.
pub fn assert_one_line(out: &Output, needles: &[&str]) {
    let err = stderr(out);
    assert!(!out.status.success(), "succeeded: {err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "no '{n}' in: {err}");
    }
}

/// A run config in `d/name` of 2 envs × 64 steps per update on the scenario `mix`, `updates`
/// updates, a periodic checkpoint after each.
pub fn small_run_config(d: &Path, name: &str, network: &str, mix: &str, updates: u64) -> PathBuf {
    let text = format!(
        "name = \"Lidar\"\n[ppo]\nnetwork = \"{network}\"\nn_envs = 2\nn_steps = 64\nbatch_size = 64\n\
         n_epochs = 1\n[train]\ntotal_timesteps = {}\ncheckpoint_every = 128\nscenario_mix = \"{mix}\"\n",
        128 * updates
    );
    let p = d.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

/// `throng train --seed SEED --config CFG --out RUN EXTRA…`.
pub fn train(cfg: &Path, run: &Path, seed: u64, extra: &[&str]) -> Output {
    let seed = seed.to_string();
    let mut args = vec![
        "train",
        "--seed",
        &seed,
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    throng(&args)
}

/// `throng COMMAND` of `policy` on `scenario`, one episode of layout seed 1, writing to
/// `OUT_FLAG out`.
fn one_episode(command: &str, policy: &Path, scenario: &str, out_flag: &str, out: &Path) -> Output {
    throng(&[
        command,
        "--policy",
        policy.to_str().unwrap(),
        "--scenario",
        scenario,
        "--seeds",
        "1",
        "--episodes",
        "1",
        out_flag,
        out.to_str().unwrap(),
    ])
}

/// `throng eval` of `policy` on `scenario`, one episode of layout seed 1, into `out`.
pub fn eval_one_episode(policy: &Path, scenario: &str, out: &Path) -> Output {
    one_episode("eval", policy, scenario, "--out", out)
}

/// `throng inspect` of `policy` on `scenario`, one episode of layout seed 1, its failure
/// recordings into `recordings`.
pub fn inspect_one_episode(policy: &Path, scenario: &str, recordings: &Path) -> Output {
    one_episode("inspect", policy, scenario, "--recordings", recordings)
}
