//! `metrics.csv`, one row per update. On `--resume` it continues exactly from the checkpoint:
//! the rows a killed run wrote after its last periodic checkpoint are dropped (the resumed run
//! writes them again), so no update is ever counted twice.

use std::fs::File;
use std::io::Write;
use std::path::Path;

/// Opens `path` for appending update rows. `resume_after: Some(u)`: keep the header and rows of
/// updates ≤ `u` (a row cut short by a kill is dropped too), rewritten by temp + rename so a
/// crash leaves the old file or the new one; `None`: start a new file.
///
/// # Errors
/// The file cannot be read or written.
pub fn open_metrics(
    path: &Path,
    resume_after: Option<usize>,
) -> std::io::Result<csv::Writer<File>> {
    let kept = match resume_after {
        Some(updates) if path.exists() => {
            Some(rows_up_to(&std::fs::read_to_string(path)?, updates))
        }
        _ => None,
    };
    if let Some(text) = &kept {
        let tmp = path.with_file_name(format!(
            ".{}.tmp{}",
            path.file_name()
                .map_or("metrics.csv".into(), |n| n.to_string_lossy()),
            std::process::id()
        ));
        let mut f = File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
    }
    let f = std::fs::OpenOptions::new()
        .create(true)
        .append(kept.is_some())
        .write(true)
        .truncate(kept.is_none())
        .open(path)?;
    // The header is written with the first record, unless the kept file has it.
    Ok(csv::WriterBuilder::new()
        .has_headers(kept.as_ref().is_none_or(String::is_empty))
        .from_writer(f))
}

/// The header and the complete rows of updates ≤ `updates` (first column: update index).
fn rows_up_to(text: &str, updates: usize) -> String {
    let mut lines = text.split_inclusive('\n');
    let Some(header) = lines.next().filter(|h| h.ends_with('\n')) else {
        return String::new();
    };
    let fields = header.split(',').count();
    let mut out = header.to_string();
    let mut last = 0;
    for line in lines {
        let complete = line.ends_with('\n') && line.split(',').count() == fields;
        let update = line.split(',').next().and_then(|u| u.parse::<usize>().ok());
        // NOTE: `> last` also drops the repeats older builds appended on resume.
        if let Some(u) = update.filter(|u| complete && *u <= updates && *u > last) {
            out.push_str(line);
            last = u;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_past_the_checkpoint_and_a_cut_row_are_dropped() {
        let text = "update,x\n1,0.5\n2,0.25\n3,0.1\n4,0";
        assert_eq!(rows_up_to(text, 2), "update,x\n1,0.5\n2,0.25\n");
        assert_eq!(rows_up_to(text, 9), "update,x\n1,0.5\n2,0.25\n3,0.1\n");
        assert_eq!(rows_up_to("upd", 3), "");
        assert_eq!(
            rows_up_to("u,v\n1,a\n2,b\n1,a\n2,b\n", 2),
            "u,v\n1,a\n2,b\n"
        );
    }
}
