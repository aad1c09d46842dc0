//! `metrics.csv` as the training tests compare it: timings differ from run to run, the rest
//! must not.

use std::path::Path;

/// `metrics.csv` without its timing columns (fps, rollout_s, update_s), one string a row.
pub fn metrics_without_timings(p: &Path) -> Vec<String> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !(2..=4).contains(i))
                .map(|(_, c)| c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}
