//! How human is a simulated crowd (docs/realism.md): pedestrian models scored against the
//! ETH/UCY recordings (fitting them is [`crate::eval::calibration`]).
//!
//! - [`scenes`]: the five test sets and where their files are;
//! - [`windows`]: the prediction protocol's 8 + 12-row windows and who is around them;
//! - [`walker`]: one pedestrian stepped as throng steps its crowd;
//! - [`prediction`]: ADE/FDE and collisions with the replayed neighbours;
//! - [`crowd`]: the whole recorded crowd re-simulated from its entries toward its exits;
//! - [`distributions`]: speed, nearest-neighbour distance, interaction energy, W1 and KS;
//! - [`report`]: CSVs, summary table, plots.

pub mod crowd;
pub mod distributions;
pub mod error;
pub mod prediction;
pub mod report;
pub mod scenes;
pub mod walker;
pub mod windows;

pub use error::RealismError;
pub use prediction::{PredictionScore, Predictor};
pub use report::{SceneResult, score_scene, write_results};
pub use scenes::{DataDirs, SCENES, Scene, check_scene, load_scene, parse_scene_list};
