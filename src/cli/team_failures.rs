//! `--record-failures` with `--robots K` (eval, inspect): every policy's failed team episodes
//! recorded by replay, with an index naming the robot that failed first (docs/multi-robot.md).

use super::args::TriageArgs;
use super::output_dir::prepare_output;
use super::policy_args::policy_key;
use crate::eval::SweepConfig;
use crate::eval::multi_robot::TeamCell;
use crate::eval::policy::PolicySpec;
use crate::viz::team_triage::record_team_failures;
use anyhow::Context;

/// Records every policy's failed team episodes of `cells` (at most `--max-failures` per
/// density) into `--recordings/<agent>_robots{K}/`, with `index.md` and `index.csv`.
///
/// # Errors
/// A folder or file that cannot be written, or a replay that differs from the sweep.
pub fn record_failures(
    policies: &[String],
    specs: &[Box<dyn PolicySpec>],
    cfg: &SweepConfig,
    cells: &[TeamCell],
    triage: &TriageArgs,
    robots: usize,
) -> anyhow::Result<()> {
    for (p, spec) in policies.iter().zip(specs) {
        let key = policy_key(p)?;
        let dir = triage.recordings.join(format!(
            "{}_robots{robots}",
            spec.name().to_ascii_lowercase()
        ));
        prepare_output(&dir)?;
        let mine: Vec<&TeamCell> = cells.iter().filter(|c| c.agent == spec.name()).collect();
        let recorded =
            record_team_failures(spec.as_ref(), &key, cfg, &mine, triage.max_failures, &dir)
                .with_context(|| format!("recording the failures of {}", spec.name()))?;
        println!(
            "{}: {} failed team episodes recorded; index: {}",
            spec.name(),
            recorded.len(),
            dir.join("index.md").display()
        );
    }
    Ok(())
}
