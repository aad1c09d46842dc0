//! Why a scenario file was rejected: one line naming the file, the key and the problem.

use std::path::PathBuf;

/// A rejected scenario file. Every message is one line: `file: key: problem; fix`.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ScenarioFileError {
    /// The file cannot be read.
    #[error("{}: cannot read the scenario file", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not TOML of this schema (syntax, unknown key, wrong type, missing key).
    #[error("{}:{line}: {message}", .path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line of the offending key or value (0 if unknown).
        line: usize,
        /// toml's message, on one line.
        message: String,
    },
    /// A key has a value the simulator cannot use.
    #[error("{}: {key}: {problem}", .path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Dotted key, e.g. `ped_group[1].spawn`.
        key: String,
        /// What is wrong and how to fix it.
        problem: String,
    },
}
