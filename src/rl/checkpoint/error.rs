//! Why a checkpoint could not be read or written; each message names the problem and the fix.

use crate::rl::checkpoint::pickle::PickleError;
use crate::rl::networks::state_dict::StateDictError;
use std::path::{Path, PathBuf};

/// The first line of `s`, at most 200 characters: text from a file or a library goes into an
/// error that must stay one short line.
pub fn one_line(s: &str) -> String {
    let line = s.lines().next().unwrap_or_default();
    match line.char_indices().nth(200) {
        Some((i, _)) => format!("{}…", &line[..i]),
        None => line.to_string(),
    }
}

/// A checkpoint problem.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// A file could not be read or written.
    #[error("{}: {cause}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error (the message includes it).
        cause: std::io::Error,
    },
    /// Not a zip archive, or a damaged one.
    #[error("{} is not a readable SB3 zip ({cause}); pass the best_model.zip SB3 saved", .path.display())]
    Zip {
        /// The file.
        path: PathBuf,
        /// The zip error.
        cause: zip::result::ZipError,
    },
    /// A member SB3 always writes is absent.
    #[error("{} has no '{member}'; this is not a Stable-Baselines3 checkpoint", .path.display())]
    MissingMember {
        /// The archive.
        path: PathBuf,
        /// The member.
        member: &'static str,
    },
    /// `policy.pth` could not be parsed.
    #[error("cannot read policy.pth in {}: {reason}", .path.display())]
    Torch {
        /// The archive.
        path: PathBuf,
        /// What the reader said.
        reason: String,
    },
    /// A tensor is not float32.
    #[error("tensor '{}' is {dtype}, expected float32; only float32 policies are supported", one_line(.name))]
    Dtype {
        /// The tensor.
        name: String,
        /// Its dtype.
        dtype: String,
    },
    /// A pickle could not be parsed.
    #[error("{}: {cause}", .path.display())]
    Pickle {
        /// The file.
        path: PathBuf,
        /// The parse error.
        cause: PickleError,
    },
    /// The VecNormalize pickle lacks what the normaliser needs.
    #[error("{}: {reason}; pass the VecNormalize pickle saved with the model (best_vecnorm.pkl)", .path.display())]
    VecNormalize {
        /// The file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
    /// The SB3 `data` member is not the expected JSON.
    #[error("{}: bad 'data' member: {reason}", .path.display())]
    Data {
        /// The archive.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The SB3 zip holds a network throng does not have.
    #[error("{}: {reason}", .path.display())]
    UnsupportedNetwork {
        /// The archive.
        path: PathBuf,
        /// Which class, and what is supported.
        reason: String,
    },
    /// The tensors do not fit the supported architecture.
    #[error(transparent)]
    StateDict(#[from] StateDictError),
    /// A throng checkpoint folder is incomplete or of another version.
    #[error("{} is not a throng checkpoint: {reason}", .path.display())]
    NotACheckpoint {
        /// The folder.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A file or zip member is larger than any real checkpoint's (a zip bomb, or not a
    /// checkpoint): refused before it is read.
    #[error("{}: {what} is larger than the {limit_mib} MiB limit (a real checkpoint's parts are under 1 MiB); this is not a checkpoint throng can read", .path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// Which part.
        what: String,
        /// The limit, MiB.
        limit_mib: u64,
    },
    /// burn's store failed.
    #[error("{}: cannot store the network: {reason}", .path.display())]
    Store {
        /// The file.
        path: PathBuf,
        /// What burn said.
        reason: String,
    },
}

/// Maps an I/O error on `path` to [`CheckpointError::Io`].
pub(crate) fn io_err(path: &Path) -> impl Fn(std::io::Error) -> CheckpointError + '_ {
    move |cause| CheckpointError::Io {
        path: path.to_path_buf(),
        cause,
    }
}
