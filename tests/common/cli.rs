//! Running the `throng` binary from a test, and the folders and shipped files tests hand it.

use std::path::PathBuf;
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

/// A file of `assets/scenarios/`, as an absolute path.
pub fn shipped_scenario(name: &str) -> String {
    format!("{}/assets/scenarios/{name}", env!("CARGO_MANIFEST_DIR"))
}
