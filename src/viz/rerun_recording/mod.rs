//! One episode as a Rerun recording (`.rrd`), replayed exactly as the evaluation sweep ran it:
//!
//! - [`entity_paths`] names every timeline and entity path (the data model);
//! - [`record_episode`] collects an episode while the sweep runs it and writes the file;
//! - [`log_episode`] turns its frames into Rerun chunks (static data, columns, events);
//! - [`social_field`] adds the reward's personal-space cost field and the time-to-collision;
//! - [`chunk_sink`] encodes the chunks as one `.rrd` stream, with the blueprint;
//! - [`blueprint`] lays out the viewer;
//! - [`error`] says why a recording failed ([`RecordingError`]).

pub mod blueprint;
pub mod chunk_sink;
pub mod entity_paths;
pub mod error;
pub mod log_episode;
pub mod record_episode;
pub mod social_field;
pub mod team_recording;

pub use error::RecordingError;
pub use record_episode::{
    EpisodeMeta, EpisodeRecording, RecordRequest, RecordingObserver, WrittenRecording, record_cell,
    write_rrd,
};
