//! Recorded crowds: the ETH/UCY pedestrian trajectory files (`frame ped_id x y`, metres) read,
//! checked and put on a per-file clock, and replayed around the robot as a scenario-file crowd.
//!
//! - [`clock`]: the known files, each with its SHA-256 and its row period (the clock is per
//!   file: `biwi_eth.txt` is 0.667 s a row, the others 0.4 s);
//! - [`parse`]: text → rows, refusing unsorted frames, duplicate ids in a frame, non-finite values;
//! - [`track`]: one pedestrian's samples and its position in time (linear interpolation);
//! - [`recording`]: a whole file, loaded and checked against its checksum;
//! - [`replay`]: a window of a recording as the world's pedestrians (non-reactive), in scene units;
//! - [`tasks`]: the seeded rule that draws the robot's episode in a recording.

pub mod clock;
pub mod error;
pub mod parse;
pub mod recording;
pub mod replay;
pub mod tasks;
pub mod track;

pub use clock::{FRAMES_PER_ROW, KnownRecording, known_recording};
pub use error::RecordingError;
pub use recording::{Recording, load_recording};
pub use replay::{
    DEFAULT_SCALE, RECORDED_BODY_RADIUS_M, ReplayCrowd, ReplaySpec, drive_replay, start_replay,
};
pub use tasks::{ReplayTask, draw_task};
pub use track::Track;
