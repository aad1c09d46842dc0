//! The robot policy abstraction: learned policies read the observation, oracle policies read
//! privileged world state (as in the paper).

use crate::env::CrowdEnv;
use crate::obs::Observation;

/// A robot controller evaluated by the sweep. One instance runs one (density, seed) cell, so
/// policies may keep per-episode state.
pub trait Policy: Send {
    /// Called at the start of every episode.
    fn reset(&mut self) {}
    /// The action in [−1, 1]⁵ (f32, as the reference sends) for the current state. `obs` is the
    /// raw observation; `env` gives oracle policies the world state.
    fn act(&mut self, env: &CrowdEnv, obs: &Observation) -> [f32; 5];
    /// The action of one robot of several (docs/multi-robot.md) from `view`, what that robot
    /// observes of the world (the crowd and the other robots as agents), and its observation.
    /// Learned policies read only `obs` (the default); the ORCA and SFM oracles read `view`.
    fn act_in_view(
        &mut self,
        env: &CrowdEnv,
        view: &crate::sim::resources::CrowdSnapshot,
        obs: &Observation,
    ) -> [f32; 5] {
        let _ = view;
        self.act(env, obs)
    }
    /// The velocity the policy aimed for with its latest action (m/s, world frame), for
    /// policies that plan in velocity space (ORCA); `None` for the others.
    fn chosen_velocity(&self) -> Option<glam::Vec2> {
        None
    }
}

/// How to build a policy for each sweep cell.
pub trait PolicySpec: Send + Sync {
    /// Agent name as written in the CSVs (`ORCA`, `SFM`, `PSS_Social`, …).
    fn name(&self) -> &str;
    /// A fresh instance.
    fn build(&self) -> Box<dyn Policy>;
    /// A fresh instance for a cell of layout seed `seed`: the same as [`PolicySpec::build`],
    /// except for a set of per-seed models, which runs each seed's own model on its own layout
    /// seed (the paper's protocol, docs/reference-mode.md §12.1).
    fn build_for_seed(&self, seed: u64) -> Box<dyn Policy> {
        let _ = seed;
        self.build()
    }
    /// The layout seeds it has a model for, when it is a set of per-seed models; `None`: it
    /// runs on any seed.
    fn model_seeds(&self) -> Option<Vec<u64>> {
        None
    }
    /// Length of the observation it was trained on; `None` for oracle policies, which read the
    /// world state and run in any env.
    fn obs_dim(&self) -> Option<usize> {
        None
    }
    /// Range of the lidar it was trained with, m, when it reads one and its checkpoint
    /// records it; `None` otherwise (then any range runs).
    fn lidar_range_m(&self) -> Option<f32> {
        None
    }
    /// The frame its observation is written in (a learned policy's training frame,
    /// docs/training.md "The ego frame"); `None` for oracle policies, which read the world.
    fn obs_frame(&self) -> Option<crate::obs::ObsFrame> {
        None
    }
    /// Whether it can drive one robot of several ([`Policy::act_in_view`]): learned policies
    /// and the ORCA and SFM oracles can; an oracle reading the world as the single robot cannot.
    fn acts_among_robots(&self) -> bool {
        self.obs_dim().is_some()
    }
    /// The robot base it drives: a learned policy's training base; `None` for oracle
    /// policies, which drive any base (docs/kinematics.md §4).
    fn kinematics(&self) -> Option<crate::sim::kinematics::KinematicsKind> {
        None
    }
}
