//! Why a recording could not be made or written; each message names the problem and the fix.

use crate::env::EnvError;
use crate::eval::EvalError;
use rerun::external::re_log_encoding::EncodeError;
use std::path::PathBuf;

/// A failed recording.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The Rerun SDK refused to build the recording stream or a chunk.
    #[error("Rerun could not build the recording: {0}; please report this as a throng bug")]
    Stream(#[from] rerun::RecordingStreamError),
    /// A chunk could not be built from the columns.
    #[error("Rerun could not build a chunk: {0}; please report this as a throng bug")]
    Chunk(#[from] rerun::log::ChunkError),
    /// An archetype could not be serialised to Arrow.
    #[error("Rerun could not serialise the data: {0}; please report this as a throng bug")]
    Serialize(#[from] rerun::SerializationError),
    /// The messages could not be encoded as an `.rrd` stream.
    #[error("Rerun could not encode the .rrd: {0}; please report this as a throng bug")]
    Encode(#[from] EncodeError),
    /// The output file or folder cannot be written.
    #[error("cannot write {}; choose another --out", .path.display())]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The environment of the episode could not be built.
    #[error("density {density} cannot be simulated")]
    Env {
        /// The density.
        density: usize,
        /// Why.
        source: EnvError,
    },
    /// The evaluation sweep behind the recordings failed.
    #[error(transparent)]
    Eval(#[from] EvalError),
    /// A replay did not reproduce the sweep's episode (an internal invariant: replay is
    /// deterministic).
    #[error(
        "replaying density {density}, seed {seed}, episode {episode} did not reproduce the sweep; please report this as a throng bug"
    )]
    Diverged {
        /// Pedestrians.
        density: usize,
        /// Layout seed.
        seed: u64,
        /// Episode index.
        episode: usize,
    },
    /// The episode ended without its recorder being told (an internal invariant).
    #[error("episode {episode} was not recorded; please report this as a throng bug")]
    NotRecorded {
        /// The episode index.
        episode: usize,
    },
}
