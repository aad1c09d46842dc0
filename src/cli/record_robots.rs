//! `throng record --robots K` (K ≥ 2): episodes of K robots replayed exactly as
//! `throng eval --robots K` ran them (the same env seed, consecutive resets, one policy
//! instance per robot for the cell), each written as one `.rrd` with every robot in its own
//! colour (docs/multi-robot.md).

use super::args::RecordArgs;
use super::output_dir::prepare_output;
use crate::eval::SweepConfig;
use crate::eval::policy::PolicySpec;
use crate::sim::fleet::MAX_ROBOTS;
use crate::viz::team_triage::{TeamCellKey, record_team_cell};
use crate::viz::write_rrd;
use anyhow::bail;
use std::path::PathBuf;

/// Which episodes of which cell to record.
pub struct Wanted<'a> {
    /// The policy's file-name key (`orca`, a checkpoint's name).
    pub key: &'a str,
    /// Pedestrians.
    pub density: usize,
    /// Episode indices of the cell.
    pub episodes: &'a [usize],
}

/// Records the wanted episodes.
///
/// # Errors
/// Bad arguments (one line, before any work: the robot count, a policy or env several robots
/// do not support, `--out` naming one file for several episodes), or a file that cannot be
/// written.
pub fn run(
    args: &RecordArgs,
    spec: &dyn PolicySpec,
    cfg: &SweepConfig,
    wanted: &Wanted<'_>,
) -> anyhow::Result<()> {
    let k = args.robots;
    if k == 0 || k > MAX_ROBOTS {
        bail!("--robots {k} is out of range; use 1 ≤ --robots ≤ {MAX_ROBOTS}");
    }
    if !spec.acts_among_robots() {
        bail!(
            "{} reads the world as the single robot and cannot drive one of several; use a learned policy, orca or sfm with --robots",
            spec.name()
        );
    }
    // the env is checked before any folder is made
    crate::env::MultiCrowdEnv::new(cfg.env_config(wanted.density), k, args.seed)
        .map_err(|e| anyhow::anyhow!("density {}: {e}", wanted.density))?;
    let name = |e: usize| {
        format!(
            "{}_k{k}_n{}_s{}_e{e}.rrd",
            wanted.key, wanted.density, args.seed
        )
    };
    let path_of = |e: usize| -> anyhow::Result<PathBuf> {
        Ok(match &args.out {
            Some(p) if p.extension().is_some_and(|x| x == "rrd") => {
                if wanted.episodes.len() != 1 {
                    bail!(
                        "--out {} names one file but {} episodes were asked for; pass a folder to --out",
                        p.display(),
                        wanted.episodes.len()
                    );
                }
                p.clone()
            }
            Some(dir) => dir.join(name(e)),
            None => PathBuf::from("recordings").join(name(e)),
        })
    };
    let paths: Vec<PathBuf> = wanted
        .episodes
        .iter()
        .map(|&e| path_of(e))
        .collect::<anyhow::Result<_>>()?;
    for p in &paths {
        let folder = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), PathBuf::from);
        prepare_output(&folder).map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let title = |e: usize| {
        format!(
            "# {} robots, {}, N = {}, seed {}, episode {e}\n\nReplay: `throng record --robots {k} --policy {} --density {} --seed {} --episode {e}`",
            k,
            spec.name(),
            wanted.density,
            args.seed,
            args.policy,
            wanted.density,
            args.seed
        )
    };
    let stem = |e: usize| name(e).trim_end_matches(".rrd").to_string();
    let cell = TeamCellKey {
        robots: k,
        density: wanted.density,
        seed: args.seed,
    };
    let recorded = record_team_cell(spec, cfg, cell, wanted.episodes, &stem, &title)?;
    for ((_, rec, team), path) in recorded.iter().zip(&paths) {
        let bytes = rec.encode(team)?;
        write_rrd(path, &bytes)?;
        let outcomes: Vec<String> = team
            .robots
            .iter()
            .map(|r| format!("robot_{} {}", r.robot, r.outcome.name()))
            .collect();
        println!(
            "{}: {} ({} frames, {:.1} KiB); team success: {}",
            path.display(),
            outcomes.join(", "),
            rec.frames.len(),
            bytes.len() as f64 / 1024.0,
            if team.team_success() { "yes" } else { "no" }
        );
    }
    Ok(())
}
