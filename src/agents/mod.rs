//! Named agents: what a `--policy` value, a model folder or a training plan names, loaded and
//! checked against the world it is asked to run in, between the layers that define them
//! ([`rl`](crate::rl) checkpoints, [`eval`](crate::eval) oracles and sweeps) and the command
//! line that names them.
//!
//! - [`checkpoint_policy`]: a loaded checkpoint as a policy the sweep runs;
//! - [`resolve`]: a `--policy` value (`orca`, `sfm`, a checkpoint folder, an SB3 zip) as an agent;
//! - [`seed_set`]: a folder of per-seed models as one agent, each seed on its own layout seed;
//! - [`model_sets`]: where each of the paper's agents keeps its per-seed models (throng's
//!   layout or the authors');
//! - [`reproduce`]: `throng reproduce`'s steps: find, load, evaluate, write;
//! - [`slurm`]: the training plan as a SLURM array, and its job list checked before submission.

pub mod checkpoint_policy;
pub mod model_sets;
pub mod reproduce;
pub mod resolve;
pub mod seed_set;
pub mod slurm;

pub use checkpoint_policy::CheckpointSpec;
pub use model_sets::{Found, ModelSet};
pub use resolve::{DEFAULT_POLICY, default_policy, resolve_policy};
pub use seed_set::SeedSetSpec;
