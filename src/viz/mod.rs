//! Visual debugging with Rerun: one `.rrd` per episode, replayed exactly as the evaluation sweep
//! ran it (through the sweep's [`crate::eval::sweep::StepObserver`] hook), and failure triage
//! over a whole sweep.
//!
//! - [`entity_paths`]: every timeline and entity path (the data model);
//! - [`record_episode`]: collecting an episode while the sweep runs it, writing the file;
//! - [`log_episode`]: its frames as Rerun chunks (static data, columns, events);
//! - [`chunk_sink`]: the chunks encoded as one `.rrd` stream, with the blueprint;
//! - [`blueprint`]: the viewer layout;
//! - [`triage`]: picking the failure episodes of a sweep, recording them, and their index;
//! - [`error`]: [`RecordingError`].

pub mod blueprint;
pub mod chunk_sink;
pub mod entity_paths;
pub mod error;
pub mod log_episode;
pub mod record_episode;
pub mod triage;

pub use error::RecordingError;
pub use record_episode::{
    EpisodeMeta, EpisodeRecording, RecordRequest, RecordingObserver, WrittenRecording, record_cell,
    write_rrd,
};
