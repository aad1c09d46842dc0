//! `throng reproduce` as library steps: every agent's models found and loaded (throng's and,
//! optionally, the authors'), the paper's three tables evaluated, and their CSVs, figures and
//! `REPORT.md` written. The command line only parses its flags and prints the outcome.

use super::model_sets::{Found, ModelSet};
use super::resolve::resolve_policy;
use crate::eval::baselines::BaselineSpec;
use crate::eval::output_files::write_text;
use crate::eval::reproduce::csv_out::{write_summary, write_table};
use crate::eval::reproduce::figures::{FigureData, figure_list, write_figures};
use crate::eval::reproduce::report::{Section, report_markdown};
use crate::eval::reproduce::run::episode_count;
use crate::eval::reproduce::{Agent, Entry, Protocol, Row, Table, run_all};
use crate::rl::DeviceKind;
use anyhow::{Context, bail};
use std::path::Path;
use std::time::Instant;

/// One model set, resolved: its policies and the agents it lacks.
pub struct Resolved {
    /// Where the models are, and how they are laid out.
    pub set: ModelSet,
    /// Every policy to evaluate, with its agent and model seed.
    pub entries: Vec<Entry>,
    /// The agents the set lacks, each with why.
    pub absent: Vec<(Agent, String)>,
}

/// Loads every learned model of `set` (analytic agents only where `analytic`); every problem is
/// reported before any episode runs.
pub fn resolve(
    set: ModelSet,
    agents: &[Agent],
    explicit: bool,
    analytic: bool,
    seeds: &[u64],
    device: DeviceKind,
) -> anyhow::Result<Resolved> {
    let mut entries = Vec::new();
    let mut absent = Vec::new();
    for &a in agents {
        if let Some(kind) = a.analytic() {
            if analytic {
                entries.push(Entry {
                    agent: a,
                    model_seed: None,
                    spec: Box::new(BaselineSpec::new(kind)),
                });
            }
            continue;
        }
        match set.find(a, seeds).map_err(anyhow::Error::msg)? {
            Found::All(paths) => {
                for (path, &s) in paths.iter().zip(seeds) {
                    let spec = resolve_policy(path, Some(a.paper_name()), device)
                        .with_context(|| format!("{} seed {s}", a.paper_name()))?;
                    entries.push(Entry {
                        agent: a,
                        model_seed: Some(s),
                        spec,
                    });
                }
            }
            Found::Absent(why) if explicit => {
                bail!("{why}; train it (see 'throng reproduce --plan') or leave it out of --agents")
            }
            Found::Absent(why) => absent.push((a, why)),
        }
    }
    Ok(Resolved {
        set,
        entries,
        absent,
    })
}

/// The commit the binary runs from (`git rev-parse`), marked when the tree has uncommitted
/// changes; the report names it.
pub fn commit() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(c) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{c} (with uncommitted changes)")
            } else {
                c
            }
        }
        None => format!("unknown (throng {})", env!("CARGO_PKG_VERSION")),
    }
}

/// The model sets to evaluate: throng's under `models` (with the analytic agents), then the
/// authors' under `authors` when given.
///
/// # Errors
/// A folder that is not there or not laid out as a model set, a model that does not load, or
/// no agent to evaluate at all.
pub fn model_sets(
    models: &Path,
    authors: Option<&Path>,
    agents: &[Agent],
    explicit: bool,
    seeds: &[u64],
    device: DeviceKind,
) -> anyhow::Result<Vec<Resolved>> {
    if !models.is_dir() {
        bail!(
            "--models {}: no such folder; pass the folder holding <agent>/seed_<s>/ (default assets/policies)",
            models.display()
        );
    }
    let mut sets = vec![resolve(
        ModelSet::Throng(models.to_path_buf()),
        agents,
        explicit,
        true,
        seeds,
        device,
    )?];
    if let Some(dir) = authors {
        if !["runs_PSS_fix", "runs_PSS_baseline_v0"]
            .iter()
            .any(|r| dir.join(r).is_dir())
        {
            bail!(
                "--authors {}: holds neither runs_PSS_fix/ nor runs_PSS_baseline_v0/; pass the root of the authors' repository",
                dir.display()
            );
        }
        sets.push(resolve(
            ModelSet::Authors(dir.to_path_buf()),
            agents,
            explicit,
            false,
            seeds,
            device,
        )?);
    }
    if sets.iter().all(|s| s.entries.is_empty()) {
        bail!("no agent to evaluate; see the models layout in 'throng reproduce --help'");
    }
    Ok(sets)
}

/// The episodes every set's evaluation runs.
pub fn total_episodes(sets: &[Resolved], p: &Protocol) -> usize {
    sets.iter().map(|s| episode_count(&s.entries, p)).sum()
}

/// Every set's episodes, `on_episode` called after each: the rows of each set and the wall time
/// in seconds.
///
/// # Errors
/// An episode that fails (a policy that does not fit the world).
pub fn evaluate(
    sets: &[Resolved],
    p: &Protocol,
    on_episode: &(dyn Fn() + Sync),
) -> anyhow::Result<(Vec<Vec<Row>>, f64)> {
    let start = Instant::now();
    let mut results: Vec<Vec<Row>> = Vec::new();
    for s in sets {
        results.push(run_all(&s.entries, p, on_episode)?);
    }
    let secs = start.elapsed().as_secs_f64();
    // the analytic agents are the same whoever trained the learned ones
    if results.len() > 1 {
        let analytic: Vec<Row> = results[0]
            .iter()
            .filter(|r| r.agent.analytic().is_some())
            .cloned()
            .collect();
        results[1].extend(analytic);
    }
    Ok((results, secs))
}

/// Each set's CSVs, `summary.csv` and figures: throng's in `out`, the authors' in
/// `out/authors`.
///
/// # Errors
/// A file that cannot be written.
pub fn write_tables(
    out: &Path,
    sets: &[Resolved],
    results: &[Vec<Row>],
    seeds: &[u64],
) -> anyhow::Result<()> {
    for (i, (s, rows)) in sets.iter().zip(results).enumerate() {
        let dir = if i == 0 {
            out.to_path_buf()
        } else {
            out.join("authors")
        };
        for t in Table::ALL {
            write_table(&dir, rows, t)?;
        }
        write_summary(&dir, rows, seeds)?;
        if !rows.is_empty() {
            write_figures(&dir, &FigureData { rows, seeds })
                .with_context(|| format!("figures of {}", s.set.label()))?;
        }
    }
    Ok(())
}

/// What the report's header says of the run that made it.
#[derive(Clone, Copy, Debug)]
pub struct RunRecord<'a> {
    /// The tree it ran from ([`commit`]).
    pub commit: &'a str,
    /// The command line after `throng`.
    pub command: &'a str,
    /// Episodes run.
    pub total: usize,
    /// Wall time of the evaluation, s.
    pub secs: f64,
}

/// `REPORT.md`: the run's header, the figures and one section per set.
///
/// # Errors
/// The report cannot be written.
pub fn write_report(
    out: &Path,
    run: &RunRecord<'_>,
    sets: &[Resolved],
    results: &[Vec<Row>],
    p: &Protocol,
) -> anyhow::Result<()> {
    let RunRecord {
        commit,
        command,
        total,
        secs,
    } = *run;
    let header = format!(
        "- commit: `{}`\n- command: `throng {}`\n- wall time: {secs:.1} s for {total} episodes \
         ({:.0} episodes/s, {} threads)\n- protocol: random scenario, N = {:?}, seeds {:?}, {} \
         episodes per cell; each learned model on its own layout seed (docs/reference-mode.md §12.1), ORCA and SFM \
         on every seed; deterministic actions\n",
        commit,
        command,
        total as f64 / secs.max(1e-9),
        rayon::current_num_threads(),
        p.densities,
        p.seeds,
        p.episodes,
    );
    let sections: Vec<Section<'_>> = sets
        .iter()
        .zip(results)
        .enumerate()
        .map(|(i, (s, rows))| Section {
            heading: format!(
                "{} ({}{})",
                if i == 0 {
                    "Models trained by throng"
                } else {
                    "The authors' checkpoints, evaluated by throng"
                },
                s.set.dir().display(),
                if i == 0 { "" } else { "; CSVs in authors/" }
            ),
            rows,
            absent: &s.absent,
        })
        .collect();
    let figures = match results.iter().position(|r| !r.is_empty()) {
        Some(0) => figure_list(&FigureData {
            rows: &results[0],
            seeds: &p.seeds,
        }),
        _ => Vec::new(),
    };
    let report = report_markdown(&header, &figures, &sections, &p.seeds);
    write_text(&out.join("REPORT.md"), &report)?;
    Ok(())
}
