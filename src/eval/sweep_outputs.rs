//! A finished sweep's results folder: `per_seed.csv` (the authors' schema), `episodes.csv`,
//! `social.csv` and `summary.md` (the plots are [`super::plots`]).

use super::error::EvalError;
use super::output_files::write_atomic;
use super::results_csv::{write_episodes, write_per_seed};
use super::social_summary::write_social;
use super::statistics::BOOTSTRAP_RESAMPLES;
use super::sweep::{CellResult, SweepConfig};
use super::tables::summary_markdown;
use std::path::Path;

/// The line `summary.md` opens with: the protocol the sweep ran under, and the command that
/// reproduces it (`command`: the arguments after `throng eval`).
pub fn sweep_header(cfg: &SweepConfig, command: &str) -> String {
    format!(
        "Scenario {}, densities {:?}, seeds {:?}, {} episodes each; K-cap {}, {}; reference RNG. \
         Reproduce: `throng eval {command}`",
        cfg.scenario_name(),
        cfg.densities,
        cfg.seeds,
        cfg.episodes,
        cfg.obs.slots.k_cap,
        if cfg.obs.slots.sort_by_distance {
            "distance-sorted slots"
        } else {
            "index-ordered slots"
        },
    )
}

/// Writes the sweep's CSVs and `summary.md` into `out`; returns the summary.
///
/// # Errors
/// A file that cannot be written.
pub fn write_sweep_tables(
    out: &Path,
    cells: &[CellResult],
    cfg: &SweepConfig,
    header: &str,
) -> Result<String, EvalError> {
    write_per_seed(&out.join("per_seed.csv"), cells, cfg.scenario_name())?;
    write_episodes(&out.join("episodes.csv"), cells)?;
    write_social(&out.join("social.csv"), cells, cfg.scenario_name())?;
    let summary = summary_markdown(cells, header, BOOTSTRAP_RESAMPLES);
    let summary_path = out.join("summary.md");
    write_atomic(&summary_path, |tmp| {
        std::fs::write(tmp, &summary).map_err(|cause| EvalError::Output {
            path: summary_path.clone(),
            cause,
        })
    })?;
    Ok(summary)
}
