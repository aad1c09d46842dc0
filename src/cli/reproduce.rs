//! `throng reproduce`: its flags parsed, the library's steps called ([`crate::agents::reproduce`]:
//! find and load every agent's models, evaluate the paper's three tables, write the authors'
//! CSVs, `summary.csv`, the figures and `REPORT.md`), and the outcome printed.

use super::args::ReproduceArgs;
use super::flag_list::parse_list;
use super::output_dir::prepare_output;
use super::slurm_plan::{submit, write_plan};
use crate::agents::reproduce::{
    Resolved, RunRecord, commit, evaluate, model_sets, total_episodes, write_report, write_tables,
};
use crate::agents::slurm::SlurmRequest;
use crate::eval::reproduce::plan::{Budget, plan};
use crate::eval::reproduce::report::outliers;
use crate::eval::reproduce::{Agent, Protocol, Row};
use crate::rl::DeviceKind;
use anyhow::bail;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::Path;

fn parse_agents(list: Option<&str>) -> anyhow::Result<Option<Vec<Agent>>> {
    let Some(list) = list else { return Ok(None) };
    let agents = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            Agent::parse(s).ok_or_else(|| {
                let known: Vec<&str> = Agent::ALL.iter().map(|a| a.key()).collect();
                anyhow::anyhow!("--agents: unknown agent '{s}'; use {}", known.join(", "))
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    if agents.is_empty() {
        bail!("--agents names no agent; write e.g. --agents pss_social,orca");
    }
    Ok(Some(agents))
}

/// Runs the command.
///
/// # Errors
/// Bad arguments, a missing or unreadable model, or an output that cannot be written — all
/// but the last reported before any episode runs.
pub fn run(args: ReproduceArgs) -> anyhow::Result<()> {
    // before anything is written: the report names the tree it was made from
    let commit = commit();
    if let Some(dir) = &args.submit {
        return submit(dir);
    }
    let seeds: Vec<u64> = parse_list("--seeds", &args.seeds)?;
    // a repeated seed would plan two runs into one folder, or count a model twice
    if let Some(s) = seeds
        .iter()
        .enumerate()
        .find_map(|(i, s)| seeds[..i].contains(s).then_some(s))
    {
        bail!("--seeds names seed {s} twice; name each seed once");
    }
    let budget = Budget {
        timesteps: args.timesteps,
        n_envs: args.n_envs,
    };
    if args.slurm {
        return write_plan(&SlurmRequest {
            seeds: &seeds,
            runs: &args.runs,
            budget,
            partition: args.partition.as_deref(),
            time: args.time.as_deref(),
            cpus: args.cpus,
        });
    }
    if args.plan {
        return print_plan(&seeds, &args.runs, &budget);
    }
    let p = Protocol {
        densities: parse_list("--densities", &args.densities)?,
        seeds,
        episodes: args.episodes,
    };
    crate::eval::SweepConfig {
        densities: p.densities.clone(),
        seeds: p.seeds.clone(),
        episodes: p.episodes,
        ..Default::default()
    }
    .validate()?;
    let device: DeviceKind = args.device.parse().map_err(anyhow::Error::msg)?;
    let explicit = parse_agents(args.agents.as_deref())?;
    let agents = explicit.clone().unwrap_or_else(|| Agent::ALL.to_vec());

    let sets = model_sets(
        &args.models,
        args.authors.as_deref(),
        &agents,
        explicit.is_some(),
        &p.seeds,
        device,
    )?;
    prepare_output(&args.out)?;
    if sets.len() > 1 {
        prepare_output(&args.out.join("authors"))?;
    }

    let total = total_episodes(&sets, &p);
    let bar = ProgressBar::new(total as u64).with_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} episodes ({per_sec}, eta {eta})",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let (results, secs) = evaluate(&sets, &p, &|| bar.inc(1))?;
    bar.finish_and_clear();
    write_tables(&args.out, &sets, &results, &p.seeds)?;
    let command = std::env::args().skip(1).collect::<Vec<_>>().join(" ");
    write_report(
        &args.out,
        &RunRecord {
            commit: &commit,
            command: &command,
            total,
            secs,
        },
        &sets,
        &results,
        &p,
    )?;
    print_outcome(&args.out, total, secs, &sets, &results, &p.seeds);
    Ok(())
}

/// `--plan`: one `throng train` command per line for the models behind the tables.
fn print_plan(seeds: &[u64], runs: &Path, budget: &Budget) -> anyhow::Result<()> {
    if seeds.is_empty() {
        bail!("the seed list is empty; pass e.g. --seeds 42");
    }
    if budget.timesteps == Some(0) || budget.n_envs == Some(0) {
        bail!("--timesteps and --n-envs must be at least 1");
    }
    for line in plan(seeds, Path::new("assets/configs"), runs, budget) {
        println!("{line}");
    }
    Ok(())
}

/// The agents left out (stderr), then the one-line outcome (stdout).
fn print_outcome(
    out: &Path,
    total: usize,
    secs: f64,
    sets: &[Resolved],
    results: &[Vec<Row>],
    seeds: &[u64],
) {
    for s in sets {
        for (a, why) in &s.absent {
            eprintln!(
                "note: {} left out ({}): {why}",
                a.paper_name(),
                s.set.label()
            );
        }
    }
    let marked: usize = results.iter().map(|r| outliers(r, seeds).len()).sum();
    println!(
        "{total} episodes in {secs:.1} s ({:.0} episodes/s); {marked} cells outside the authors' spread; report: {}",
        total as f64 / secs.max(1e-9),
        out.join("REPORT.md").display()
    );
}
