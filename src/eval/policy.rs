//! The robot policy abstraction: learned policies read the observation, oracle policies read
//! privileged world state (as in the paper).

use crate::env::{CrowdEnv, Step};
use crate::obs::Observation;

/// A command for the next step, in the width the policy produces (SPEC §1.4): a network's f32
/// action, or an analytic baseline's f64 `2n − 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// f32 action in [−1, 1]⁵.
    F32([f32; 5]),
    /// f64 action in [−1, 1]⁵.
    F64([f64; 5]),
}

impl Command {
    /// The action as f64 (for the jerk metric).
    pub fn as_f64(&self) -> [f64; 5] {
        match self {
            Command::F32(a) => a.map(f64::from),
            Command::F64(a) => *a,
        }
    }

    /// Steps `env` with this command.
    pub fn apply(&self, env: &mut CrowdEnv) -> Step {
        match self {
            Command::F32(a) => env.step(a),
            Command::F64(a) => env.step_f64(a),
        }
    }
}

/// A robot controller evaluated by the sweep. One instance runs one (density, seed) cell, so
/// policies may keep per-episode state.
pub trait Policy: Send {
    /// Called at the start of every episode.
    fn reset(&mut self) {}
    /// The command for the current state. `obs` is the raw observation; `env` gives oracle
    /// policies the world state.
    fn act(&mut self, env: &CrowdEnv, obs: &Observation) -> Command;
}

/// How to build a policy for each sweep cell.
pub trait PolicySpec: Send + Sync {
    /// Agent name as written in the CSVs (`ORCA`, `SFM`, `PSS_Social`, …).
    fn name(&self) -> &str;
    /// A fresh instance.
    fn build(&self) -> Box<dyn Policy>;
}
