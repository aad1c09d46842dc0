//! Shared test helpers: the one place that finds reference data.
#![allow(dead_code)] // each test file uses a different subset

pub mod cli;
pub mod fuzz_rng;
pub mod metrics;
pub mod rrd;
pub mod train;

use std::io::Write;
use std::path::PathBuf;

/// A file copied into `tests/data/` (measurements and published numbers, shipped with the repo).
pub fn data_path(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name);
    assert!(p.exists(), "missing test data file {}", p.display());
    p
}

/// Parsed `tests/data/reference-traces.json`.
pub fn golden() -> serde_json::Value {
    let text =
        std::fs::read_to_string(data_path("reference-traces.json")).expect("read golden traces");
    serde_json::from_str(&text).expect("parse golden traces")
}

/// `../shared/reference` (or `$THRONG_REFERENCE`), for data that may not be redistributed.
/// Returns `None` with a message when absent, unless `THRONG_REQUIRE_REFERENCE=1`, which makes a
/// missing directory a failure (CI sets it, so CI can never pass by skipping).
pub fn reference_dir(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("THRONG_REFERENCE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/reference"));
    if dir.join("checkpoints").is_dir() && dir.join("results").is_dir() {
        return Some(dir);
    }
    if std::env::var("THRONG_REQUIRE_REFERENCE").as_deref() == Ok("1") {
        panic!(
            "{test}: reference data not found at {} and THRONG_REQUIRE_REFERENCE=1",
            dir.display()
        );
    }
    // NOTE: the test harness captures `eprintln!` and shows it only for failing tests, so a
    // skip would pass unseen; a direct write to the stderr handle is not captured, and lands in
    // `cargo test`'s output next to the test's `ok`.
    let _ = writeln!(
        std::io::stderr(),
        "SKIPPED {test}: reference data not found at {} (it passes without checking anything; \
         THRONG_REQUIRE_REFERENCE=1 makes this a failure)",
        dir.display()
    );
    None
}
