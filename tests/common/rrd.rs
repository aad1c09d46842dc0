//! Reading `.rrd` files back with Rerun's own decoder, for the recording tests.

use rerun::external::re_log_encoding::DecoderApp;
use rerun::log::{Chunk, LogMsg};
use rerun::{Component, ComponentIdentifier, TimelineName};
use std::collections::BTreeMap;
use std::path::Path;

/// The decoded contents of one `.rrd` file.
pub struct Rrd {
    /// Chunks of the recording store, in file order.
    pub chunks: Vec<Chunk>,
    /// Messages of blueprint stores.
    pub blueprint_messages: usize,
    /// Recording stores seen (by `SetStoreInfo`).
    pub recordings: usize,
}

/// Decodes every message of `path`.
pub fn read(path: &Path) -> Rrd {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("open {}: {e}", path.display()));
    let msgs = DecoderApp::decode_eager(std::io::BufReader::new(file)).expect("an .rrd stream");
    let mut rrd = Rrd {
        chunks: Vec::new(),
        blueprint_messages: 0,
        recordings: 0,
    };
    for msg in msgs {
        let msg = msg.expect("decodable message");
        if msg.store_id().is_blueprint() {
            rrd.blueprint_messages += 1;
            continue;
        }
        match msg {
            LogMsg::SetStoreInfo(_) => rrd.recordings += 1,
            LogMsg::ArrowMsg(_, arrow) => {
                rrd.chunks
                    .push(Chunk::from_arrow_msg(&arrow).expect("chunk from arrow"));
            }
            LogMsg::BlueprintActivationCommand(_) => {}
        }
    }
    rrd
}

impl Rrd {
    /// Every entity path with data.
    pub fn entity_paths(&self) -> Vec<String> {
        let mut paths: Vec<String> = self
            .chunks
            .iter()
            .map(|c| c.entity_path().to_string())
            .collect();
        paths.sort();
        paths.dedup();
        paths
    }

    /// The rows of `component` at `path` on the `step` timeline (static rows at `i64::MIN`),
    /// by step; a later row at the same step replaces an earlier one.
    pub fn rows<C: Component + Clone>(
        &self,
        path: &str,
        component: ComponentIdentifier,
    ) -> BTreeMap<i64, Vec<C>> {
        let step = TimelineName::from("step");
        let mut out = BTreeMap::new();
        for chunk in self
            .chunks
            .iter()
            .filter(|c| c.entity_path().to_string() == format!("/{}", path.trim_start_matches('/')))
        {
            let times: Vec<i64> = chunk.iter_indices(&step).map(|(t, _)| t.as_i64()).collect();
            for (t, batch) in times.into_iter().zip(chunk.iter_component::<C>(component)) {
                out.insert(t, batch.to_vec());
            }
        }
        out
    }

    /// Every text of `component` at `path`, in file order (all rows, even at the same step).
    pub fn texts(&self, path: &str, component: ComponentIdentifier) -> Vec<String> {
        let full = format!("/{}", path.trim_start_matches('/'));
        self.chunks
            .iter()
            .filter(|c| c.entity_path().to_string() == full)
            .flat_map(|c| {
                c.iter_component::<rerun::components::Text>(component)
                    .flat_map(|batch| {
                        batch
                            .iter()
                            .map(|t| t.as_str().to_string())
                            .collect::<Vec<_>>()
                    })
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// The single text value of a static `component` at `path`.
    pub fn text(&self, path: &str, component: ComponentIdentifier) -> Option<String> {
        self.rows::<rerun::components::Text>(path, component)
            .into_values()
            .next()
            .and_then(|v| v.first().map(|t| t.as_str().to_string()))
    }
}
