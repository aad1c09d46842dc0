//! Recordings of file scenarios draw the obstacles (static, one closed outline per solid) and
//! the file's arena, and replay with `--scenario <file>`.

mod common;

use common::rrd;
use std::path::PathBuf;
use std::sync::Arc;
use throng::eval::{Baseline, BaselineSpec, SweepConfig};
use throng::sim::scenario_files::load_scenario_file;
use throng::viz::{EpisodeMeta, RecordRequest, record_cell};

#[test]
fn doorway_recording_draws_its_obstacles() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenarios/doorway.toml");
    let file = Arc::new(load_scenario_file(&path).unwrap());
    let n = file.max_pedestrians();
    let cfg = SweepConfig {
        densities: vec![n],
        seeds: vec![9],
        episodes: 1,
        file: Some(file.clone()),
        ..SweepConfig::default()
    };
    let spec = BaselineSpec::new(Baseline::Sfm);
    let meta = EpisodeMeta::of_sweep("sfm", &spec.name, &cfg, n, 9, 0);
    assert_eq!(meta.scenario_file.as_deref(), Some(path.as_path()));
    assert!(meta.replay_command().contains("--scenario "));
    let dir = std::env::temp_dir().join(format!("throng-scen-rrd-{}", std::process::id()));
    let out = dir.join(meta.file_name());
    let (_, written) =
        record_cell(&spec, &cfg, n, 9, &[RecordRequest { meta, path: out }]).unwrap();
    let rrd = rrd::read(&written[0].path);
    let paths = rrd.entity_paths();
    assert!(
        paths.iter().any(|p| p.ends_with("world/obstacles")),
        "{paths:?}"
    );
    let strips = rrd.rows::<rerun::components::LineStrip2D>(
        "world/obstacles",
        rerun::archetypes::LineStrips2D::descriptor_strips().component,
    );
    let _ = std::fs::remove_dir_all(&dir);
    // static (logged once, at i64::MIN): two door walls and the four arena sides
    assert_eq!(strips.keys().copied().collect::<Vec<_>>(), vec![i64::MIN]);
    let drawn = &strips[&i64::MIN];
    assert_eq!(drawn.len(), file.obstacles.len());
    assert_eq!(drawn.len(), 6);
    // a box is drawn closed: five corners, first = last
    let wall = &drawn[0].0;
    assert_eq!(wall.len(), 5);
    assert_eq!(wall[0], wall[4]);
}
