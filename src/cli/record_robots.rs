//! `throng record --robots K` (K ≥ 2): episodes of K robots replayed exactly as
//! `throng eval --robots K` ran them (the same env seed, consecutive resets, one policy
//! instance per robot for the cell), each written as one `.rrd` with every robot in its own
//! colour (docs/multi-robot.md).

use super::args::RecordArgs;
use super::output_dir::prepare_output;
use crate::env::MultiCrowdEnv;
use crate::eval::SweepConfig;
use crate::eval::multi_robot::run_team_episodes_watched;
use crate::eval::policy::PolicySpec;
use crate::sim::fleet::MAX_ROBOTS;
use crate::viz::rerun_recording::team_recording::TeamRecording;
use crate::viz::write_rrd;
use anyhow::{Context, bail};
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
    let mut env = MultiCrowdEnv::new(cfg.env_config(wanted.density), k, args.seed)
        .with_context(|| format!("density {}", wanted.density))?;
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
    let last = wanted.episodes.iter().copied().max().unwrap_or(0);
    let mut recordings: Vec<Option<TeamRecording>> = vec![None; last + 1];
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
    let ended = run_team_episodes_watched(
        spec,
        &mut env,
        args.seed,
        last + 1,
        &|| {},
        &mut |e, env, step| {
            if !wanted.episodes.contains(&e) {
                return;
            }
            match step {
                None => {
                    let stem = name(e).trim_end_matches(".rrd").to_string();
                    recordings[e] = Some(TeamRecording::start(stem, title(e), env));
                }
                Some(step) => {
                    if let Some(rec) = recordings[e].as_mut() {
                        rec.push(env, step);
                    }
                }
            }
        },
    );
    for (&e, path) in wanted.episodes.iter().zip(&paths) {
        let rec = recordings[e]
            .as_ref()
            .context("invariant: every wanted episode was recorded")?;
        let team = &ended[e];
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
