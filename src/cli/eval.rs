//! `throng eval`: the paper's evaluation sweep for one or more policies.

use super::args::{DEFAULT_DENSITIES, EvalArgs};
use super::crowd_sizes::Crowds;
use super::failure_triage::{record_failures, triage_config};
use super::flag_list::parse_list;
use super::output_dir::prepare_output;
use super::policy_args::policy_specs;
use super::scenario_arg::resolve_scenario;
use super::sweep_args::episodes_of;
use crate::agents::default_policy;
use crate::eval::output_files::{FolderClaim, folder_claim, mark_folder, plain_name};
use crate::eval::paper_comparison::paper_comparison_markdown;
use crate::eval::plots::write_plots;
use crate::eval::policy::PolicySpec;
use crate::eval::sweep_outputs::{protocol_line, sweep_header, write_sweep_tables};
use crate::eval::tables::OBSTACLE_HEADING;
use crate::eval::{SweepConfig, run_sweep};
use crate::obs::{KnnSlots, ObsConfig};
use crate::rl::DeviceKind;
use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Instant;

/// Runs the command.
///
/// # Errors
/// Bad arguments (one line each, before any work), or an output that cannot be written.
pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    let (scenario, file) = resolve_scenario(&args.sweep.env.scenario)?;
    let tasks = args.sweep.env.tasks(file.as_deref())?;
    let device: DeviceKind = args.device.parse().map_err(anyhow::Error::msg)?;
    let policies = if args.policies.is_empty() {
        vec![default_policy()]
    } else {
        args.policies.clone()
    };
    let specs = policy_specs(&policies, &args.names, device)?;
    let densities = Crowds::from_flag(
        "--densities",
        args.sweep.densities.as_deref(),
        DEFAULT_DENSITIES,
    )?;
    let cfg = SweepConfig {
        densities: densities.resolve(file.as_deref())?,
        seeds: parse_list("--seeds", &args.sweep.seeds)?,
        episodes: episodes_of(args.sweep.episodes, tasks.as_deref()),
        scenario,
        obs: ObsConfig {
            slots: KnnSlots {
                k_cap: args.sweep.env.k_cap,
                sort_by_distance: !args.sweep.env.no_sort,
            },
            lidar: None,
            frame: SweepConfig::frame_of(args.sweep.env.obs_frame, &specs),
        },
        file,
        counterfactual: args.counterfactual,
        kinematics: args.sweep.env.kinematics(),
        crowd: args.sweep.env.crowd()?,
        tasks,
        protocol: args.sweep.env.protocol()?,
    };
    cfg.validate()?;
    if args.robots != 1 {
        let out = args
            .out
            .clone()
            .unwrap_or_else(|| default_out(&policies, &specs, &cfg));
        return super::eval_robots::run(&args, &policies, out, &specs, &cfg);
    }
    // before --out exists: a policy that cannot run here leaves nothing behind
    for spec in &specs {
        cfg.check_policy(spec.as_ref())?;
    }
    if args.record_failures {
        triage_config(&args.triage)?;
        prepare_output(&args.triage.recordings).map_err(|e| anyhow::anyhow!("{e}"))?;
    }
    let out: PathBuf = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&policies, &specs, &cfg));
    // the command without --force: what the folder's marker names
    let command = std::env::args()
        .skip(1)
        .filter(|a| a != "--force")
        .collect::<Vec<_>>()
        .join(" ");
    match folder_claim(&out, &command) {
        FolderClaim::Other(theirs) if !args.force => bail!(
            "{} holds the results of another run ({}); pass --force to replace them, or --out another folder",
            out.display(),
            theirs.map_or_else(
                || "files throng did not mark".to_string(),
                |c| format!("`throng {c}`")
            )
        ),
        _ => {}
    }
    prepare_output(&out)?;
    mark_folder(&out, &command)?;

    let total = (specs.len() * cfg.densities.len() * cfg.seeds.len() * cfg.episodes) as u64;
    let bar = ProgressBar::new(total).with_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} episodes ({per_sec}, eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let start = Instant::now();
    let cells = run_sweep(&specs, &cfg, &|| bar.inc(1))?;
    bar.finish_and_clear();
    let secs = start.elapsed().as_secs_f64();

    let reproduce = std::env::args().skip(2).collect::<Vec<_>>().join(" ");
    let summary = write_sweep_tables(&out, &cells, &cfg, &sweep_header(&cfg, &reproduce))?;
    write_plots(&out, &cells).context("writing plots")?;
    if args.record_failures {
        record_failures(&policies, &specs, &cfg, &cells, &args.triage)?;
    }

    // The headline table on stdout: throng's run, then the paper's rows beside it (the
    // summary's title names the paper's table for its metric, not its numbers).
    let table = summary.split("\n## ").nth(1).unwrap_or_default();
    let table = table.replacen(
        "— the paper's Table II",
        "— this run (the paper's Table II metric)",
        1,
    );
    println!("Protocol: {}.\n", protocol_line(&cfg));
    println!("## {}", table.trim_end());
    println!(
        "(each cell: mean ± sample std over the layout seeds [95 % stratified-bootstrap interval of the mean])"
    );
    if let Some(obstacles) = summary.split_once(OBSTACLE_HEADING) {
        let rows = obstacles.1.split("\n## ").next().unwrap_or_default();
        println!("\n{OBSTACLE_HEADING}{}", rows.trim_end());
    }
    if let Some(beside) = paper_comparison_markdown(&cells, &cfg) {
        println!("\n{}", beside.trim_end());
    }
    println!(
        "\n{} episodes in {secs:.1} s ({:.0} episodes/s); results in {}",
        total,
        total as f64 / secs.max(1e-9),
        out.display()
    );
    Ok(())
}

/// `results/<policies>[_<scenario>][_<base>][_<crowd>][_k<cap>]`: an oracle by its name, a
/// checkpoint by its path (below `assets/policies/`, `/` as `_`: `pss_social_seed_42`,
/// `runs_pss_social_seed_42_best`), then the parts a run differs by from the paper's protocol,
/// so two runs of other policies or protocols do not share a folder.
fn default_out(policies: &[String], specs: &[Box<dyn PolicySpec>], cfg: &SweepConfig) -> PathBuf {
    let label = |value: &str, spec: &dyn PolicySpec| -> String {
        if !value.contains(['/', '\\', '.']) {
            return spec.name().to_string();
        }
        let path = value.replace('\\', "/");
        let path = path
            .rsplit_once("assets/policies/")
            .map_or(path.as_str(), |(_, rest)| rest);
        let parts: Vec<&str> = path
            .trim_end_matches(".zip")
            .split('/')
            .filter(|c| !c.is_empty() && *c != "." && *c != "..")
            .collect();
        parts.join("_")
    };
    let mut parts: Vec<String> = policies
        .iter()
        .zip(specs)
        .map(|(v, s)| label(v, s.as_ref()))
        .collect();
    if cfg.file.is_some() || cfg.scenario != crate::sim::builtin_scenarios::Scenario::Random {
        parts.push(cfg.scenario_name().to_string());
    }
    if let Some(k) = cfg.kinematics {
        parts.push(k.kind().to_string());
    }
    if let Some(p) = &cfg.protocol
        && p.name != "paper"
    {
        parts.push(p.name.clone());
    }
    if let Some(t) = &cfg.tasks {
        parts.push(
            t.path
                .file_stem()
                .map_or_else(|| "tasks".into(), |s| s.to_string_lossy().into_owned()),
        );
    }
    if let Some(c) = &cfg.crowd {
        parts.push(
            c.path
                .file_stem()
                .map_or_else(|| "crowd".into(), |s| s.to_string_lossy().into_owned()),
        );
    }
    if cfg.obs.frame != ObsConfig::default().frame {
        parts.push(cfg.obs.frame.name().to_string());
    }
    if cfg.obs.slots.k_cap != ObsConfig::default().slots.k_cap {
        parts.push(format!("k{}", cfg.obs.slots.k_cap));
    }
    PathBuf::from("results").join(plain_name(&parts.join("_")))
}
