//! Failure triage for several robots (docs/multi-robot.md): the team episodes of a finished
//! `eval --robots K` in which some robot did not reach its goal safely, recorded by
//! deterministic replay and listed in `index.md` / `index.csv`, each row naming the robot that
//! failed first (by index) and how.
//!
//! 1. [`select_team_failures`]: per policy, every failed team episode; at most
//!    `max_per_density` per density, in cell order.
//! 2. [`record_team_cell`]: replays one cell up to its last wanted episode with the recorder on
//!    the wanted ones; every replayed team episode must equal the sweep's, or the run fails.
//! 3. [`write_team_index`]: the index of the recordings.

use super::rerun_recording::error::RecordingError;
use super::rerun_recording::record_episode::write_rrd;
use super::rerun_recording::team_recording::TeamRecording;
use crate::env::{EnvError, MultiCrowdEnv};
use crate::eval::PolicySpec;
use crate::eval::multi_robot::{TeamCell, TeamEpisode, run_team_episodes_watched};
use crate::eval::sweep::SweepConfig;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One cell of the sweep to replay.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TeamCellKey {
    /// Robots, K.
    pub robots: usize,
    /// Pedestrians.
    pub density: usize,
    /// Layout seed.
    pub seed: u64,
}

/// Why a cell's recordings could not be made.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum TeamTriageError {
    /// The env of the cell could not be built.
    #[error("density {density}: {cause}")]
    Env {
        /// Pedestrians.
        density: usize,
        /// Why.
        #[source]
        cause: EnvError,
    },
    /// The replay of a team episode differs from the sweep's (a determinism bug).
    #[error(
        "the replay of episode {episode} (N = {density}, seed {seed}) differs from the evaluation's; this is a bug, please report it"
    )]
    Diverged {
        /// Pedestrians.
        density: usize,
        /// Layout seed.
        seed: u64,
        /// Episode.
        episode: usize,
    },
    /// A recording could not be encoded or written.
    #[error(transparent)]
    Recording(#[from] RecordingError),
    /// The index could not be written.
    #[error("cannot write {path}: {cause}; check the folder's permissions")]
    Index {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        cause: std::io::Error,
    },
}

/// Replays `cell` for episodes `0..=max(wanted)` (the evaluation's order: one env, consecutive
/// resets, one policy instance per robot) and returns the recordings of `wanted` with their
/// team episodes. `title(e)` heads episode e's summary; `name(e)` is its recording id.
///
/// # Errors
/// The env cannot be built for the cell.
pub fn record_team_cell(
    spec: &dyn PolicySpec,
    cfg: &SweepConfig,
    cell: TeamCellKey,
    wanted: &[usize],
    name: &dyn Fn(usize) -> String,
    title: &dyn Fn(usize) -> String,
) -> Result<Vec<(usize, TeamRecording, TeamEpisode)>, TeamTriageError> {
    let mut env = MultiCrowdEnv::new(cfg.env_config(cell.density), cell.robots, cell.seed)
        .map_err(|cause| TeamTriageError::Env {
            density: cell.density,
            cause,
        })?;
    let last = wanted.iter().copied().max().unwrap_or(0);
    let mut recordings: Vec<Option<TeamRecording>> = vec![None; last + 1];
    let ended = run_team_episodes_watched(
        spec,
        &mut env,
        cell.seed,
        last + 1,
        &|| {},
        &mut |e, env, step| {
            if !wanted.contains(&e) {
                return;
            }
            match step {
                None => recordings[e] = Some(TeamRecording::start(name(e), title(e), env)),
                Some(step) => {
                    if let Some(rec) = recordings[e].as_mut() {
                        rec.push(env, step);
                    }
                }
            }
        },
    );
    Ok(wanted
        .iter()
        .filter_map(|&e| recordings[e].take().map(|rec| (e, rec, ended[e].clone())))
        .collect())
}

/// The failed team episodes of one policy's cells, `(cell index, episode)`, at most
/// `max_per_density` per density, in cell order.
pub fn select_team_failures(cells: &[&TeamCell], max_per_density: usize) -> Vec<(usize, usize)> {
    let mut per_density: std::collections::BTreeMap<usize, usize> = Default::default();
    let mut out = Vec::new();
    for (c, cell) in cells.iter().enumerate() {
        for e in cell.episodes.iter().filter(|e| !e.team_success()) {
            let n = per_density.entry(cell.density).or_default();
            if *n < max_per_density {
                *n += 1;
                out.push((c, e.episode));
            }
        }
    }
    out
}

/// One recorded failure.
#[derive(Clone, Debug, PartialEq)]
pub struct TeamFailure {
    /// Its cell.
    pub cell: TeamCellKey,
    /// Its team episode.
    pub episode: TeamEpisode,
    /// The recording.
    pub path: PathBuf,
    /// The command that records it again.
    pub replay: String,
}

/// Records every selected failure of `cells` (one policy's) into `dir` and writes its index.
///
/// # Errors
/// A cell's env, a replay that differs from the sweep, or a file that cannot be written.
pub fn record_team_failures(
    spec: &dyn PolicySpec,
    key: &str,
    cfg: &SweepConfig,
    cells: &[&TeamCell],
    max_per_density: usize,
    dir: &Path,
) -> Result<Vec<TeamFailure>, TeamTriageError> {
    let chosen = select_team_failures(cells, max_per_density);
    let mut out = Vec::new();
    for (c, cell) in cells.iter().enumerate() {
        let wanted: Vec<usize> = chosen
            .iter()
            .filter(|(ci, _)| *ci == c)
            .map(|(_, e)| *e)
            .collect();
        if wanted.is_empty() {
            continue;
        }
        let k = TeamCellKey {
            robots: cell.robots,
            density: cell.density,
            seed: cell.seed,
        };
        let stem = |e: usize| format!("{key}_k{}_n{}_s{}_e{e}", k.robots, k.density, k.seed);
        let replay = |e: usize| {
            format!(
                "throng record --robots {} --policy {key} --density {} --seed {} --episode {e}",
                k.robots, k.density, k.seed
            )
        };
        let title = |e: usize| {
            format!(
                "# {} robots, {}, N = {}, seed {}, episode {e}\n\nReplay: `{}`",
                k.robots,
                spec.name(),
                k.density,
                k.seed,
                replay(e)
            )
        };
        for (e, rec, team) in record_team_cell(spec, cfg, k, &wanted, &stem, &title)? {
            if cell.episodes.get(e) != Some(&team) {
                return Err(TeamTriageError::Diverged {
                    density: k.density,
                    seed: k.seed,
                    episode: e,
                });
            }
            let path = dir.join(format!("{}.rrd", stem(e)));
            write_rrd(&path, &rec.encode(&team)?)?;
            out.push(TeamFailure {
                cell: k,
                episode: team,
                path,
                replay: replay(e),
            });
        }
    }
    write_team_index(dir, spec.name(), &out)?;
    Ok(out)
}

/// The index rows: one per recording, naming the first robot that failed and how.
pub fn team_index_csv(failures: &[TeamFailure]) -> String {
    let mut s = String::from(
        "robots,density,seed,episode,failed_robot,failed_outcome,outcomes,file,replay\n",
    );
    for f in failures {
        let first = f.episode.first_failure();
        let outcomes: Vec<String> = f
            .episode
            .robots
            .iter()
            .map(|r| format!("robot_{}={}", r.robot, r.outcome.name()))
            .collect();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{}",
            f.cell.robots,
            f.cell.density,
            f.cell.seed,
            f.episode.episode,
            first.map_or_else(String::new, |r| format!("robot_{}", r.robot)),
            first.map_or("", |r| r.outcome.name()),
            outcomes.join(" "),
            f.path
                .file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().into_owned()),
            f.replay
        );
    }
    s
}

/// Writes `index.csv` and `index.md` into `dir`.
///
/// # Errors
/// A file that cannot be written.
pub fn write_team_index(
    dir: &Path,
    agent: &str,
    failures: &[TeamFailure],
) -> Result<(), TeamTriageError> {
    let mut md = format!(
        "# {agent}: failed team episodes ({} recorded)\n\n| N | seed | episode | failed robot | its outcome | every robot | recording |\n|---|---|---|---|---|---|---|\n",
        failures.len()
    );
    for f in failures {
        let first = f.episode.first_failure();
        let outcomes: Vec<String> = f
            .episode
            .robots
            .iter()
            .map(|r| format!("robot_{} {}", r.robot, r.outcome.name()))
            .collect();
        let file = f
            .path
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {} | [{file}]({file}) |",
            f.cell.density,
            f.cell.seed,
            f.episode.episode,
            first.map_or_else(String::new, |r| format!("robot_{}", r.robot)),
            first.map_or("", |r| r.outcome.name()),
            outcomes.join(", ")
        );
    }
    for (name, text) in [("index.csv", team_index_csv(failures)), ("index.md", md)] {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, text)
            .and_then(|()| std::fs::rename(&tmp, &path))
            .map_err(|cause| TeamTriageError::Index {
                path: path.clone(),
                cause,
            })?;
    }
    Ok(())
}
