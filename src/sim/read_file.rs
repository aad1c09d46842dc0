//! Reading a file a user names: only a regular file is opened, so a FIFO, a device or a folder
//! given as a crowd, scenario or recording file is refused at once instead of blocking the read.

use std::io;
use std::path::Path;

/// Refuses what is not a regular file (after following links).
///
/// # Errors
/// The path cannot be inspected, or names a FIFO, socket, device or folder.
pub fn check_regular(path: &Path) -> io::Result<()> {
    let meta = std::fs::metadata(path)?;
    if meta.is_file() {
        Ok(())
    } else {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            if meta.is_dir() {
                "a folder, not a file"
            } else {
                "not a regular file (a FIFO, socket or device); pass a plain file"
            },
        ))
    }
}

/// The bytes of a regular file.
///
/// # Errors
/// As [`check_regular`], or the read fails.
pub fn read_regular(path: &Path) -> io::Result<Vec<u8>> {
    check_regular(path)?;
    std::fs::read(path)
}

/// The text of a regular file.
///
/// # Errors
/// As [`check_regular`], or the read fails or is not UTF-8.
pub fn read_regular_to_string(path: &Path) -> io::Result<String> {
    check_regular(path)?;
    std::fs::read_to_string(path)
}

/// Where a TOML error is and what it says, on one line: `line N, key `k`: message`, the key
/// read off the line the error points at (`k = …`), left out where there is none.
pub fn toml_error_line(text: &str, e: &toml::de::Error) -> (usize, String) {
    let start = e.span().map_or(0, |s| s.start.min(text.len()));
    let line = text[..start].matches('\n').count() + 1;
    let message = e.message().replace('\n', " ").trim().to_string();
    let key = text
        .lines()
        .nth(line - 1)
        .and_then(|l| l.split_once('='))
        .map(|(k, _)| k.trim())
        .filter(|k| !k.is_empty() && !k.starts_with('[') && !k.starts_with('#'));
    match key {
        Some(k) if !message.contains(k) => (line, format!("key `{k}`: {message}")),
        _ => (line, message),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_toml_error_names_its_line_and_key() {
        #[derive(serde::Deserialize, Debug)]
        #[allow(dead_code)]
        struct T {
            a: f64,
            b: f64,
        }
        let text = "a = 1.0\nb = \"0.5\"\n";
        let e = toml::from_str::<T>(text).unwrap_err();
        let (line, msg) = toml_error_line(text, &e);
        assert_eq!(line, 2, "{msg}");
        assert!(msg.starts_with("key `b`: invalid type"), "{msg}");
    }

    #[test]
    fn a_fifo_and_a_folder_are_refused_without_blocking() {
        let dir = std::env::temp_dir().join(format!("throng-fifo-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        assert!(
            read_regular(&dir)
                .unwrap_err()
                .to_string()
                .contains("folder")
        );
        #[cfg(unix)]
        {
            let fifo = dir.join("f");
            let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
            // SAFETY: a valid NUL-terminated path.
            assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
            let e = read_regular_to_string(&fifo).unwrap_err();
            assert!(e.to_string().contains("FIFO"), "{e}");
        }
        std::fs::write(dir.join("x"), "ok").unwrap();
        assert_eq!(read_regular_to_string(&dir.join("x")).unwrap(), "ok");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
