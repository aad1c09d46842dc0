//! Evaluation over a density sweep with the paper's metrics (docs/reference-mode.md §12): policies (learned and
//! oracle baselines), the sweep, CSVs, the markdown summary and plots.

pub mod base_tracking;
pub mod baselines;
pub mod calibration;
pub mod charts;
pub mod counterfactual;
pub mod error;
pub mod metrics;
pub mod mpc;
pub mod multi_robot;
pub mod output_files;
pub mod paper_comparison;
pub mod plots;
pub mod policy;
pub mod realism;
pub mod reproduce;
pub mod results_csv;
pub mod social_metrics;
pub mod social_summary;
pub mod statistics;
pub mod step_observer;
pub mod sweep;
pub mod sweep_outputs;
pub mod tables;
pub mod task_density;

pub use baselines::{Baseline, BaselineSpec, OrcaPolicy, SfmPolicy};
pub use error::EvalError;
pub use metrics::{CellMetrics, EpisodeRecord};
pub use policy::{Policy, PolicySpec};
pub use sweep::{CellResult, SweepConfig, run_sweep};
