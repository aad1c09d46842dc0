//! The training loop of LSTM-RL (sb3-contrib `RecurrentPPO.learn`, docs/reference-mode.md §11.5): the MLP's loop
//! ([`crate::rl::train`]) with the recurrent state carried through the rollout.
//!
//! What `RecurrentPPO.collect_rollouts` adds to each VecEnv step:
//! 1. the buffer stores the LSTM states the step *starts* from (`lstm_states=self._last_lstm_states`);
//! 2. the policy runs one step from those states, zeroed where the observation starts an episode
//!    (`_process_sequence`), and the new states carry over to the next step and rollout;
//! 3. a truncated episode bootstraps `r += γ·V(terminal_obs)` with the critic's *new* state
//!    and `episode_start = False`;
//! 4. after the last step, `V(s_T)` uses the current states with `episode_start = dones`,
//!    without advancing them.
//!
//! The best rule is the configured one (`lstm_rl.toml`: `best_check = "progress"`, the SARL /
//! LSTM-RL `BaselineCallback` of docs/reference-mode.md §10.5).

use crate::obs::ACTION_DIM;
use crate::rl::checkpoint::error::CheckpointError;
use crate::rl::config::run::RunConfig;
use crate::rl::networks::lstm;
use crate::rl::networks::lstm::offsets::LstmOffsets;
use crate::rl::networks::lstm::step::LstmState;
use crate::rl::networks::lstm::workspace::LstmWorkspace;
use crate::rl::networks::network::Network;
use crate::rl::ppo::recurrent_rollout::RecurrentRollout;
use crate::rl::ppo::recurrent_update::RecurrentPpo;
use crate::rl::ppo::rollout::Rollout;
use crate::rl::ppo::update::UpdateStats;
use crate::rl::train::error::TrainError;
use crate::rl::train::error::io;
use crate::rl::train::options::TrainOptions;
use crate::rl::train::report::{Progress, TrainSummary};
use crate::rl::train::trainer::{Origin, Rollouts, TrainerCore, set_up};
use rand::rngs::Xoshiro256PlusPlus;
use std::path::Path;

/// The envs' LSTM states inside `periodic/` (f32 little-endian: h then c, `[E, 2H]` each).
const STATE_FILE: &str = "lstm_states.bin";

fn save_states(path: &Path, s: &LstmState) -> Result<(), CheckpointError> {
    let bytes: Vec<u8> =
        s.h.iter()
            .chain(&s.c)
            .flat_map(|x| x.to_le_bytes())
            .collect();
    std::fs::write(path, bytes).map_err(|cause| CheckpointError::Io {
        path: path.to_path_buf(),
        cause,
    })
}

fn load_states(path: &Path, lay: &LstmOffsets, envs: usize) -> Result<LstmState, TrainError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    let w = 2 * lay.dims.hidden;
    if bytes.len() != 2 * envs * w * 4 {
        return Err(TrainError::Config(format!(
            "{}: {} bytes, expected {} for {envs} envs; resume with the same config",
            path.display(),
            bytes.len(),
            2 * envs * w * 4
        )));
    }
    let v: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if v.iter().any(|x| !x.is_finite()) {
        return Err(TrainError::Config(format!(
            "{}: non-finite LSTM states; resume from an earlier checkpoint",
            path.display()
        )));
    }
    let (h, c) = v.split_at(envs * w);
    Ok(LstmState {
        h: h.to_vec(),
        c: c.to_vec(),
    })
}

/// One policy step of every env, the envs cut in two fixed halves that run in parallel (rows
/// are independent, and the cut does not depend on the thread count); μ and V into `out`.
fn step_halves(
    lay: &LstmOffsets,
    p: &[f32],
    x: &[f32],
    starts: &[bool],
    s: &mut LstmState,
    ws: &mut [LstmWorkspace; 2],
    out: &mut (Vec<f32>, Vec<f32>),
) {
    let b = starts.len();
    let (w, inp) = (2 * lay.dims.hidden, lay.dims.input);
    let m = b / 2;
    let (h0, h1) = s.h.split_at_mut(m * w);
    let (c0, c1) = s.c.split_at_mut(m * w);
    let [w0, w1] = ws;
    rayon::join(
        || lstm::step_rows(lay, p, &x[..m * inp], &starts[..m], h0, c0, w0),
        || lstm::step_rows(lay, p, &x[m * inp..], &starts[m..], h1, c1, w1),
    );
    out.0.clear();
    out.0.extend_from_slice(&ws[0].mu[..m * ACTION_DIM]);
    out.0.extend_from_slice(&ws[1].mu[..(b - m) * ACTION_DIM]);
    out.1.clear();
    out.1.extend_from_slice(&ws[0].v[..m]);
    out.1.extend_from_slice(&ws[1].v[..b - m]);
}

/// LSTM-RL's half of the loop: the rollout of `RecurrentPPO.collect_rollouts` and the update
/// of [`RecurrentPpo`].
struct Recurrent {
    ppo: RecurrentPpo,
    rollout: RecurrentRollout,
    /// Each env's LSTM states, carried over from step to step and rollout to rollout.
    lstm_states: LstmState,
    /// Scratch: the two halves' workspaces, μ and V of a step, the bootstrap's workspace.
    halves: [LstmWorkspace; 2],
    mu_v: (Vec<f32>, Vec<f32>),
    tv_ws: LstmWorkspace,
}

/// Trains the LSTM policy as configured; see the module docs.
///
/// # Errors
/// Invalid configuration, nothing to resume, or unwritable outputs.
pub fn train_recurrent(
    cfg: &RunConfig,
    opts: &TrainOptions,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<TrainSummary, TrainError> {
    let p = &cfg.ppo;
    // NOTE: the paper's sizes; only the input width follows the observation (115 + lidar rays)
    let (core, ppo) = set_up(cfg, opts, |origin, _| {
        let (lay, params) = match origin {
            Origin::Resumed(net) => match *net {
                Network::Lstm(n) => (*n.offsets(), n.flat().to_vec()),
                _ => unreachable!("set-up checked the architecture"),
            },
            Origin::Fresh { mut rng, obs_dim } => {
                let lay = LstmOffsets::for_input(obs_dim);
                (lay, lay.initial_params(p.log_std_init as f32, &mut rng))
            }
        };
        Ok(RecurrentPpo::new(lay, params, p.clone()))
    })?;
    let lstm_states = if opts.resume {
        load_states(
            &opts.out.join("periodic").join(STATE_FILE),
            &ppo.layout,
            p.n_envs,
        )?
    } else {
        LstmState::zeros(&ppo.layout, p.n_envs)
    };
    let state_width = 2 * ppo.layout.dims.hidden;
    let mut t = Recurrent {
        ppo,
        rollout: RecurrentRollout {
            base: Rollout {
                n_envs: p.n_envs,
                ..Default::default()
            },
            state_width,
            ..Default::default()
        },
        lstm_states,
        halves: Default::default(),
        mu_v: Default::default(),
        tv_ws: LstmWorkspace::default(),
    };
    core.run(&mut t, on_progress)
}

impl Rollouts for Recurrent {
    type Learner = RecurrentPpo;

    fn learner(&self) -> &RecurrentPpo {
        &self.ppo
    }

    fn collect(
        &mut self,
        core: &mut TrainerCore<'_>,
        rng: &mut Xoshiro256PlusPlus,
    ) -> Result<(Vec<f32>, Vec<f32>), TrainError> {
        let cfg = core.cfg;
        let p = &cfg.ppo;
        let lay = &self.ppo.layout;
        let w = 2 * lay.dims.hidden;
        let params = &self.ppo.params;
        self.rollout.clear();
        for _ in 0..p.n_steps {
            // [1] the states this step starts from
            self.rollout.h.extend_from_slice(&self.lstm_states.h);
            self.rollout.c.extend_from_slice(&self.lstm_states.c);
            // [2] one step, reset where an episode starts
            step_halves(
                lay,
                params,
                &core.stepper.obs_n,
                &core.stepper.episode_starts,
                &mut self.lstm_states,
                &mut self.halves,
                &mut self.mu_v,
            );
            // [3] truncation bootstrap with the critic's new state
            let (states, tv_ws) = (&self.lstm_states, &mut self.tv_ws);
            let out = (&self.mu_v.0[..], &self.mu_v.1[..]);
            core.rollout_step(
                out,
                rng,
                &mut self.rollout.base,
                &self.ppo,
                |truncated, term| {
                    let mut s = LstmState::default();
                    for &e in truncated {
                        s.h.extend_from_slice(&states.h[e * w..(e + 1) * w]);
                        s.c.extend_from_slice(&states.c[e * w..(e + 1) * w]);
                    }
                    let no_starts = vec![false; truncated.len()];
                    lstm::step(lay, params, term, &no_starts, &mut s, tv_ws);
                    tv_ws.v[..truncated.len()].to_vec()
                },
            )?;
        }
        // [4] V(s_T) from the current states, not advancing them
        let mut s = self.lstm_states.clone();
        let (obs_n, dones) = (&core.stepper.obs_n, &core.stepper.last_dones);
        lstm::step(lay, params, obs_n, dones, &mut s, &mut self.tv_ws);
        let last_values = self.tv_ws.v[..p.n_envs].to_vec();
        Ok(core.gae(&self.rollout.base, &last_values))
    }

    fn update(
        &mut self,
        advantages: &[f32],
        returns: &[f32],
        rng: &mut Xoshiro256PlusPlus,
    ) -> UpdateStats {
        self.ppo.update(&self.rollout, advantages, returns, rng)
    }

    fn rollout(&self) -> &Rollout {
        &self.rollout.base
    }

    fn save_more(&self, tmp: &Path) -> Result<(), CheckpointError> {
        save_states(&tmp.join(STATE_FILE), &self.lstm_states)
    }
}
