//! Why training stopped early or could not start; each message names the problem and the fix.

use crate::env::EnvError;
use crate::rl::checkpoint::error::CheckpointError;
use std::path::{Path, PathBuf};

/// Why training stopped early or could not start.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// The env configuration is invalid.
    #[error("training env: {cause}")]
    Env {
        /// Why.
        cause: EnvError,
    },
    /// A checkpoint could not be written or read.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// A file could not be written.
    #[error("{}: {cause}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        cause: std::io::Error,
    },
    /// `--resume` without a periodic checkpoint.
    #[error("nothing to resume in {}: no periodic/ checkpoint; run without --resume first", .path.display())]
    NothingToResume {
        /// The output folder.
        path: PathBuf,
    },
    /// The optimiser state could not be saved or loaded.
    #[error("optimizer state {}: {reason}", .path.display())]
    Optimizer {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Bad settings.
    #[error("{0}")]
    Config(String),
    /// An update's loss left the finite numbers.
    #[error(
        "update {update} gave a non-finite loss (policy {policy_loss}, value {value_loss}): extreme kinematics limits, rewards or a learning rate too large are the likely cause; periodic/ keeps the last good checkpoint"
    )]
    NonFinite {
        /// The update (1-based).
        update: usize,
        /// Its policy loss.
        policy_loss: f64,
        /// Its value loss.
        value_loss: f64,
    },
}

pub(crate) fn io(path: &Path) -> impl Fn(std::io::Error) -> TrainError + '_ {
    move |cause| TrainError::Io {
        path: path.to_path_buf(),
        cause,
    }
}
