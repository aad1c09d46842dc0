//! `throng inspect` and `throng eval --record-failures` record every failure episode of the
//! sweep (up to the cap), each file replaying the episode the sweep measured, with an index.

mod common;

use common::cli::throng_ok as throng;
use std::path::Path;

fn index(dir: &Path) -> Vec<csv::StringRecord> {
    let mut r = csv::Reader::from_path(dir.join("index.csv")).expect("index.csv");
    assert_eq!(
        r.headers().unwrap().iter().collect::<Vec<_>>(),
        throng::viz::triage::INDEX_COLUMNS
    );
    r.records().map(|x| x.unwrap()).collect()
}

#[test]
fn inspect_records_each_failure_with_its_index_and_replay_command() {
    let tmp = std::env::temp_dir().join(format!("throng-triage-{}", std::process::id()));
    let rec = tmp.join("recordings");
    let args = [
        "--policy",
        "orca",
        "--densities",
        "21",
        "--seeds",
        "42,9",
        "--episodes",
        "12",
    ];
    let mut inspect = vec!["inspect"];
    inspect.extend(args);
    inspect.extend(["--max-failures", "3", "--recordings", rec.to_str().unwrap()]);
    throng(&inspect);
    let dir = rec.join("orca");
    let rows = index(&dir);
    assert!(!rows.is_empty() && rows.len() <= 3, "{} rows", rows.len());
    assert!(
        std::fs::read_to_string(dir.join("index.md"))
            .unwrap()
            .contains("| 21 |")
    );

    // The sweep's own per-episode results: every indexed episode failed there, as indexed.
    let out = tmp.join("results");
    let mut eval = vec!["eval"];
    eval.extend(args);
    let rec2 = tmp.join("recordings-eval");
    eval.extend([
        "--out",
        out.to_str().unwrap(),
        "--record-failures",
        "--max-failures",
        "3",
        "--recordings",
        rec2.to_str().unwrap(),
    ]);
    throng(&eval);
    let episodes = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    for row in &rows {
        let (seed, episode, file) = (&row[3], &row[4], &row[12]);
        assert!(
            ["collision", "timeout", "freezing"]
                .iter()
                .any(|k| row[5].contains(k)),
            "{row:?}"
        );
        assert!(
            file.starts_with(&format!("orca_n21_s{seed}_e{episode}_")) && file.ends_with(".rrd")
        );
        let rrd = common::rrd::read(&dir.join(file));
        let prop = |k: &'static str| rrd.text("__properties/episode", k.into()).unwrap();
        assert_eq!(prop("seed"), seed);
        assert_eq!(prop("episode"), episode);
        assert_eq!(prop("outcome"), &row[6]);
        assert_eq!(prop("replay"), &row[14]);
        assert!(
            episodes
                .lines()
                .any(|l| l.contains(&format!(",{seed},{episode},{},", &row[6]))),
            "episode {seed}/{episode} as {} not in episodes.csv",
            &row[6]
        );
    }
    // eval --record-failures picks the same failures.
    let rows2 = index(&rec2.join("orca"));
    let key = |r: &csv::StringRecord| (r[3].to_string(), r[4].to_string(), r[5].to_string());
    assert_eq!(
        rows.iter().map(key).collect::<Vec<_>>(),
        rows2.iter().map(key).collect::<Vec<_>>()
    );
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn eval_record_failures_without_policy_records_the_default_policy() {
    let tmp = std::env::temp_dir().join(format!("throng-triage-default-{}", std::process::id()));
    let rec = tmp.join("recordings");
    let stdout = throng(&[
        "eval",
        "--densities",
        "23",
        "--seeds",
        "42",
        "--episodes",
        "30",
        "--out",
        tmp.join("results").to_str().unwrap(),
        "--record-failures",
        "--max-failures",
        "1",
        "--recordings",
        rec.to_str().unwrap(),
    ]);
    let line = stdout
        .lines()
        .find(|l| l.starts_with("PSS_Social: "))
        .unwrap_or_else(|| panic!("no triage line for the shipped policy in: {stdout}"));
    // the shipped policy fails some of 30 episodes at N = 23 (safe success about 83 %)
    assert!(line.contains(", 1 recorded"), "{line}");
    let rows = index(&rec.join("pss_social"));
    assert_eq!(rows.len(), 1);
    let file = &rows[0][12];
    assert!(file.ends_with(".rrd") && rec.join("pss_social").join(file).exists());
    let _ = std::fs::remove_dir_all(&tmp);
}
