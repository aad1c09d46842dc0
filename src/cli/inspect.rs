//! `throng inspect`: the evaluation sweep, then one recording per failure episode (collision,
//! timeout, freezing) with `index.md` / `index.csv` in `recordings/<policy>/`.

use super::args::InspectArgs;
use super::failure_triage::{record_failures, triage_config};
use super::output_dir::prepare_output;
use super::policy_args::{policy_key, policy_specs};
use super::sweep_args::{lists, sweep_config};
use crate::eval::run_sweep;
use std::time::Instant;

/// Runs the command.
///
/// # Errors
/// Bad arguments (one line each, before any work), or an output that cannot be written.
pub fn run(args: InspectArgs) -> anyhow::Result<()> {
    let specs = policy_specs(&args.policies, &[], crate::rl::DeviceKind::default())?;
    for p in &args.policies {
        policy_key(p)?;
    }
    let (densities, seeds) = lists(args.sweep.densities.as_deref(), &args.sweep.seeds)?;
    let cfg = sweep_config(
        &args.sweep.env,
        &specs,
        densities,
        seeds,
        args.sweep.episodes,
    )?;
    triage_config(&args.triage)?;
    for spec in &specs {
        cfg.check_policy(spec.as_ref())
            .map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    if args.robots != 1 {
        return inspect_robots(&args, &specs, &cfg);
    }
    prepare_output(&args.triage.recordings).map_err(|e| anyhow::anyhow!("{e}"))?;
    let start = Instant::now();
    let cells = run_sweep(&specs, &cfg, &|| {})?;
    println!(
        "sweep: {} cells in {:.2} s",
        cells.len(),
        start.elapsed().as_secs_f64()
    );
    record_failures(&args.policies, &specs, &cfg, &cells, &args.triage)?;
    Ok(())
}

/// `inspect --robots K` (K ≥ 2): the team sweep, then its failed team episodes recorded.
fn inspect_robots(
    args: &InspectArgs,
    specs: &[Box<dyn crate::eval::PolicySpec>],
    cfg: &crate::eval::SweepConfig,
) -> anyhow::Result<()> {
    let k = args.robots;
    if k == 0 || k > crate::sim::fleet::MAX_ROBOTS {
        anyhow::bail!(
            "--robots {k} is out of range; use 1 ≤ --robots ≤ {}",
            crate::sim::fleet::MAX_ROBOTS
        );
    }
    let start = Instant::now();
    // every policy and env is checked before the recordings folder is made
    let cells = crate::eval::multi_robot::run_team_sweep(specs, cfg, k, &|| {})?;
    println!(
        "sweep: {} cells of {k} robots in {:.2} s",
        cells.len(),
        start.elapsed().as_secs_f64()
    );
    prepare_output(&args.triage.recordings).map_err(|e| anyhow::anyhow!("{e}"))?;
    super::team_failures::record_failures(&args.policies, specs, cfg, &cells, &args.triage, k)
}
