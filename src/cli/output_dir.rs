//! The output folder of a command (`--out`, `--recordings`): created and proved writable before
//! any work, so a bad path fails first.

use crate::eval::EvalError;
use std::path::Path;

/// Creates `dir` and proves it writable, so a bad `--out` fails before the sweep.
pub fn prepare_output(dir: &Path) -> Result<(), EvalError> {
    let err = |cause| EvalError::Output {
        path: dir.to_path_buf(),
        cause,
    };
    std::fs::create_dir_all(dir).map_err(err)?;
    let probe = dir.join(format!(".throng-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(err)?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}
