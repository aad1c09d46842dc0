//! Recording a finished sweep's failure episodes (collision, timeout, freezing), one folder of
//! recordings per policy: `throng inspect`, and `throng eval --record-failures`.

use super::args::TriageArgs;
use super::policy_args::policy_key;
use crate::eval::{CellResult, PolicySpec, SweepConfig};
use crate::viz::triage::{TriageConfig, TriageReport, triage};
use anyhow::{Context, bail};
use std::time::Instant;

/// Checks the triage flags before any work.
///
/// # Errors
/// A negative or non-finite freezing threshold.
pub fn triage_config(args: &TriageArgs) -> anyhow::Result<TriageConfig> {
    if !(args.freezing_threshold.is_finite() && args.freezing_threshold >= 0.0) {
        bail!(
            "--freezing-threshold must be a fraction of the steps (e.g. 0.2), got {}",
            args.freezing_threshold
        );
    }
    Ok(TriageConfig {
        max_per_density: args.max_failures,
        freezing_threshold: args.freezing_threshold,
    })
}

/// Records the failures of every policy of a finished sweep; `policies` are the `--policy`
/// values in the order of `specs`. Prints one line per policy.
///
/// # Errors
/// A recording or index cannot be written.
pub fn record_failures(
    policies: &[String],
    specs: &[Box<dyn PolicySpec>],
    cfg: &SweepConfig,
    cells: &[CellResult],
    args: &TriageArgs,
) -> anyhow::Result<Vec<TriageReport>> {
    let config = triage_config(args)?;
    let mut reports = Vec::new();
    for (p, spec) in policies.iter().zip(specs) {
        let key = policy_key(p)?;
        let dir = args.recordings.join(spec.name().to_ascii_lowercase());
        let start = Instant::now();
        let report = triage(spec.as_ref(), &key, cfg, cells, &config, &dir)
            .with_context(|| format!("recording the failures of {}", spec.name()))?;
        let bytes: usize = report.recorded.iter().map(|(_, w)| w.bytes).sum();
        println!(
            "{}: {} failures, {} recorded ({:.1} MiB) in {:.2} s; index: {}",
            spec.name(),
            report.found,
            report.recorded.len(),
            bytes as f64 / (1024.0 * 1024.0),
            start.elapsed().as_secs_f64(),
            report.dir.join("index.md").display()
        );
        reports.push(report);
    }
    Ok(reports)
}
