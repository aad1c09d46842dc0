//! Limits on what a checkpoint reader takes from a file it did not write: no zip member,
//! pickle or tensor larger than [`MAX_MEMBER_BYTES`] is read.

use crate::rl::checkpoint::error::{CheckpointError, io_err};
use std::io::Read;
use std::path::Path;

/// Largest zip member, pickle or tensor data read: 16 MiB. The supported MLP's `policy.pth` is
/// 99 KB and its `data` 96 KB; the largest member of the authors' checkpoints (DS-RNN's
/// `policy.optimizer.pth`, not read) is 0.7 MB. Anything bigger is refused before it is read.
pub const MAX_MEMBER_BYTES: u64 = 16 << 20;

/// Reads all of `r`, refusing more than [`MAX_MEMBER_BYTES`] (`what` names it in the error).
pub(crate) fn read_limited(
    r: impl Read,
    path: &Path,
    what: &str,
    declared: u64,
) -> Result<Vec<u8>, CheckpointError> {
    let too_large = || CheckpointError::TooLarge {
        path: path.to_path_buf(),
        what: what.to_string(),
        limit_mib: MAX_MEMBER_BYTES >> 20,
    };
    if declared > MAX_MEMBER_BYTES {
        return Err(too_large());
    }
    let mut buf = Vec::new();
    r.take(MAX_MEMBER_BYTES + 1)
        .read_to_end(&mut buf)
        .map_err(io_err(path))?;
    if buf.len() as u64 > MAX_MEMBER_BYTES {
        return Err(too_large());
    }
    Ok(buf)
}
