//! A scenario file read, validated and trial-sampled, and how a `--scenario` value names one.

use super::error::ScenarioFileError;
use super::model::ScenarioFile;
use super::validate::parse_scenario;
use std::path::Path;

/// Reads, validates and trial-samples a scenario file.
///
/// # Errors
/// The file cannot be read, or fails one of the checks in the module docs.
pub fn load_scenario_file(path: &Path) -> Result<ScenarioFile, ScenarioFileError> {
    let text = crate::sim::read_file::read_regular_to_string(path).map_err(|source| {
        ScenarioFileError::Read {
            path: path.to_path_buf(),
            source,
        }
    })?;
    parse_scenario(&text, path)
}

/// Whether a `--scenario` value names a file rather than a built-in scenario.
pub fn is_scenario_path(value: &str) -> bool {
    value.ends_with(".toml") || value.contains('/') || value.contains('\\')
}
