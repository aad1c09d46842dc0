//! `throng record`: replays evaluation episodes exactly as the sweep ran them and writes one
//! Rerun recording (`.rrd`) per episode.

use super::args::RecordArgs;
use super::crowd_sizes::Crowds;
use super::output_dir::prepare_output;
use super::policy_args::{policy_key, policy_specs};
use super::sweep_args::sweep_config;
use crate::viz::{EpisodeMeta, RecordRequest, record_cell};
use anyhow::{Context, bail};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Where the recordings go: one file, or a folder with conventional names.
enum Target {
    File(PathBuf),
    Folder(PathBuf),
}

fn target(out: Option<&Path>, episodes: usize) -> anyhow::Result<Target> {
    match out {
        Some(p) if p.extension().is_some_and(|e| e == "rrd") => {
            if episodes != 1 {
                bail!(
                    "--out {} names one file but {episodes} episodes were asked for; pass a folder to --out",
                    p.display()
                );
            }
            Ok(Target::File(p.to_path_buf()))
        }
        Some(p) => Ok(Target::Folder(p.to_path_buf())),
        None => Ok(Target::Folder(PathBuf::from("recordings"))),
    }
}

/// Runs the command.
///
/// # Errors
/// Bad arguments (one line each, before any work), or a recording that cannot be written.
pub fn run(args: RecordArgs) -> anyhow::Result<()> {
    let key = policy_key(&args.policy)?;
    let specs = policy_specs(
        std::slice::from_ref(&args.policy),
        &[],
        crate::rl::DeviceKind::default(),
    )?;
    let spec = specs
        .first()
        .context("invariant: one --policy gives one spec")?;
    let episodes: Vec<usize> = match (args.episode, args.episodes) {
        (Some(e), _) => vec![e],
        (None, Some(n)) => (0..n).collect(),
        (None, None) => vec![0],
    };
    let last = episodes.iter().copied().max().unwrap_or(0);
    let cfg = sweep_config(
        &args.env,
        &specs,
        Crowds {
            flag: "--density",
            given: args.density.map(|n| vec![n]),
            default: vec![21],
        },
        vec![args.seed],
        Some(last + 1),
    )?;
    cfg.check_policy(spec.as_ref())
        .map_err(|e| anyhow::anyhow!("{e}"))?;
    let density = cfg.densities[0];
    if args.robots != 1 {
        let wanted = super::record_robots::Wanted {
            key: &key,
            density,
            episodes: &episodes,
        };
        return super::record_robots::run(&args, spec.as_ref(), &cfg, &wanted);
    }
    let target = target(args.out.as_deref(), episodes.len())?;
    let folder = match &target {
        Target::File(p) => p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
        Target::Folder(d) => d.clone(),
    };
    prepare_output(&folder).map_err(|e| anyhow::anyhow!("{e}"))?;
    if let Target::File(p) = &target
        && p.is_dir()
    {
        bail!(
            "--out {} is a folder, not a .rrd file; pass another name",
            p.display()
        );
    }
    let requests: Vec<RecordRequest> = episodes
        .iter()
        .map(|&episode| {
            let meta = EpisodeMeta::of_sweep(&key, spec.name(), &cfg, density, args.seed, episode);
            let path = match &target {
                Target::File(p) => p.clone(),
                Target::Folder(d) => d.join(meta.file_name()),
            };
            RecordRequest { meta, path }
        })
        .collect();

    let start = Instant::now();
    let (_, written) = record_cell(spec.as_ref(), &cfg, density, args.seed, &requests)?;
    let secs = start.elapsed().as_secs_f64();
    for w in &written {
        println!(
            "{}: {} in {} steps, {:.1} KiB",
            w.path.display(),
            w.record.outcome.name(),
            w.record.steps,
            w.bytes as f64 / 1024.0
        );
    }
    println!(
        "{} recording(s) in {:.1} ms; open with `rerun {}`",
        written.len(),
        secs * 1e3,
        written
            .first()
            .map_or_else(String::new, |w| w.path.display().to_string())
    );
    Ok(())
}
