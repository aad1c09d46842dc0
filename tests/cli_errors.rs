//! Bad input gets one clear error line and a non-zero exit, never a panic.

use std::process::Command;

fn throng(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_throng"))
        .args(args)
        .output()
        .expect("run throng");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bench_rejects_a_density_beyond_the_slots() {
    let (ok, _, err) = throng(&["bench", "env", "--densities", "25", "--seconds", "0.01"]);
    assert!(!ok);
    assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    assert!(
        err.contains("25 pedestrians exceed the observation's 24 slots"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bench_json_has_the_tracked_keys() {
    let (ok, out, err) = throng(&[
        "bench",
        "env",
        "--json",
        "--seconds",
        "0.05",
        "--densities",
        "11",
        "--n-envs",
        "4",
    ]);
    assert!(ok, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    assert!(
        v["env_steps_per_s"]["single_thread"]["11"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    assert!(v["env_steps_per_s"]["vec4"]["11"].as_f64().unwrap() > 0.0);
}
