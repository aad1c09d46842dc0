//! Visual debugging with Rerun: one `.rrd` per episode, replayed exactly as the evaluation sweep
//! ran it (through the sweep's [`crate::eval::sweep::StepObserver`] hook), and failure triage
//! over a whole sweep.
//!
//! - [`rerun_recording`]: one episode as a Rerun recording (its entity paths, the episode's
//!   frames, their chunks, the cost field, the blueprint, the `.rrd` stream);
//! - [`triage`] picks the failure episodes of a sweep, records them and indexes them.

pub mod rerun_recording;
pub mod team_triage;
pub mod triage;

pub use rerun_recording::{
    EpisodeMeta, EpisodeRecording, RecordRequest, RecordingError, RecordingObserver,
    WrittenRecording, record_cell, write_rrd,
};
