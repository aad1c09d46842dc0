//! throng's interval estimates against rliable itself (`tests/data/rliable_fixture.json`, made by
//! `tools/rliable_fixture/make_fixture.py` with rliable 1.2.0): every point estimate equal to
//! rounding, and every 95 % stratified-bootstrap interval equal within the Monte-Carlo error of
//! two independent 50,000-resample runs (throng's stream is not numpy's).

use throng::eval::statistics::{
    BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, Scores, interval, iqm, mean_of_task_means,
    median_of_task_means, optimality_gap, pair_interval, probability_of_improvement,
};

mod common;

/// One of the aggregates, by name in the fixture.
type Aggregate = fn(&Scores) -> f64;

fn fixture() -> serde_json::Value {
    let text = std::fs::read_to_string(common::data_path("rliable_fixture.json"))
        .expect("read the rliable fixture");
    serde_json::from_str(&text).expect("parse the rliable fixture")
}

fn scores(v: &serde_json::Value) -> Scores {
    let rows: Vec<Vec<f64>> = serde_json::from_value(v.clone()).expect("a runs × tasks array");
    Scores::from_runs(&rows)
}

/// Resampled statistics of 5-run tasks of two-decimal rates take values on a grid (0.002 for a
/// mean of five), and with 50,000 resamples the 2.5 % and 97.5 % points of two independent runs
/// land on the same or a neighbouring value: measured, the largest difference over the fixture
/// is 0.002 (one step; the intervals are 0.03–0.4 wide). The tolerance allows two steps.
const ENDPOINT_TOLERANCE: f64 = 0.005;

#[test]
fn aggregates_and_their_intervals_match_rliable() {
    let f = fixture();
    assert_eq!(f["reps"].as_u64(), Some(BOOTSTRAP_RESAMPLES as u64));
    let stats: [(&str, Aggregate); 4] = [
        ("mean", mean_of_task_means),
        ("median", median_of_task_means),
        ("iqm", iqm),
        ("optimality_gap", |s| optimality_gap(s, 1.0)),
    ];
    let mut checked = 0;
    for (name, case) in f["aggregates"].as_object().expect("aggregates") {
        let s = scores(&f["scores"][name]);
        for (stat, fun) in stats {
            let want = &case[stat];
            let got = interval(&s, fun, BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED);
            let est = want["estimate"].as_f64().unwrap();
            assert!(
                (got.estimate - est).abs() < 1e-12,
                "{name} {stat}: {} vs rliable {est}",
                got.estimate
            );
            for (end, g) in [("low", got.low), ("high", got.high)] {
                let w = want[end].as_f64().unwrap();
                assert!(
                    (g - w).abs() <= ENDPOINT_TOLERANCE,
                    "{name} {stat} {end}: {g} vs rliable {w}"
                );
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 5 * 4, "every case and statistic of the fixture");
}

#[test]
fn probability_of_improvement_and_its_interval_match_rliable() {
    let f = fixture();
    let mut checked = 0;
    for (key, want) in f["improvement"].as_object().expect("improvement") {
        let x = scores(&f["scores"][want["x"].as_str().unwrap()]);
        let y = scores(&f["scores"][want["y"].as_str().unwrap()]);
        let got = pair_interval(
            &x,
            &y,
            probability_of_improvement,
            BOOTSTRAP_RESAMPLES,
            BOOTSTRAP_SEED,
        );
        let est = want["estimate"].as_f64().unwrap();
        assert!(
            (got.estimate - est).abs() < 1e-12,
            "{key}: {} vs {est}",
            got.estimate
        );
        for (end, g) in [("low", got.low), ("high", got.high)] {
            let w = want[end].as_f64().unwrap();
            assert!(
                (g - w).abs() <= ENDPOINT_TOLERANCE,
                "{key} {end}: {g} vs rliable {w}"
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 4);
}
