//! The chunks of one recording, built in memory and encoded as one `.rrd` stream without a
//! `RecordingStream` (no batcher or sink threads: a recording costs its data, not a pipeline).
//!
//! The stream is: the recording's `SetStoreInfo`, the blueprint (built once per process and
//! reused), then the chunks in the order they were added.

use super::blueprint::episode_blueprint;
use super::entity_paths as paths;
use super::error::RecordingError;
use rerun::blueprint::BlueprintActivation;
use rerun::external::re_log_encoding::Encoder;
use rerun::external::re_log_types::{SetStoreInfo, StoreInfo, StoreSource};
use rerun::log::{Chunk, ChunkComponents, ChunkId, LogMsg, RowId, TimeColumn};
use rerun::{
    AsComponents, EntityPath, RecordingStreamBuilder, SerializedComponentColumn, StoreId,
    StoreKind, TimePoint,
};
use std::sync::OnceLock;

/// Chunks of one recording store.
pub struct ChunkSink {
    store_id: StoreId,
    msgs: Vec<LogMsg>,
}

impl ChunkSink {
    /// An empty recording with this recording id (the file's stem).
    pub fn new(recording_id: &str) -> Self {
        Self {
            store_id: StoreId::new(StoreKind::Recording, paths::APP_ID, recording_id),
            msgs: Vec::with_capacity(64),
        }
    }

    /// Logs `data` as static (timeless) at `path`, like `RecordingStream::log_static`.
    ///
    /// # Errors
    /// The chunk is malformed (a bug).
    pub fn log_static(
        &mut self,
        path: impl Into<EntityPath>,
        data: &dyn AsComponents,
    ) -> Result<(), RecordingError> {
        let chunk = Chunk::builder(path)
            .with_archetype(RowId::new(), TimePoint::default(), data)
            .build()?;
        self.push(&chunk)
    }

    /// Logs one chunk of rows at `path`, like `RecordingStream::send_columns`: row i has time
    /// i of every index and entry i of every column.
    ///
    /// # Errors
    /// Columns and indexes of different lengths (a bug).
    pub fn send_columns(
        &mut self,
        path: impl Into<EntityPath>,
        indexes: impl IntoIterator<Item = TimeColumn>,
        columns: impl IntoIterator<Item = SerializedComponentColumn>,
    ) -> Result<(), RecordingError> {
        let indexes = indexes
            .into_iter()
            .map(|col| (*col.timeline().name(), col))
            .collect();
        let components: ChunkComponents = columns
            .into_iter()
            .map(|col| (col.descriptor, col.list_array))
            .collect();
        let chunk = Chunk::from_auto_row_ids(ChunkId::new(), path.into(), indexes, components)?;
        self.push(&chunk)
    }

    /// Sets a recording property (shown in the viewer's recording panel), like
    /// `RecordingStream::send_property`.
    ///
    /// # Errors
    /// The chunk is malformed (a bug).
    pub fn send_property(
        &mut self,
        name: &str,
        values: &dyn AsComponents,
    ) -> Result<(), RecordingError> {
        self.log_static(
            EntityPath::properties().join(&EntityPath::from(name)),
            values,
        )
    }

    fn push(&mut self, chunk: &Chunk) -> Result<(), RecordingError> {
        self.msgs.push(LogMsg::ArrowMsg(
            self.store_id.clone(),
            chunk.to_arrow_msg()?,
        ));
        Ok(())
    }

    /// Encodes the store info, the blueprint and the chunks as one `.rrd` stream.
    ///
    /// # Errors
    /// The encoder fails (a bug).
    pub fn encode(self) -> Result<Vec<u8>, RecordingError> {
        // NOTE: the footer (a manifest of the chunks) costs about a third of the encoding, but
        // `rerun rrd verify` requires it, and viewers use it to load files lazily.
        let mut enc = Encoder::local()?;
        enc.append(&LogMsg::SetStoreInfo(SetStoreInfo {
            row_id: *RowId::new(),
            info: StoreInfo::new(
                self.store_id.clone(),
                StoreSource::Other(format!("throng {}", env!("CARGO_PKG_VERSION"))),
            ),
        }))?;
        for msg in blueprint_messages()? {
            enc.append(msg)?;
        }
        for msg in &self.msgs {
            enc.append(msg)?;
        }
        enc.finish()?;
        Ok(enc.into_inner()?)
    }
}

/// The blueprint store's messages (store info, views, activation), built once per process.
/// Every recording carries the same blueprint, so viewers reuse one layout for all of them.
fn blueprint_messages() -> Result<&'static [LogMsg], RecordingError> {
    static CACHE: OnceLock<Vec<LogMsg>> = OnceLock::new();
    if let Some(msgs) = CACHE.get() {
        return Ok(msgs);
    }
    let (rec, storage) = RecordingStreamBuilder::new(paths::APP_ID)
        .enabled(true)
        .send_properties(false)
        .memory()?;
    episode_blueprint().send(
        &rec,
        BlueprintActivation {
            make_active: true,
            make_default: true,
        },
    )?;
    let msgs: Vec<LogMsg> = storage
        .take()
        .into_iter()
        .filter(|m| m.store_id().is_blueprint())
        .collect();
    Ok(CACHE.get_or_init(|| msgs))
}
