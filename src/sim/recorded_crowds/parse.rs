//! The text format `frame ped_id x y` (whitespace-separated, one row per pedestrian per
//! sampled frame, metres): parsed and checked row by row.

use super::error::RecordingError;
use std::collections::HashSet;
use std::path::Path;

/// Largest coordinate magnitude accepted, m: the scenes are tens of metres across, and a
/// finite but absurd position (1e308) would overflow speeds and the simulator's f32.
pub const MAX_COORDINATE_M: f64 = 1e5;

/// One row of a recording file.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Video frame.
    pub frame: f64,
    /// Pedestrian id.
    pub ped: i64,
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
}

/// Parses a recording's text; `path` names it in messages. Frames must be non-decreasing, no
/// pedestrian may appear twice in one frame, every value must be finite, frames and ids whole
/// numbers, coordinates within ±[`MAX_COORDINATE_M`].
///
/// # Errors
/// The first broken rule, with its line.
pub fn parse_rows(text: &str, path: &Path) -> Result<Vec<Row>, RecordingError> {
    let bad = |line: usize, problem: String| RecordingError::Invalid {
        path: path.to_path_buf(),
        line,
        problem,
    };
    let mut rows = Vec::new();
    let mut in_frame: HashSet<i64> = HashSet::new();
    for (i, line) in text.lines().enumerate() {
        let n = i + 1;
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 4 {
            return Err(bad(
                n,
                format!(
                    "expected 4 numbers `frame ped_id x y`, found {}",
                    fields.len()
                ),
            ));
        }
        let mut v = [0.0f64; 4];
        for (k, (name, field)) in ["frame", "ped_id", "x", "y"]
            .iter()
            .zip(&fields)
            .enumerate()
        {
            let x: f64 = field
                .parse()
                .map_err(|_| bad(n, format!("{name} '{field}' is not a number")))?;
            if !x.is_finite() {
                return Err(bad(n, format!("{name} is {x}; values must be finite")));
            }
            v[k] = x;
        }
        let [frame, ped, x, y] = v;
        if x.abs().max(y.abs()) > MAX_COORDINATE_M {
            return Err(bad(
                n,
                format!("position ({x}, {y}) m lies beyond ±{MAX_COORDINATE_M} m"),
            ));
        }
        if frame < 0.0 || frame.fract() != 0.0 || ped.fract() != 0.0 {
            return Err(bad(
                n,
                format!("frame {frame} and ped_id {ped} must be whole numbers, the frame ≥ 0"),
            ));
        }
        if let Some(last) = rows.last().map(|r: &Row| r.frame) {
            if frame < last {
                return Err(bad(
                    n,
                    format!("frame {frame} comes after frame {last}; frames must be sorted"),
                ));
            }
            if frame > last {
                in_frame.clear();
            }
        }
        let ped = ped as i64;
        if !in_frame.insert(ped) {
            return Err(bad(
                n,
                format!("pedestrian {ped} appears twice in frame {frame}"),
            ));
        }
        rows.push(Row { frame, ped, x, y });
    }
    if rows.is_empty() {
        return Err(bad(0, "holds no rows".into()));
    }
    Ok(rows)
}
