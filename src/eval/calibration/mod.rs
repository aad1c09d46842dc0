//! Calibration (docs/realism.md §4): a pedestrian model fitted to the ETH/UCY recordings by
//! CMA-ES, leaving one scene out, scored on the scene it did not see.
//!
//! - [`cma_es`]: the optimiser;
//! - [`fit`]: the search box, the objective and the fit of one set of scenes;
//! - [`run`]: every fold of a leave-one-scene-out calibration, its fitted sets and reports;
//! - [`ablation`]: each fitted parameter back to its default in turn, and what changes.

pub mod ablation;
pub mod cma_es;
pub mod fit;
pub mod run;

pub use fit::{Fit, FitSpec, fit, leave_one_out};
pub use run::{Calibration, calibrate};
