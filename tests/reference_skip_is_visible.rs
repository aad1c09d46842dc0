//! A test that skips for want of `../shared/reference` says so in `cargo test`'s own output,
//! where a user sees it, not only in the captured output of a passing test (which is dropped).

mod common;

use std::process::Command;

const CHILD: &str = "THRONG_SKIP_PROBE_CHILD";

#[test]
fn a_skipped_reference_test_is_reported_past_the_capture() {
    if std::env::var_os(CHILD).is_some() {
        // the child run: no reference data here
        assert!(common::reference_dir("probe_of_a_skip").is_none());
        return;
    }
    // This test binary again, as `cargo test` runs it: output captured, one test.
    let out = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "a_skipped_reference_test_is_reported_past_the_capture",
        ])
        .env(CHILD, "1")
        .env("THRONG_REFERENCE", "/nonexistent/throng-reference")
        .env_remove("THRONG_REQUIRE_REFERENCE")
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "{text}");
    assert!(
        text.contains("SKIPPED probe_of_a_skip: reference data not found at /nonexistent"),
        "the skip is not in the output a user sees:\n{text}"
    );
}
