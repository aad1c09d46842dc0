//! Failure triage: pick the failure episodes of a finished sweep, record them by deterministic
//! replay, and list them in `index.md` / `index.csv`.
//!
//! 1. [`select_failures`]: from the sweep's [`EpisodeRecord`]s, every episode with a collision,
//!    a timeout, or freezing above a threshold; at most `max_per_density` per density, taken
//!    round-robin over the seeds (the first failure of every seed, then the second, …).
//! 2. [`record_failures`]: replays only the cells that hold a chosen failure, only up to its
//!    last chosen episode, with the recorder attached to the chosen ones (cells in parallel);
//!    every replayed record must equal the sweep's, or the run fails.
//! 3. [`write_index`]: the index of the recordings with their metrics and replay commands.

use super::rerun_recording::error::RecordingError;
use super::rerun_recording::record_episode::{
    EpisodeMeta, RecordRequest, WrittenRecording, record_cell,
};
use crate::eval::output_files::{py_float, write_atomic};
use crate::eval::sweep::{CellResult, SweepConfig};
use crate::eval::{EpisodeRecord, EvalError, PolicySpec};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Default cap of recordings per density.
pub const DEFAULT_MAX_PER_DENSITY: usize = 20;
/// Default freezing threshold: frozen steps over steps.
pub const DEFAULT_FREEZING_THRESHOLD: f64 = 0.2;

/// Why an episode counts as a failure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum FailureKind {
    /// At least one contact step with a pedestrian (Σ C_t > 0).
    Collision,
    /// At least one contact step with an obstacle (scenario files).
    ObstacleContact,
    /// The step limit was reached.
    Timeout,
    /// Frozen for more than the threshold's share of the steps.
    Freezing,
}

impl FailureKind {
    /// Stable name for file names and indexes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Collision => "collision",
            Self::ObstacleContact => "obstacle",
            Self::Timeout => "timeout",
            Self::Freezing => "freezing",
        }
    }
}

/// Which failures to keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriageConfig {
    /// Most recordings per density.
    pub max_per_density: usize,
    /// Freezing is a failure when frozen steps / steps exceeds this.
    pub freezing_threshold: f64,
}

impl Default for TriageConfig {
    fn default() -> Self {
        Self {
            max_per_density: DEFAULT_MAX_PER_DENSITY,
            freezing_threshold: DEFAULT_FREEZING_THRESHOLD,
        }
    }
}

/// The failure kinds of one episode, in [`FailureKind`] order (empty: not a failure).
pub fn failure_kinds(rec: &EpisodeRecord, freezing_threshold: f64) -> Vec<FailureKind> {
    let mut kinds = Vec::new();
    if rec.collisions > 0 {
        kinds.push(FailureKind::Collision);
    }
    if rec.obstacle_collisions > 0 {
        kinds.push(FailureKind::ObstacleContact);
    }
    if rec.outcome == crate::env::Outcome::Timeout {
        kinds.push(FailureKind::Timeout);
    }
    if freezing_rate(rec) > freezing_threshold {
        kinds.push(FailureKind::Freezing);
    }
    kinds
}

/// The share of an episode's steps frozen, not counting a base's turns in place.
fn freezing_rate(rec: &EpisodeRecord) -> f64 {
    f64::from(rec.freezing_steps.saturating_sub(rec.turning_steps)) / f64::from(rec.steps.max(1))
}

/// One failure episode of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct Failure {
    /// Pedestrians.
    pub density: usize,
    /// Layout seed.
    pub seed: u64,
    /// The sweep's record of the episode.
    pub record: EpisodeRecord,
    /// Why it failed.
    pub kinds: Vec<FailureKind>,
}

impl Failure {
    /// The kinds joined for file names: `collision-timeout`.
    pub fn label(&self) -> String {
        self.kinds
            .iter()
            .map(|k| k.name())
            .collect::<Vec<_>>()
            .join("-")
    }
}

/// Every failure in `cells` (one policy's), capped per density. Returns the chosen failures in
/// (density, seed, episode) order and the number found before the cap.
pub fn select_failures(cells: &[CellResult], cfg: &TriageConfig) -> (Vec<Failure>, usize) {
    let mut by_density: BTreeMap<usize, Vec<(usize, usize, Failure)>> = BTreeMap::new();
    let mut found = 0;
    for (seed_pos, cell) in cells.iter().enumerate() {
        let mut rank = 0;
        for rec in &cell.episodes {
            let kinds = failure_kinds(rec, cfg.freezing_threshold);
            if kinds.is_empty() {
                continue;
            }
            found += 1;
            by_density.entry(cell.density).or_default().push((
                rank,
                seed_pos,
                Failure {
                    density: cell.density,
                    seed: cell.seed,
                    record: rec.clone(),
                    kinds,
                },
            ));
            rank += 1;
        }
    }
    let mut chosen = Vec::new();
    for (_, mut list) in by_density {
        // Round-robin over seeds: every seed's first failure, then every second one, …
        list.sort_by_key(|(rank, seed_pos, _)| (*rank, *seed_pos));
        list.truncate(cfg.max_per_density);
        list.sort_by_key(|(_, seed_pos, f)| (*seed_pos, f.record.episode));
        chosen.extend(list.into_iter().map(|(_, _, f)| f));
    }
    (chosen, found)
}

/// What a triage run produced for one policy.
#[derive(Clone, Debug)]
pub struct TriageReport {
    /// The policy's `--policy` value.
    pub policy: String,
    /// Its agent name.
    pub agent: String,
    /// Where the recordings and the index are.
    pub dir: PathBuf,
    /// Failures found in the sweep (before the cap).
    pub found: usize,
    /// The recorded failures, with their files.
    pub recorded: Vec<(Failure, WrittenRecording)>,
    /// The selection settings.
    pub config: TriageConfig,
}

/// Records the chosen `failures` of `spec`'s sweep (`cells`, run with `sweep`) into `dir`,
/// replaying each cell only up to its last chosen episode; the cells run in parallel.
///
/// # Errors
/// A cell cannot be replayed, a replay differs from the sweep, or a file cannot be written.
pub fn record_failures(
    spec: &dyn PolicySpec,
    policy: &str,
    sweep: &SweepConfig,
    failures: &[Failure],
    dir: &Path,
) -> Result<Vec<(Failure, WrittenRecording)>, RecordingError> {
    let mut groups: BTreeMap<(usize, u64), Vec<&Failure>> = BTreeMap::new();
    for f in failures {
        groups.entry((f.density, f.seed)).or_default().push(f);
    }
    let groups: Vec<((usize, u64), Vec<&Failure>)> = groups.into_iter().collect();
    let per_cell: Vec<Result<Vec<(Failure, WrittenRecording)>, RecordingError>> = groups
        .par_iter()
        .map(|((density, seed), list)| {
            let requests: Vec<RecordRequest> = list
                .iter()
                .map(|f| {
                    let meta = EpisodeMeta::of_sweep(
                        policy,
                        spec.name(),
                        sweep,
                        *density,
                        *seed,
                        f.record.episode,
                    );
                    let name = format!(
                        "{}_{}.rrd",
                        meta.file_name().trim_end_matches(".rrd"),
                        f.label()
                    );
                    RecordRequest {
                        meta,
                        path: dir.join(name),
                    }
                })
                .collect();
            let (records, written) = record_cell(spec, sweep, *density, *seed, &requests)?;
            let mut out = Vec::with_capacity(list.len());
            for (f, w) in list.iter().zip(written) {
                // NOTE: replay is deterministic; a mismatch means the recording shows another
                // episode than the sweep measured, which must never pass silently.
                if records.get(f.record.episode) != Some(&f.record) {
                    return Err(RecordingError::Diverged {
                        density: *density,
                        seed: *seed,
                        episode: f.record.episode,
                    });
                }
                out.push(((*f).clone(), w));
            }
            Ok(out)
        })
        .collect();
    let mut all = Vec::new();
    for cell in per_cell {
        all.extend(cell?);
    }
    Ok(all)
}

/// The columns of `index.csv`.
pub const INDEX_COLUMNS: [&str; 15] = [
    "policy",
    "agent",
    "density",
    "seed",
    "episode",
    "failure",
    "outcome",
    "steps",
    "collisions",
    "freezing_steps",
    "freezing_rate",
    "min_dist",
    "file",
    "bytes",
    "replay",
];

/// The recording's file name (the index links it relative to its folder).
fn file_label(w: &WrittenRecording) -> String {
    w.path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn index_row(report: &TriageReport, f: &Failure, w: &WrittenRecording) -> Vec<String> {
    let r = &f.record;
    let file = file_label(w);
    vec![
        report.policy.clone(),
        report.agent.clone(),
        f.density.to_string(),
        f.seed.to_string(),
        r.episode.to_string(),
        f.label(),
        r.outcome.name().to_string(),
        r.steps.to_string(),
        r.collisions.to_string(),
        r.freezing_steps.to_string(),
        py_float(freezing_rate(r)),
        py_float(f64::from(r.min_dist)),
        file,
        w.bytes.to_string(),
        w.meta.replay_command(),
    ]
}

/// Writes `index.csv` and `index.md` into the report's folder (each through a temporary file).
///
/// # Errors
/// A file cannot be written.
pub fn write_index(report: &TriageReport) -> Result<(), RecordingError> {
    let csv_path = report.dir.join("index.csv");
    write_atomic(&csv_path, |tmp| {
        let csv_err = |cause| EvalError::Csv {
            path: csv_path.clone(),
            cause,
        };
        let mut w = csv::Writer::from_path(tmp).map_err(csv_err)?;
        w.write_record(INDEX_COLUMNS).map_err(csv_err)?;
        for (f, rec) in &report.recorded {
            w.write_record(index_row(report, f, rec)).map_err(csv_err)?;
        }
        w.flush().map_err(|cause| EvalError::Output {
            path: csv_path.clone(),
            cause,
        })
    })?;
    let md_path = report.dir.join("index.md");
    let md = index_markdown(report);
    write_atomic(&md_path, |tmp| {
        std::fs::write(tmp, &md).map_err(|cause| EvalError::Output {
            path: md_path.clone(),
            cause,
        })
    })?;
    Ok(())
}

/// The markdown index: one table row per recording.
pub fn index_markdown(report: &TriageReport) -> String {
    let mut md = format!(
        "# Failure recordings: {} (`--policy {}`)\n\n\
         {} failures found (collision, timeout, or freezing above {:.0} % of the steps, a \
         robot base's turns in place not counted); \
         {} recorded, at most {} per density. Open one with `rerun <file>`.\n\n\
         | N | seed | episode | failure | outcome | steps | Σ C_t | frozen | min dist | file | replay |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
        report.agent,
        report.policy,
        report.found,
        report.config.freezing_threshold * 100.0,
        report.recorded.len(),
        report.config.max_per_density,
    );
    for (f, w) in &report.recorded {
        let r = &f.record;
        let file = file_label(w);
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.3} | [{file}]({file}) | `{}` |\n",
            f.density,
            f.seed,
            r.episode,
            f.label(),
            r.outcome.name(),
            r.steps,
            r.collisions,
            r.freezing_steps,
            r.min_dist,
            w.meta.replay_command(),
        ));
    }
    md
}

/// Selects, records and indexes the failures of one policy's sweep cells: the whole triage.
///
/// # Errors
/// See [`record_failures`] and [`write_index`].
pub fn triage(
    spec: &dyn PolicySpec,
    policy: &str,
    sweep: &SweepConfig,
    cells: &[CellResult],
    config: &TriageConfig,
    dir: &Path,
) -> Result<TriageReport, RecordingError> {
    std::fs::create_dir_all(dir).map_err(|source| RecordingError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let own: Vec<CellResult> = cells
        .iter()
        .filter(|c| c.agent == spec.name())
        .cloned()
        .collect();
    let (chosen, found) = select_failures(&own, config);
    let recorded = record_failures(spec, policy, sweep, &chosen, dir)?;
    let report = TriageReport {
        policy: policy.to_string(),
        agent: spec.name().to_string(),
        dir: dir.to_path_buf(),
        found,
        recorded,
        config: *config,
    };
    write_index(&report)?;
    Ok(report)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::Outcome;
    use crate::eval::CellMetrics;

    fn rec(episode: usize, outcome: Outcome, collisions: usize, frozen: u32) -> EpisodeRecord {
        EpisodeRecord {
            episode,
            outcome,
            steps: 100,
            collisions,
            jerk_sum: 0.0,
            jerk_pairs: 0,
            min_dist: 0.4,
            freezing_steps: frozen,
            turning_steps: 0,
            path_length: 1.0,
            straight_line: 1.0,
            personal_space_steps: 0,
            obstacle_collisions: 0,
            min_obstacle_clearance: f32::INFINITY,
            social: Default::default(),
            local_density: 0.0,
            task_density: 0.0,
        }
    }

    fn cell(seed: u64, episodes: Vec<EpisodeRecord>) -> CellResult {
        CellResult {
            agent: "ORCA".into(),
            density: 21,
            seed,
            metrics: CellMetrics::from_episodes(&episodes),
            episodes,
        }
    }

    #[test]
    fn kinds_cover_collision_timeout_and_freezing_above_the_threshold() {
        let k = |r: &EpisodeRecord| failure_kinds(r, 0.2);
        assert!(k(&rec(0, Outcome::SafeSuccess, 0, 20)).is_empty()); // 20 % is not above 20 %
        assert_eq!(
            k(&rec(0, Outcome::SuccessWithCollision, 2, 0)),
            [FailureKind::Collision]
        );
        assert_eq!(
            k(&rec(0, Outcome::Timeout, 1, 21)),
            [
                FailureKind::Collision,
                FailureKind::Timeout,
                FailureKind::Freezing
            ]
        );
    }

    #[test]
    fn an_obstacle_only_contact_is_a_failure() {
        let hit_pillar = EpisodeRecord {
            obstacle_collisions: 3,
            min_obstacle_clearance: -0.05,
            ..rec(0, Outcome::SuccessWithCollision, 0, 0)
        };
        assert_eq!(
            failure_kinds(&hit_pillar, 0.2),
            [FailureKind::ObstacleContact]
        );
        assert_eq!(FailureKind::ObstacleContact.name(), "obstacle");
    }

    #[test]
    fn selection_is_capped_round_robin_over_seeds() {
        let fail = |e| rec(e, Outcome::Timeout, 0, 0);
        let ok = |e| rec(e, Outcome::SafeSuccess, 0, 0);
        let cells = [
            cell(9, vec![fail(0), fail(1), fail(2)]),
            cell(10, vec![ok(0), ok(1), fail(2)]),
        ];
        let cfg = TriageConfig {
            max_per_density: 3,
            ..TriageConfig::default()
        };
        let (chosen, found) = select_failures(&cells, &cfg);
        assert_eq!(found, 4);
        let picked: Vec<(u64, usize)> = chosen.iter().map(|f| (f.seed, f.record.episode)).collect();
        assert_eq!(picked, [(9, 0), (9, 1), (10, 2)]);
        assert_eq!(chosen[0].label(), "timeout");
    }
}
