//! Fuzz-style, for recorded crowds: a damaged trajectory text and a damaged `[crowd] replay`
//! table give one error line naming the file, or a correct load, never a panic. Inputs are the
//! head of a real UCY file, cut at every row and changed by seeded random mutations (bytes,
//! rows swapped, repeated or dropped, numbers replaced by NaN, inf, huge or negative ones), and
//! the replay table's values replaced by the same kinds of numbers.

mod common;

use common::fuzz_rng::Rng;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use throng::sim::recorded_crowds::Recording;
use throng::sim::recorded_crowds::catalogue::UCY_ROW_PERIOD_S;
use throng::sim::scenario_files::load_scenario_file;

const NUMBERS: [&str; 12] = [
    "NaN",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e308",
    "-1e308",
    "4294967296",
    "1e-320",
    "",
    "1.5",
    "-0",
];

fn ucy(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/recorded_crowds/ucy")
        .join(name)
}

/// 1–3 mutations of a recording's rows.
fn mutate(rows: &[String], rng: &mut Rng) -> String {
    let mut r = rows.to_vec();
    for _ in 0..1 + rng.below(3) {
        let i = rng.below(r.len());
        let j = rng.below(r.len());
        match rng.below(6) {
            0 => r.swap(i, j),
            1 => {
                let row = r[i].clone();
                r.insert(j, row);
            }
            2 => {
                r.remove(i);
                if r.is_empty() {
                    r.push(String::new());
                }
            }
            3 | 4 => {
                let mut f: Vec<String> = r[i].split_whitespace().map(String::from).collect();
                if !f.is_empty() {
                    let k = rng.below(f.len());
                    f[k] = NUMBERS[rng.below(NUMBERS.len())].to_string();
                }
                r[i] = f.join("\t");
            }
            _ => {
                let mut b = r[i].clone().into_bytes();
                if !b.is_empty() {
                    let k = rng.below(b.len());
                    b[k] = [b'\t', b' ', b'-', b'.', b'e', b'9', 0xff][rng.below(7)];
                }
                r[i] = String::from_utf8_lossy(&b).into_owned();
            }
        }
    }
    r.join("\n") + "\n"
}

/// A load of `text` as `bad.txt`: an error of one line naming the file, or tracks whose every
/// recorded point is finite.
fn check_text(text: &str, case: &str) -> bool {
    let got = catch_unwind(AssertUnwindSafe(|| {
        Recording::from_text(text, Path::new("bad.txt"), UCY_ROW_PERIOD_S)
    }));
    match got {
        Err(_) => panic!("panicked on {case}:\n{text}"),
        Ok(Err(e)) => {
            let line = e.to_string();
            assert_eq!(line.lines().count(), 1, "{case}: {line}");
            assert!(line.starts_with("bad.txt"), "{case}: {line}");
            false
        }
        Ok(Ok(r)) => {
            assert!(
                r.row_speeds().iter().all(|v| v.is_finite()),
                "{case}: a load with non-finite speeds"
            );
            true
        }
    }
}

#[test]
fn damaged_trajectory_text_is_one_line_or_a_finite_load() {
    let text = std::fs::read_to_string(ucy("crowds_zara01.txt")).unwrap();
    let rows: Vec<String> = text.lines().take(300).map(String::from).collect();
    for cut in 0..=rows.len() {
        check_text(
            &(rows[..cut].join("\n") + "\n"),
            &format!("cut at row {cut}"),
        );
    }
    let mut rng = Rng(23);
    let loaded = (0..3000)
        .filter(|case| check_text(&mutate(&rows, &mut rng), &format!("mutation {case}")))
        .count();
    // both sides are exercised: some damage is harmless (a swapped row within a frame), most not
    assert!(loaded > 0 && loaded < 3000, "{loaded} of 3000 loaded");
}

#[test]
fn damaged_replay_tables_are_one_line_or_a_load() {
    let dir = std::env::temp_dir().join(format!("throng-recfuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let data = ucy("crowds_zara01.txt").display().to_string();
    let toml_numbers = [
        "nan", "inf", "-inf", "-1.0", "0.0", "1e308", "1e-320", "0.5", "360.4", "2.0",
    ];
    let mut rng = Rng(7);
    let (mut loads, mut errors) = (0, 0);
    let pick = |rng: &mut Rng| toml_numbers[rng.below(toml_numbers.len())];
    for case in 0..60 {
        let mut keys = vec![format!("file = {data:?}")];
        if rng.below(2) == 0 {
            keys.push(format!("scale = {}", pick(&mut rng)));
        }
        if rng.below(2) == 0 {
            keys.push(format!("t0 = {}", pick(&mut rng)));
        }
        if rng.below(2) == 0 {
            keys.push(format!("duration = {}", pick(&mut rng)));
        }
        if rng.below(2) == 0 {
            keys.push(format!(
                "distance = [{}, {}]",
                pick(&mut rng),
                pick(&mut rng)
            ));
        }
        let text = format!(
            "schema = \"throng.scenario/1\"\nname = \"fuzz\"\nmax_steps = 120\n[arena]\nmin = [-4.2, -3.5]\nmax = [4.2, 3.5]\n[robot]\n[crowd]\nreplay = {{ {} }}\n",
            keys.join(", ")
        );
        let p = dir.join(format!("fuzz_{case}.toml"));
        std::fs::write(&p, &text).unwrap();
        match catch_unwind(AssertUnwindSafe(|| load_scenario_file(&p))) {
            Err(_) => panic!("panicked on case {case}:\n{text}"),
            Ok(Err(e)) => {
                let line = e.to_string();
                assert_eq!(line.lines().count(), 1, "case {case}: {line}");
                assert!(
                    line.starts_with(&p.display().to_string()),
                    "case {case}: {line}"
                );
                errors += 1;
            }
            Ok(Ok(_)) => loads += 1,
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    assert!(loads > 0 && errors > 0, "{loads} loads, {errors} errors");
}
