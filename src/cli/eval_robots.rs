//! `throng eval --robots K` (K ≥ 2): every policy drives K robots in each crowd; per-robot and
//! team metrics instead of the paper's tables (docs/multi-robot.md).

use super::args::EvalArgs;
use super::output_dir::prepare_output;
use crate::eval::SweepConfig;
use crate::eval::multi_robot::{run_team_sweep, write_team_tables};
use crate::eval::output_files::{FolderClaim, folder_claim, mark_folder};
use crate::eval::policy::PolicySpec;
use crate::eval::sweep_outputs::protocol_line;
use crate::sim::fleet::MAX_ROBOTS;
use anyhow::{Context, bail};
use std::path::PathBuf;
use std::time::Instant;

/// Runs the several-robot evaluation into `out` (the folder `--out` names, or the single-robot
/// run's default, which gets `_robots{K}`).
///
/// # Errors
/// Bad arguments (one line, before any work: the robot count, a policy or env several robots
/// do not support, `--counterfactual`), or an output that cannot be written.
pub fn run(
    args: &EvalArgs,
    policies: &[String],
    out: PathBuf,
    specs: &[Box<dyn PolicySpec>],
    cfg: &SweepConfig,
) -> anyhow::Result<()> {
    let k = args.robots;
    if k == 0 || k > MAX_ROBOTS {
        bail!("--robots {k} is out of range; use 1 ≤ --robots ≤ {MAX_ROBOTS}");
    }
    if args.record_failures {
        super::failure_triage::triage_config(&args.triage)?;
    }
    if args.counterfactual {
        bail!(
            "--counterfactual takes the single robot out of the crowd; drop it with --robots {k}"
        );
    }
    // the single-robot run's folder, `_robots{K}` added, unless --out names one
    let out = match &args.out {
        Some(given) => given.clone(),
        None => {
            let name = out
                .file_name()
                .map_or_else(|| "eval".into(), |n| n.to_string_lossy().into_owned());
            out.with_file_name(format!("{name}_robots{k}"))
        }
    };
    let command = std::env::args()
        .skip(1)
        .filter(|a| a != "--force")
        .collect::<Vec<_>>()
        .join(" ");
    let start = Instant::now();
    // every policy and env is checked before the folder is touched: run first, write after
    let cells = run_team_sweep(specs, cfg, k, &|| {})?;
    let secs = start.elapsed().as_secs_f64();
    if let FolderClaim::Other(theirs) = folder_claim(&out, &command)
        && !args.force
    {
        bail!(
            "{} holds the results of another run ({}); pass --force to replace them, or --out another folder",
            out.display(),
            theirs.map_or_else(
                || "files throng did not mark".to_string(),
                |c| format!("`throng {c}`")
            )
        );
    }
    prepare_output(&out)?;
    mark_folder(&out, &command)?;
    let header = format!(
        "# throng eval, {k} robots per crowd\n\nReproduce: `throng {command}`. Protocol: {}.",
        protocol_line(cfg)
    );
    let md = write_team_tables(&out, &cells, &header)
        .with_context(|| format!("writing the tables into {}", out.display()))?;
    if args.record_failures {
        super::team_failures::record_failures(
            policies,
            specs,
            cfg,
            &cells,
            &args.triage,
            args.robots,
        )?;
    }
    let table = md.split("\n## ").nth(1).unwrap_or_default();
    println!("## {}", table.trim_end());
    let episodes: usize = cells.iter().map(|c| c.episodes.len()).sum();
    println!(
        "\n{episodes} episodes of {k} robots in {secs:.1} s; results in {}",
        out.display()
    );
    Ok(())
}
