//! `--densities` / `--density` against `--scenario`: a built-in scenario takes the sizes, a
//! scenario file sets its own crowd.

use super::flag_list::parse_list;
use crate::sim::scenario_files::ScenarioFile;
use anyhow::bail;

/// The crowd sizes a command was asked for: a built-in scenario takes them (or the default),
/// a scenario file sets its own crowd, so a size given with one is an error, not ignored.
#[derive(Clone, Debug)]
pub struct Crowds {
    /// The flag, for the error line.
    pub flag: &'static str,
    /// What the user gave (`None`: the flag was left out).
    pub given: Option<Vec<usize>>,
    /// Without the flag, for built-in scenarios.
    pub default: Vec<usize>,
}

impl Crowds {
    /// From a comma-separated flag value (`None`: not given).
    ///
    /// # Errors
    /// A value that is not a list of counts (one line naming the flag).
    pub fn from_flag(
        flag: &'static str,
        value: Option<&str>,
        default: &str,
    ) -> anyhow::Result<Self> {
        Ok(Self {
            flag,
            given: value.map(|v| parse_list(flag, v)).transpose()?,
            default: parse_list(flag, default)?,
        })
    }

    /// The sweep's densities: the given or default ones, or a file's largest crowd (which
    /// labels its one cell).
    ///
    /// # Errors
    /// Sizes given with a scenario file.
    pub fn resolve(self, file: Option<&ScenarioFile>) -> anyhow::Result<Vec<usize>> {
        match (file, self.given) {
            (Some(f), Some(_)) if f.replay.is_some() => bail!(
                "{} cannot be combined with scenario file {}: its crowd is a recording (up to {} pedestrians at once); remove {}",
                self.flag,
                f.path.display(),
                f.max_pedestrians(),
                self.flag
            ),
            (Some(f), Some(_)) => bail!(
                "{} cannot be combined with scenario file {}: the file sets its own crowd (up to {} pedestrians); remove {}, or change the file's ped_group counts",
                self.flag,
                f.path.display(),
                f.max_pedestrians(),
                self.flag
            ),
            (Some(f), None) => Ok(vec![f.max_pedestrians()]),
            (None, given) => Ok(given.unwrap_or(self.default)),
        }
    }
}
