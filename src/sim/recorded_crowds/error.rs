//! Why a recording was refused: one line naming the file and the problem.

use std::path::PathBuf;

/// A refused recording file.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The file cannot be read.
    #[error("{}: cannot read the recording: {cause}", .path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error (in the message, not a separate cause: one line, said once).
        cause: std::io::Error,
    },
    /// The file is not one throng knows the clock of.
    #[error("{}: not a known recording (its clock is unknown); known files: {known}", .path.display())]
    Unknown {
        /// The file.
        path: PathBuf,
        /// The known file names.
        known: String,
    },
    /// The file's bytes differ from the known file's.
    #[error("{}: SHA-256 is {found}, not {expected} of the published {name}; the data file was altered", .path.display())]
    Checksum {
        /// The file.
        path: PathBuf,
        /// Its name.
        name: String,
        /// What the file hashes to.
        found: String,
        /// What the known file hashes to.
        expected: String,
    },
    /// A line breaks the format or its rules.
    #[error("{}:{line}: {problem}", .path.display())]
    Invalid {
        /// The file.
        path: PathBuf,
        /// 1-based line (0: the file as a whole).
        line: usize,
        /// What is wrong.
        problem: String,
    },
}
