//! The prediction protocol's windows: every run of 8 observed + 12 predicted consecutive rows
//! of one pedestrian (rows one period apart, no gap), starting at every row, as sgan and
//! Trajectron++ cut the ETH/UCY files; and the other pedestrians present around a window, who
//! are replayed.

use crate::sim::recorded_crowds::{Recording, Track};

/// Observed rows of a window.
pub const OBSERVED_ROWS: usize = 8;
/// Predicted rows of a window.
pub const PREDICTED_ROWS: usize = 12;

/// One window: track `track` of recording `recording`, rows `start .. start + 20`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Window {
    /// Recording index in its scene.
    pub recording: usize,
    /// Track index in its recording.
    pub track: usize,
    /// First row (sample index in the track).
    pub start: usize,
}

impl Window {
    /// Index of the last observed row.
    pub fn last_observed(&self) -> usize {
        self.start + OBSERVED_ROWS - 1
    }
}

/// Whether samples `i` and `i + 1` of `track` are one row period apart (no gap).
fn consecutive(track: &Track, i: usize, period: f64) -> bool {
    ((track.times[i + 1] - track.times[i]) - period).abs() < 1e-6 * period
}

/// Every window of `obs + pred` consecutive rows of every track of `rec`, in track order then
/// start order.
pub fn track_windows(rec: &Recording, recording: usize, obs: usize, pred: usize) -> Vec<Window> {
    let len = obs + pred;
    let mut out = Vec::new();
    for (k, tr) in rec.tracks.iter().enumerate() {
        let n = tr.times.len();
        if n < len {
            continue;
        }
        // run[i]: consecutive rows ending at i
        let mut run = 1usize;
        for i in 0..n {
            if i > 0 {
                run = if consecutive(tr, i - 1, rec.row_period_s) {
                    run + 1
                } else {
                    1
                };
            }
            if run >= len {
                out.push(Window {
                    recording,
                    track: k,
                    start: i + 1 - len,
                });
            }
        }
    }
    out
}

/// Tracks of a recording by time, to find who is present around a window quickly.
#[derive(Clone, Debug)]
pub struct PresenceIndex {
    /// Track indices sorted by first sample time.
    by_first: Vec<usize>,
    /// First sample times in that order.
    firsts: Vec<f64>,
    /// The longest track duration, s.
    longest: f64,
}

impl PresenceIndex {
    /// Indexes `rec`.
    pub fn new(rec: &Recording) -> Self {
        let mut by_first: Vec<usize> = (0..rec.tracks.len()).collect();
        by_first.sort_by(|&a, &b| {
            rec.tracks[a]
                .first()
                .total_cmp(&rec.tracks[b].first())
                .then(a.cmp(&b))
        });
        let firsts = by_first.iter().map(|&k| rec.tracks[k].first()).collect();
        let longest = rec
            .tracks
            .iter()
            .map(|t| t.last() - t.first())
            .fold(0.0, f64::max);
        Self {
            by_first,
            firsts,
            longest,
        }
    }

    /// Tracks other than `me` present at some time in [lo, hi], in track order.
    pub fn overlapping(&self, rec: &Recording, me: usize, lo: f64, hi: f64) -> Vec<usize> {
        let from = self.firsts.partition_point(|&f| f < lo - self.longest);
        let to = self.firsts.partition_point(|&f| f <= hi);
        let mut out: Vec<usize> = self.by_first[from..to]
            .iter()
            .copied()
            .filter(|&k| k != me && rec.tracks[k].last() >= lo)
            .collect();
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn rec(text: &str) -> Recording {
        Recording::from_text(text, Path::new("t.txt"), 0.4).unwrap()
    }

    #[test]
    fn windows_need_consecutive_rows() {
        // pedestrian 1: rows 0..=30 then a gap, then 50..=80 (4 rows each side of the gap)
        let mut text = String::new();
        for f in [0, 10, 20, 30, 50, 60, 70, 80] {
            text.push_str(&format!("{f}\t1\t{}\t0\n", f as f64 / 10.0));
        }
        let r = rec(&text);
        assert!(track_windows(&r, 0, 2, 2).len() == 2);
        assert_eq!(
            track_windows(&r, 0, 2, 2)[1],
            Window {
                recording: 0,
                track: 0,
                start: 4
            }
        );
        assert!(track_windows(&r, 0, 3, 2).is_empty());
    }
}
