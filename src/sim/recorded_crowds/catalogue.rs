//! The known recordings: file name, SHA-256 of the file as redistributed in
//! `StanfordASL/Trajectron-plus-plus` (`experiments/pedestrians/raw/raw/all_data/`, commit
//! 1031c7bd1a444273af378c1ec1dcca907ba59830), whether throng ships it, and its row period.
//!
//! Every file has one row per 10 video frames (`frame` counts video frames; consecutive rows of a
//! pedestrian are 10 apart), so a row's period is 10 / fps of the file's video. The frame rate is
//! not in the file; the evidence for each clock is a statistic of walkers (the 90th percentile of
//! the speed between consecutive rows; `tests/recorded_crowds.rs` checks it lies in 1.1–2.0 m/s
//! for every file): walking humans move at 1.0–1.5 m/s, and a clock that makes a scene's fast
//! walkers run or crawl is the wrong one.

/// Video frames per row in every ETH/UCY file.
pub const FRAMES_PER_ROW: f64 = 10.0;

/// UCY (zara, students, uni): 10 frames of a 25 fps video = 0.4 s a row. Evidence: the 90th
/// percentile walker speed at 0.4 s is 1.44 (zara01), 1.46 (zara02), 1.50 (zara03), 1.14
/// (students001), 1.21 (students003), 1.95 (uni_examples) m/s; at 0.667 s zara and students
/// would walk at 0.69–0.90 m/s.
pub const UCY_ROW_PERIOD_S: f64 = 0.4;

/// BIWI ETH (`biwi_eth.txt`): 10 frames of a 15 fps video = 2/3 s a row, **not** the 0.4 s most
/// tools assume (sgan #84, Trajectron++ #67). Evidence: at 0.4 s the 90th-percentile walker
/// speed is 3.06 m/s (a run; the median 2.45 m/s), at 2/3 s it is 1.83 m/s.
pub const BIWI_ETH_ROW_PERIOD_S: f64 = 10.0 / 15.0;

/// BIWI Hotel (`biwi_hotel.txt`): 10 frames of a 25 fps video = 0.4 s a row. Evidence: at 0.4 s
/// the 90th-percentile walker speed is 1.80 m/s; at 2/3 s it would be 1.08 m/s, below every
/// other scene.
pub const BIWI_HOTEL_ROW_PERIOD_S: f64 = 0.4;

/// One known recording.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KnownRecording {
    /// File name, e.g. `crowds_zara01.txt`.
    pub file_name: &'static str,
    /// SHA-256 of the file, lower-case hex.
    pub sha256: &'static str,
    /// Seconds per row.
    pub row_period_s: f64,
    /// Shipped in `assets/recorded_crowds/ucy/` (UCY's licence allows it); BIWI files are read
    /// from a folder the user gives.
    pub vendored: bool,
}

/// Every recording throng knows, in the order of the source folder.
pub const KNOWN_RECORDINGS: [KnownRecording; 8] = [
    KnownRecording {
        file_name: "biwi_eth.txt",
        sha256: "cf8d3fd342a15f409ebc2a1fc76b91a0f06390bd21f1e11410f3859331ab082b",
        row_period_s: BIWI_ETH_ROW_PERIOD_S,
        vendored: false,
    },
    KnownRecording {
        file_name: "biwi_hotel.txt",
        sha256: "9caa771bb9153d6b809dd0916b6f86761b641e6bbb15e766c1de3133fbbb7fcf",
        row_period_s: BIWI_HOTEL_ROW_PERIOD_S,
        vendored: false,
    },
    KnownRecording {
        file_name: "crowds_zara01.txt",
        sha256: "1147a1962a09abfb86f28c6cddcac862e095a0cf129b3016385b69eacdd09d85",
        row_period_s: UCY_ROW_PERIOD_S,
        vendored: true,
    },
    KnownRecording {
        file_name: "crowds_zara02.txt",
        sha256: "8a649d0f8c9ae75c87c4d23a85f892786b0aa30266e996c7be03e69dafff22ff",
        row_period_s: UCY_ROW_PERIOD_S,
        vendored: true,
    },
    KnownRecording {
        file_name: "crowds_zara03.txt",
        sha256: "16b3e899932c4baacd07f45013d5b921f90bc5a29eb2b0fe42f4d7c904ac3108",
        row_period_s: UCY_ROW_PERIOD_S,
        vendored: true,
    },
    KnownRecording {
        file_name: "students001.txt",
        sha256: "a6d87f278d94136fe39b8be91555487a29ac77259ae403b9dba2d5c18caf7b5b",
        row_period_s: UCY_ROW_PERIOD_S,
        vendored: true,
    },
    KnownRecording {
        file_name: "students003.txt",
        sha256: "e25798b660634330aa89f8bb259425de720e84d0873902726c1d1f4ccff21d6c",
        row_period_s: UCY_ROW_PERIOD_S,
        vendored: true,
    },
    KnownRecording {
        file_name: "uni_examples.txt",
        sha256: "61f432c0ab3070ed0ef150fbeabcd7baf839cab5495a46e6105bd747f0a092a7",
        row_period_s: UCY_ROW_PERIOD_S,
        vendored: true,
    },
];

/// The known recording of this file name.
pub fn known_recording(file_name: &str) -> Option<&'static KnownRecording> {
    KNOWN_RECORDINGS.iter().find(|k| k.file_name == file_name)
}
