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

/// Resampled statistics of 5-run tasks of two-decimal rates take values on a grid, and with
/// 50,000 resamples the 2.5 % and 97.5 % points of two independently seeded streams (rliable's,
/// now seeded in tools/rliable_fixture/make_fixture.py, and throng's) land on the same or the
/// neighbouring grid value. The tolerance is one step of the statistic's grid (plus float
/// noise): for the aggregates the step of a task mean of five two-decimal rates, 0.002.
const AGGREGATE_STEP: f64 = 0.002;

/// One step of the grid of a resampled P(X > Y): each task's share of the 5 × 5 run pairs (ties
/// halved) is a multiple of 1/50, their mean over `tasks` tasks a multiple of 1/(50 · tasks).
fn improvement_step(tasks: usize) -> f64 {
    1.0 / (50.0 * tasks as f64)
}

/// Float noise on top of a grid step.
const NOISE: f64 = 1e-9;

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
                    (g - w).abs() <= AGGREGATE_STEP + NOISE,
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
            let step = improvement_step(x.tasks.len());
            assert!(
                (g - w).abs() <= step + NOISE,
                "{key} {end}: {g} vs rliable {w} (one grid step: {step})"
            );
        }
        checked += 1;
    }
    assert_eq!(checked, 4);
}
