//! The `--scenario` value: a built-in scenario name, or a scenario file (a `.toml` path).

use crate::sim::builtin_scenarios::Scenario;
use crate::sim::scenario_files::{ScenarioFile, is_scenario_path, load_scenario_file};
use std::sync::Arc;

/// Resolves `--scenario`: `random`, `circle`, `corridor`, `intersection`, or a path to a
/// `throng.scenario/1` file, loaded and validated here so a bad file fails before any work.
///
/// # Errors
/// An unknown name, or the file's one-line validation error.
pub fn resolve_scenario(value: &str) -> anyhow::Result<(Scenario, Option<Arc<ScenarioFile>>)> {
    if is_scenario_path(value) {
        let file = load_scenario_file(std::path::Path::new(value))?;
        return Ok((Scenario::Random, Some(Arc::new(file))));
    }
    let scenario: Scenario = value.parse().map_err(|e: String| {
        anyhow::anyhow!("{e}, or a scenario file such as assets/scenarios/doorway.toml")
    })?;
    Ok((scenario, None))
}
