//! The recorded crowds (`src/sim/recorded_crowds`): every file's clock checked from its walkers, the
//! tracks' interpolation, and every bad input refused with one line naming the file.

use glam::DVec2;
use std::path::{Path, PathBuf};
use throng::sim::recorded_crowds::catalogue::{
    BIWI_ETH_ROW_PERIOD_S, KNOWN_RECORDINGS, UCY_ROW_PERIOD_S,
};
use throng::sim::recorded_crowds::{Recording, load_recording};

fn ucy(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("assets/recorded_crowds/ucy")
        .join(name)
}

/// The `q`-quantile of `v` (linear between order statistics, as numpy's default).
fn quantile(mut v: Vec<f64>, q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    let k = (v.len() - 1) as f64 * q;
    let (f, c) = (k.floor() as usize, k.ceil() as usize);
    v[f] + (v[c] - v[f]) * (k - k.floor())
}

fn p90_speed(r: &Recording) -> f64 {
    quantile(r.row_speeds(), 0.9)
}

/// The folder the user gave for the BIWI files, or a visible skip.
fn biwi_dir(test: &str) -> Option<PathBuf> {
    match std::env::var_os("THRONG_BIWI_DIR") {
        Some(d) => Some(PathBuf::from(d)),
        None => {
            eprintln!(
                "SKIPPED {test}: THRONG_BIWI_DIR is not set (biwi_eth.txt and biwi_hotel.txt are not redistributed; see assets/recorded_crowds/README.md)"
            );
            None
        }
    }
}

#[test]
fn every_shipped_file_walks_at_human_speed_on_its_clock() {
    let mut seen = 0;
    for k in KNOWN_RECORDINGS.iter().filter(|k| k.vendored) {
        let r = load_recording(&ucy(k.file_name)).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(r.row_period_s, UCY_ROW_PERIOD_S, "{}", k.file_name);
        let p90 = p90_speed(&r);
        eprintln!("{}: 90th-percentile walker speed {p90:.2} m/s", k.file_name);
        assert!((1.1..=2.0).contains(&p90), "{}: {p90}", k.file_name);
        seen += 1;
    }
    assert_eq!(seen, 6);
}

#[test]
fn the_zara_and_students_scenes_crawl_on_the_eth_clock() {
    // The clock matters: read at 2/3 s a row, the UCY walkers fall below 1.1 m/s.
    for name in ["crowds_zara01.txt", "students001.txt", "students003.txt"] {
        let text = std::fs::read_to_string(ucy(name)).unwrap();
        let r = Recording::from_text(&text, Path::new(name), BIWI_ETH_ROW_PERIOD_S).unwrap();
        assert!(p90_speed(&r) < 1.1, "{name}: {}", p90_speed(&r));
    }
}

#[test]
fn biwi_files_walk_at_human_speed_on_their_own_clocks_only() {
    let Some(dir) = biwi_dir("biwi_files_walk_at_human_speed_on_their_own_clocks_only") else {
        return;
    };
    for name in ["biwi_eth.txt", "biwi_hotel.txt"] {
        let r = load_recording(&dir.join(name)).unwrap_or_else(|e| panic!("{e}"));
        let p90 = p90_speed(&r);
        eprintln!("{name}: 90th-percentile walker speed {p90:.2} m/s");
        assert!((1.1..=2.0).contains(&p90), "{name}: {p90}");
    }
    let text = std::fs::read_to_string(dir.join("biwi_eth.txt")).unwrap();
    let wrong = Recording::from_text(&text, Path::new("biwi_eth.txt"), 0.4).unwrap();
    let p90 = p90_speed(&wrong);
    eprintln!("biwi_eth.txt read at 0.4 s a row: 90th-percentile walker speed {p90:.2} m/s");
    assert!(p90 > 2.5, "{p90}");
}

#[test]
fn a_track_passes_through_its_recorded_points_at_the_recorded_times() {
    let r = load_recording(&ucy("crowds_zara01.txt")).unwrap();
    let text = std::fs::read_to_string(ucy("crowds_zara01.txt")).unwrap();
    let mut checked = 0;
    for line in text.lines().step_by(7) {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect();
        let t = v[0] / 10.0 * 0.4;
        let track = r.tracks.iter().find(|tr| tr.id == v[1] as i64).unwrap();
        assert_eq!(track.position_at(t), Some(DVec2::new(v[2], v[3])), "{line}");
        checked += 1;
    }
    assert!(checked > 700);
    // Between two rows: on the segment, in proportion to the time.
    let tr = &r.tracks[0];
    let (t0, t1) = (tr.times[0], tr.times[1]);
    let mid = tr.position_at(0.25 * t0 + 0.75 * t1).unwrap();
    let want = tr.points[0] + (tr.points[1] - tr.points[0]) * 0.75;
    assert!(mid.distance(want) < 1e-12, "{mid} vs {want}");
    assert_eq!(tr.position_at(t0 - 0.01), None);
    assert_eq!(tr.position_at(tr.last() + 0.01), None);
    // The velocity over a step moves the previous position onto the current one.
    let (t, dt) = (t0 + 0.3, 0.1);
    let v = tr.velocity_at(t, dt).unwrap();
    let back = tr.position_at(t - dt).unwrap();
    assert!((back + v * dt).distance(tr.position_at(t).unwrap()) < 1e-12);
}

fn one_line_error(text: &str, needles: &[&str]) {
    let e = Recording::from_text(text, Path::new("bad.txt"), 0.4).unwrap_err();
    let line = e.to_string();
    assert_eq!(line.lines().count(), 1, "{line}");
    assert!(line.starts_with("bad.txt:"), "{line}");
    for n in needles {
        assert!(line.contains(n), "no '{n}' in: {line}");
    }
}

#[test]
fn bad_text_is_one_line_naming_the_file_and_the_problem() {
    one_line_error(
        "10\t1\t0.0\t0.0\n0\t1\t0.1\t0.0\n",
        &["bad.txt:2:", "frames must be sorted"],
    );
    one_line_error(
        "0\t1\t0.0\t0.0\n0\t2\t1.0\t0.0\n0\t1\t0.5\t0.0\n",
        &["bad.txt:3:", "pedestrian 1 appears twice in frame 0"],
    );
    one_line_error("0\t1\tNaN\t0.0\n", &["bad.txt:1:", "x is NaN", "finite"]);
    one_line_error("0\t1\t0.0\tinf\n", &["bad.txt:1:", "y is inf"]);
    one_line_error("0\t1\t1e308\t0.0\n", &["bad.txt:1:", "lies beyond"]);
    one_line_error("0\t1\t0.0\n", &["bad.txt:1:", "expected 4 numbers"]);
    one_line_error("0\t1\tfoo\t0.0\n", &["x 'foo' is not a number"]);
    one_line_error("0.5\t1\t0.0\t0.0\n", &["whole numbers"]);
    one_line_error("\n\n", &["holds no rows"]);
    let e = Recording::from_text("0 1 0 0\n", Path::new("bad.txt"), 0.0).unwrap_err();
    assert!(e.to_string().contains("must be a positive number"), "{e}");
}

#[test]
fn missing_altered_and_unknown_files_are_refused() {
    let dir = std::env::temp_dir().join(format!("throng-recorded-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("crowds_zara02.txt");
    let _ = std::fs::remove_file(&missing);
    let e = load_recording(&missing).unwrap_err().to_string();
    assert!(
        e.contains("crowds_zara02.txt: cannot read the recording"),
        "{e}"
    );
    let mut bytes = std::fs::read(ucy("crowds_zara01.txt")).unwrap();
    let at = bytes.iter().position(|&b| b == b'7').unwrap();
    bytes[at] = b'8';
    let altered = dir.join("crowds_zara01.txt");
    std::fs::write(&altered, &bytes).unwrap();
    let e = load_recording(&altered).unwrap_err().to_string();
    assert!(
        e.contains("crowds_zara01.txt: SHA-256 is") && e.contains("the data file was altered"),
        "{e}"
    );
    let unknown = dir.join("my_crowd.txt");
    std::fs::write(&unknown, "0 1 0 0\n").unwrap();
    let e = load_recording(&unknown).unwrap_err().to_string();
    assert!(e.contains("my_crowd.txt: not a known recording"), "{e}");
    assert_eq!(e.lines().count(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}
