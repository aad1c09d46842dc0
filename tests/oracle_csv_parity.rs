//! The ORCA and SFM robots reproduce the authors' per-seed rows of `results_random.csv`
//! (docs/reference-mode.md §11.1–§11.2, §12): success, safe success, collisions, length and freezing exactly,
//! jerk and min distance within 1e-4, for every density 11–23 and seed.

mod common;

use std::collections::HashMap;
use throng::eval::{Baseline, BaselineSpec, CellMetrics, PolicySpec, SweepConfig, run_sweep};

type Key = (String, usize, u64);

fn authors_rows() -> HashMap<Key, CellMetrics> {
    let mut rdr = csv::Reader::from_path(common::data_path("results_random.csv")).unwrap();
    let mut out = HashMap::new();
    for row in rdr.records() {
        let r = row.unwrap();
        let f = |i: usize| r[i].parse::<f64>().unwrap();
        out.insert(
            (
                r[0].to_string(),
                r[1].parse().unwrap(),
                r[3].parse().unwrap(),
            ),
            CellMetrics {
                success_rate: f(4),
                safe_success_rate: f(5),
                collision_per_episode: f(6),
                avg_episode_length: f(7),
                avg_jerk: f(8),
                avg_min_dist: f(9),
                freezing_rate: f(10),
                num_episodes: r[11].parse().unwrap(),
            },
        );
    }
    out
}

fn check(kind: Baseline) {
    let want = authors_rows();
    let cfg = SweepConfig {
        densities: vec![11, 13, 15, 17, 19, 21, 23],
        ..SweepConfig::default()
    };
    let specs: Vec<Box<dyn PolicySpec>> = vec![Box::new(BaselineSpec::new(kind))];
    let cells = run_sweep(&specs, &cfg, &|| {}).unwrap();
    let mut exact = 0;
    let mut mismatches = Vec::new();
    for c in &cells {
        let w = &want[&(c.agent.clone(), c.density, c.seed)];
        let g = &c.metrics;
        let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol;
        let counts_ok = close(g.success_rate, w.success_rate, 1e-9)
            && close(g.safe_success_rate, w.safe_success_rate, 1e-9)
            && close(g.collision_per_episode, w.collision_per_episode, 1e-9)
            && close(g.avg_episode_length, w.avg_episode_length, 1e-9)
            && close(g.freezing_rate, w.freezing_rate, 1e-12);
        let floats_ok =
            close(g.avg_jerk, w.avg_jerk, 1e-4) && close(g.avg_min_dist, w.avg_min_dist, 1e-4);
        if counts_ok && floats_ok {
            exact += 1;
        } else {
            mismatches.push(format!(
                "{} N={} seed={}:\n   ours    {g:?}\n   authors {w:?}",
                c.agent, c.density, c.seed
            ));
        }
    }
    eprintln!("{kind:?}: {exact}/{} rows match", cells.len());
    // Every one of the agent's rows in the authors' CSV came back (35 each: 70 with SFM/ORCA).
    let theirs = want.keys().filter(|k| k.0 == specs[0].name()).count();
    assert_eq!((cells.len(), theirs), (35, 35), "cells compared");
    assert_eq!(exact, 35, "rows that match");
    assert!(
        mismatches.is_empty(),
        "{} rows differ:\n{}",
        mismatches.len(),
        mismatches.join("\n")
    );
}

#[test]
fn orca_rows_match_the_authors_csv() {
    check(Baseline::Orca);
}

#[test]
fn sfm_rows_match_the_authors_csv() {
    check(Baseline::Sfm);
}
