//! Files written whole or not at all (a temporary file beside the target, then a rename), and the
//! number format the authors' CSVs use.

use super::error::EvalError;
use std::path::{Path, PathBuf};

/// A float as Python's `repr` writes it (`1.0`, `0.95`, `0.4017126726938257`), so the authors'
/// scripts and ours read identical text.
pub fn py_float(x: f64) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf".into() } else { "-inf".into() };
    }
    let s = format!("{x}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

/// Writes `path` through a temporary file in the same folder, renamed at the end, so a reader
/// never sees half a file.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), EvalError>,
) -> Result<(), EvalError> {
    let tmp = tmp_path(path);
    match write(&tmp) {
        Ok(()) => std::fs::rename(&tmp, path).map_err(|cause| EvalError::Output {
            path: path.to_path_buf(),
            cause,
        }),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

/// Writes `text` to `path` via [`write_atomic`] (temp file, then rename).
///
/// # Errors
/// The file cannot be written.
pub fn write_text(path: &Path, text: &str) -> Result<(), EvalError> {
    write_atomic(path, |tmp| {
        std::fs::write(tmp, text).map_err(|cause| EvalError::Output {
            path: path.to_path_buf(),
            cause,
        })
    })
}

fn tmp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // NOTE: the extension stays last: the PNG encoder picks its format from it.
    path.with_file_name(format!(".tmp{}-{name}", std::process::id()))
}

/// Wraps a CSV error with the file it was writing.
pub(crate) fn csv_err(path: &Path) -> impl Fn(csv::Error) -> EvalError + '_ {
    move |cause| EvalError::Csv {
        path: path.to_path_buf(),
        cause,
    }
}

/// Flushes a CSV writer of `path`, naming the file on failure.
pub(crate) fn flush_csv<W: std::io::Write>(
    w: &mut csv::Writer<W>,
    path: &Path,
) -> Result<(), EvalError> {
    w.flush().map_err(|cause| EvalError::Output {
        path: path.to_path_buf(),
        cause,
    })
}

/// `name` as a plain file or folder name: every character other than an ASCII letter, a digit,
/// `-` and `_` written as `_`.
pub fn plain_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The file in a results folder that names the command which wrote it.
pub const RUN_MARKER: &str = ".throng-run";

/// Whose results a folder holds, before a command writes its own into it.
#[derive(Debug, PartialEq, Eq)]
pub enum FolderClaim {
    /// Absent or empty: the command's own from now on.
    New,
    /// The same command wrote it: its results are replaced.
    Same,
    /// Another command wrote it (its command line), or files throng did not mark (`None`).
    Other(Option<String>),
}

/// Reads whose results `dir` holds, for `command` (the arguments after `throng`).
pub fn folder_claim(dir: &Path, command: &str) -> FolderClaim {
    let Ok(mut entries) = std::fs::read_dir(dir) else {
        return FolderClaim::New;
    };
    if entries.next().is_none() {
        return FolderClaim::New;
    }
    match std::fs::read_to_string(dir.join(RUN_MARKER)) {
        Ok(text) if text.trim() == command.trim() => FolderClaim::Same,
        Ok(text) => FolderClaim::Other(Some(text.trim().to_string())),
        Err(_) => FolderClaim::Other(None),
    }
}

/// Marks `dir` as written by `command`.
///
/// # Errors
/// The marker cannot be written.
pub fn mark_folder(dir: &Path, command: &str) -> Result<(), EvalError> {
    write_text(&dir.join(RUN_MARKER), &format!("{}\n", command.trim()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_is_claimed_by_the_command_that_wrote_it() {
        let dir = std::env::temp_dir().join(format!("throng-claim-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        assert_eq!(folder_claim(&dir, "eval --policy orca"), FolderClaim::New);
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(folder_claim(&dir, "eval --policy orca"), FolderClaim::New);
        std::fs::write(dir.join("per_seed.csv"), "x").unwrap();
        assert_eq!(
            folder_claim(&dir, "eval --policy orca"),
            FolderClaim::Other(None)
        );
        mark_folder(&dir, "eval --policy orca").unwrap();
        assert_eq!(folder_claim(&dir, "eval --policy orca"), FolderClaim::Same);
        assert_eq!(
            folder_claim(&dir, "eval --policy sfm"),
            FolderClaim::Other(Some("eval --policy orca".into()))
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn floats_are_written_as_python_does() {
        assert_eq!(py_float(1.0), "1.0");
        assert_eq!(py_float(0.95), "0.95");
        assert_eq!(py_float(23.9), "23.9");
        assert_eq!(py_float(0.4017126726938257), "0.4017126726938257");
        assert_eq!(py_float(0.0), "0.0");
    }
}
