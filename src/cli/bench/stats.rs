//! `throng bench stats`: the cost of the stratified bootstrap (src/eval/statistics) at the sizes
//! throng's reports use it, on seeded synthetic scores: one eval cell's interval of the mean
//! (5 seeds, one task), an IQM interval over the paper's grid (6 densities × 5 seeds), one
//! claim's probability-of-improvement interval (3 densities × 5 seeds per agent), all with
//! 50,000 resamples, and `summary.md` of a three-agent paper sweep (6 densities × 5 seeds, 26
//! tables of intervals).

use super::env::ActionStream;
use crate::cli::args::BenchArgs;
use crate::env::Outcome;
use crate::eval::metrics::{CellMetrics, EpisodeRecord};
use crate::eval::social_metrics::{SocialMetrics, Stats};
use crate::eval::statistics::{
    BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED, Scores, interval, iqm, mean_of_task_means, pair_interval,
    probability_of_improvement,
};
use crate::eval::sweep::CellResult;
use crate::eval::tables::summary_markdown;
use anyhow::bail;
use std::hint::black_box;
use std::time::Instant;

/// A score in [0, 1] from the bench's seeded stream.
fn score(s: &mut ActionStream) -> f64 {
    f64::from(s.next()[0]) * 0.5 + 0.5
}

fn scores(tasks: usize, runs: usize, s: &mut ActionStream) -> Scores {
    Scores {
        tasks: (0..tasks)
            .map(|_| (0..runs).map(|_| score(s)).collect())
            .collect(),
    }
}

/// Calls `f` until `seconds` have passed (at least once); milliseconds per call.
fn ms_per_call(seconds: f64, mut f: impl FnMut()) -> f64 {
    let start = Instant::now();
    let mut calls = 0u32;
    while calls == 0 || start.elapsed().as_secs_f64() < seconds {
        f();
        calls += 1;
    }
    1e3 * start.elapsed().as_secs_f64() / f64::from(calls)
}

/// One synthetic episode whose every social column is defined.
fn episode(e: usize, s: &mut ActionStream) -> EpisodeRecord {
    let mut stats = || {
        let mut st = Stats::default();
        for _ in 0..3 {
            st.push(score(s));
        }
        st
    };
    let (speed, acceleration, jerk) = (stats(), stats(), stats());
    let x = score(s);
    EpisodeRecord {
        episode: e,
        outcome: if x > 0.2 {
            Outcome::SafeSuccess
        } else {
            Outcome::Timeout
        },
        steps: 100 + (200.0 * x) as u32,
        collisions: (3.0 * x) as usize,
        jerk_sum: x,
        jerk_pairs: 99,
        min_dist: 0.3 + x as f32,
        freezing_steps: 0,
        turning_steps: 0,
        path_length: 10.0 + x,
        straight_line: 10.0,
        personal_space_steps: 5,
        obstacle_collisions: 0,
        min_obstacle_clearance: f32::INFINITY,
        social: SocialMetrics {
            spl: x,
            path_length_ratio: Some(1.0 + x),
            goal_traversal_ratio: Some(x),
            min_surface_dist: x,
            min_ttc: Some(x),
            intimate_share: x / 3.0,
            personal_share: x / 3.0,
            social_share: x / 3.0,
            robot_on_ped_collisions: 1,
            ped_on_robot_collisions: 1,
            speed,
            acceleration,
            jerk,
            path_irregularity: Some(x),
            heading_change: x,
            impact: None,
        },
        local_density: x,
        task_density: 0.0,
    }
}

/// The cells of a three-agent paper sweep with `episodes` synthetic episodes each.
fn sweep(episodes: usize, s: &mut ActionStream) -> Vec<CellResult> {
    let mut cells = Vec::new();
    for agent in ["A", "B", "C"] {
        for density in [11, 13, 15, 17, 19, 21] {
            for seed in [9, 10, 42, 123, 456] {
                let eps: Vec<EpisodeRecord> = (0..episodes).map(|e| episode(e, s)).collect();
                cells.push(CellResult {
                    agent: agent.into(),
                    density,
                    seed,
                    metrics: CellMetrics::from_episodes(&eps),
                    episodes: eps,
                });
            }
        }
    }
    cells
}

/// Measures and prints the figures (ms per call).
pub fn bench_stats(args: &BenchArgs) -> anyhow::Result<()> {
    if args.seconds <= 0.0 || !args.seconds.is_finite() {
        bail!(
            "--seconds must be a positive number of seconds, got {}",
            args.seconds
        );
    }
    let t = args.seconds;
    let mut s = ActionStream(11);
    let (r, seed) = (BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED);
    let cell = scores(1, 5, &mut s);
    let grid = scores(6, 5, &mut s);
    let (x, y) = (scores(3, 5, &mut s), scores(3, 5, &mut s));
    let cells = sweep(10, &mut s);
    let figures = [
        (
            "mean_interval_1x5",
            ms_per_call(t, || {
                black_box(interval(&cell, mean_of_task_means, r, seed));
            }),
        ),
        (
            "iqm_interval_6x5",
            ms_per_call(t, || {
                black_box(interval(&grid, iqm, r, seed));
            }),
        ),
        (
            "improvement_interval_3x5",
            ms_per_call(t, || {
                black_box(pair_interval(&x, &y, probability_of_improvement, r, seed));
            }),
        ),
        (
            "eval_summary_3_agents",
            ms_per_call(t, || {
                black_box(summary_markdown(&cells, "", r));
            }),
        ),
    ];
    if args.json {
        let map: serde_json::Map<String, serde_json::Value> = figures
            .iter()
            .map(|(k, v)| ((*k).to_string(), serde_json::json!(v)))
            .collect();
        println!(
            "{}",
            serde_json::json!({ "resamples": r, "ms_per_call": map })
        );
    } else {
        println!("stratified bootstrap, {r} resamples, ms per call (the summary on all cores)");
        for (k, v) in figures {
            println!("{v:>12.2}  {k}");
        }
    }
    Ok(())
}
