//! A whole recording: its pedestrians' tracks on the file's clock.

use super::catalogue::{FRAMES_PER_ROW, KNOWN_RECORDINGS, known_recording};
use super::error::RecordingError;
use super::parse::parse_rows;
use super::track::Track;
use glam::DVec2;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// A recorded crowd, metres and seconds since its first frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// File name, e.g. `crowds_zara01.txt`.
    pub name: String,
    /// Where it was read from.
    pub path: PathBuf,
    /// Seconds per row (the file's clock).
    pub row_period_s: f64,
    /// One track per pedestrian id, by first appearance.
    pub tracks: Vec<Track>,
    /// Time of the last frame, s.
    pub duration_s: f64,
    /// Lower-left corner of every recorded position, m.
    pub min: DVec2,
    /// Upper-right corner, m.
    pub max: DVec2,
}

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Reads a known recording: its file name picks its clock and its checksum, which the bytes
/// must match.
///
/// # Errors
/// The file is missing or unreadable, not a known recording, altered, or breaks the format.
pub fn load_recording(path: &Path) -> Result<Recording, RecordingError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let Some(known) = known_recording(&name) else {
        return Err(RecordingError::Unknown {
            path: path.to_path_buf(),
            known: KNOWN_RECORDINGS
                .iter()
                .map(|k| k.file_name)
                .collect::<Vec<_>>()
                .join(", "),
        });
    };
    let bytes =
        crate::sim::read_file::read_regular(path).map_err(|cause| RecordingError::Read {
            path: path.to_path_buf(),
            cause,
        })?;
    let found = sha256_hex(&bytes);
    if found != known.sha256 {
        return Err(RecordingError::Checksum {
            path: path.to_path_buf(),
            name,
            found,
            expected: known.sha256.to_string(),
        });
    }
    let text = String::from_utf8_lossy(&bytes);
    Recording::from_text(&text, path, known.row_period_s)
}

impl Recording {
    /// Builds a recording from its text on a clock of `row_period_s` seconds per row (no
    /// checksum: [`load_recording`] is the way in for files).
    ///
    /// # Errors
    /// The text breaks the format ([`parse_rows`]), or the period is not a positive number.
    pub fn from_text(text: &str, path: &Path, row_period_s: f64) -> Result<Self, RecordingError> {
        if !(row_period_s.is_finite() && row_period_s > 0.0) {
            return Err(RecordingError::Invalid {
                path: path.to_path_buf(),
                line: 0,
                problem: format!("row period {row_period_s} s must be a positive number"),
            });
        }
        let rows = parse_rows(text, path)?;
        let first = rows[0].frame;
        let mut order: Vec<i64> = Vec::new();
        let mut by_id: BTreeMap<i64, Track> = BTreeMap::new();
        let (mut min, mut max) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for r in &rows {
            let t = (r.frame - first) / FRAMES_PER_ROW * row_period_s;
            let p = DVec2::new(r.x, r.y);
            min = min.min(p);
            max = max.max(p);
            let track = by_id.entry(r.ped).or_insert_with(|| {
                order.push(r.ped);
                Track {
                    id: r.ped,
                    times: Vec::new(),
                    points: Vec::new(),
                }
            });
            track.times.push(t);
            track.points.push(p);
        }
        let last = rows[rows.len() - 1].frame;
        Ok(Self {
            name: path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            path: path.to_path_buf(),
            row_period_s,
            tracks: order.iter().filter_map(|id| by_id.remove(id)).collect(),
            duration_s: (last - first) / FRAMES_PER_ROW * row_period_s,
            min,
            max,
        })
    }

    /// The most pedestrians in the scene at once during [lo, hi] (tracks as closed intervals).
    pub fn max_concurrent(&self, lo: f64, hi: f64) -> usize {
        let mut events: Vec<(f64, i32)> = Vec::new();
        for tr in &self.tracks {
            let (a, b) = (tr.first().max(lo), tr.last().min(hi));
            if a <= b {
                events.push((a, 1));
                events.push((b, -1));
            }
        }
        // NOTE: entries before exits at one time: closed intervals touching count as overlapping.
        events.sort_by(|x, y| x.0.total_cmp(&y.0).then(y.1.cmp(&x.1)));
        let (mut now, mut most) = (0i32, 0i32);
        for (_, d) in events {
            now += d;
            most = most.max(now);
        }
        most as usize
    }

    /// Every walker speed between consecutive rows, m/s (see [`Track::row_speeds`]).
    pub fn row_speeds(&self) -> Vec<f64> {
        self.tracks
            .iter()
            .flat_map(|t| t.row_speeds(self.row_period_s))
            .collect()
    }
}
