//! The training loop of LSTM-RL (sb3-contrib `RecurrentPPO.learn`, SPEC §11.5): the MLP's loop
//! ([`super::train`]) with the recurrent state carried through the rollout.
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
//! LSTM-RL `BaselineCallback` of SPEC §10.5).

use super::checkpoint::Checkpoint;
use super::error::CheckpointError;
use super::gaussian;
use super::lstm::{self, ARCH, LstmState, LstmWorkspace, PAPER};
use super::lstm_policy::LstmNet;
use super::network::Network;
use super::policy::ACTION_DIM;
use super::ppo::UpdateStats;
use super::recurrent_ppo::RecurrentPpo;
use super::recurrent_rollout::RecurrentRollout;
use super::rollout::{Rollout, gae_advantages};
use super::run_config::RunConfig;
use super::train::{
    Progress, TrainError, TrainOptions, TrainSummary, TrainerState, io, mix, training_env_configs,
};
use super::trainer_book::{
    TrainerBook, check_env_count, first_observations, load_optimizer, load_periodic,
    open_run_metrics, rows, save_periodic, write_metrics_row,
};
use crate::env::VecEnv;
use crate::obs::ObsNormalizer;
use rand::SeedableRng;
use rand::rngs::Xoshiro256PlusPlus;
use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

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

fn load_states(path: &Path, envs: usize) -> Result<LstmState, TrainError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    let w = 2 * PAPER.dims.hidden;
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
    p: &[f32],
    x: &[f32],
    starts: &[bool],
    s: &mut LstmState,
    ws: &mut [LstmWorkspace; 2],
    out: &mut (Vec<f32>, Vec<f32>),
) {
    let b = starts.len();
    let (w, inp) = (2 * PAPER.dims.hidden, PAPER.dims.input);
    let m = b / 2;
    let (h0, h1) = s.h.split_at_mut(m * w);
    let (c0, c1) = s.c.split_at_mut(m * w);
    let [w0, w1] = ws;
    rayon::join(
        || lstm::step_rows(&PAPER, p, &x[..m * inp], &starts[..m], h0, c0, w0),
        || lstm::step_rows(&PAPER, p, &x[m * inp..], &starts[m..], h1, c1, w1),
    );
    out.0.clear();
    out.0.extend_from_slice(&ws[0].mu[..m * ACTION_DIM]);
    out.0.extend_from_slice(&ws[1].mu[..(b - m) * ACTION_DIM]);
    out.1.clear();
    out.1.extend_from_slice(&ws[0].v[..m]);
    out.1.extend_from_slice(&ws[1].v[..b - m]);
}

struct RecurrentTrainer<'a> {
    cfg: &'a RunConfig,
    opts: &'a TrainOptions,
    venv: VecEnv,
    ppo: RecurrentPpo,
    normalizer: ObsNormalizer,
    book: TrainerBook,
    lstm_states: LstmState,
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
    let device = opts.device.device();
    let configs = training_env_configs(cfg)?;
    let mut state = TrainerState::default();
    let mut normalizer = ObsNormalizer::default();
    let periodic = opts.out.join("periodic");
    let mut lstm_states = LstmState::zeros(&PAPER, p.n_envs);
    let params = if opts.resume {
        let (ck, periodic_state) = load_periodic(opts, &device)?;
        normalizer = ck.normalizer;
        state = periodic_state;
        lstm_states = load_states(&periodic.join(STATE_FILE), p.n_envs)?;
        match ck.net {
            Network::Lstm(n) => n.flat().to_vec(),
            other => {
                return Err(CheckpointError::NotACheckpoint {
                    path: periodic.clone(),
                    reason: format!(
                        "holds a {} network; the config trains the LSTM policy",
                        other.architecture()
                    ),
                }
                .into());
            }
        }
    } else {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(mix(opts.seed, 1));
        PAPER.initial_params(p.log_std_init as f32, &mut rng)
    };
    let mut ppo = RecurrentPpo::new(PAPER, params, p.clone());
    if opts.resume {
        load_optimizer(opts, |path| ppo.load_optimizer(path))?;
    }
    let venv = VecEnv::new(configs, opts.seed).map_err(|cause| TrainError::Env { cause })?;
    check_env_count(opts, &state, p.n_envs)?;
    if opts.write {
        std::fs::create_dir_all(&opts.out).map_err(io(&opts.out))?;
    }
    let mut t = RecurrentTrainer {
        cfg,
        opts,
        venv,
        ppo,
        normalizer,
        book: TrainerBook::new(state, opts.resume, p.n_envs, crate::obs::OBS_DIM),
        lstm_states,
    };
    t.venv.set_total_steps(t.book.state.timesteps);
    t.run(on_progress)
}

impl RecurrentTrainer<'_> {
    fn run(&mut self, on_progress: &mut dyn FnMut(&Progress)) -> Result<TrainSummary, TrainError> {
        let p = self.cfg.ppo.clone();
        let total = self.cfg.train.total_timesteps;
        let n_envs = p.n_envs;
        let w = 2 * PAPER.dims.hidden;
        let metrics_path = self.opts.out.join("metrics.csv");
        let mut metrics = open_run_metrics(self.opts, &self.book.state)?;
        let (raw, mut episode_starts) = first_observations(
            &mut self.book,
            &mut self.venv,
            &mut self.normalizer,
            self.opts.resume,
            n_envs,
        );
        let mut obs_n = self
            .normalizer
            .normalize_batch(&rows(&raw, crate::obs::OBS_DIM));
        let mut summary = TrainSummary::default();
        let mut rollout = RecurrentRollout {
            base: Rollout {
                n_envs,
                ..Default::default()
            },
            state_width: w,
            ..Default::default()
        };
        let every = self.cfg.train.checkpoint_every.max(1);
        let mut next_periodic = (self.book.state.timesteps / every + 1) * every;
        let mut halves = [LstmWorkspace::default(), LstmWorkspace::default()];
        let mut mu_v = (Vec::new(), Vec::new());
        let mut tv_ws = LstmWorkspace::default();

        while self.book.state.timesteps < total
            && self.opts.max_updates.is_none_or(|m| summary.updates < m)
        {
            let update = self.book.state.updates + 1;
            let mut rng = Xoshiro256PlusPlus::seed_from_u64(mix(self.opts.seed, 2 * update as u64));
            let started = Instant::now();
            let params = self.ppo.params.clone();
            let ls = self.ppo.log_std().to_vec();
            rollout.clear();
            let mut last_dones = vec![false; n_envs];
            let (mut actions, mut clipped, mut log_probs) = (Vec::new(), Vec::new(), Vec::new());
            let (mut next_obs_n, mut term) = (Vec::new(), Vec::new());
            for _ in 0..p.n_steps {
                // [1] the states this step starts from
                rollout.h.extend_from_slice(&self.lstm_states.h);
                rollout.c.extend_from_slice(&self.lstm_states.c);
                // [2] one step, reset where an episode starts
                step_halves(
                    &params,
                    &obs_n,
                    &episode_starts,
                    &mut self.lstm_states,
                    &mut halves,
                    &mut mu_v,
                );
                let (mu, values) = (&mu_v.0[..], &mu_v.1[..]);
                actions.clear();
                clipped.clear();
                log_probs.clear();
                for e in 0..n_envs {
                    let m = &mu[e * ACTION_DIM..(e + 1) * ACTION_DIM];
                    let a = gaussian::sample(m, &ls, &mut rng);
                    log_probs.push(gaussian::log_prob(&a, m, &ls) as f32);
                    clipped.push(std::array::from_fn(|k| a[k].clamp(-1.0, 1.0)));
                    actions.extend_from_slice(&a);
                }
                rollout.base.values.extend_from_slice(values);
                let env_start = Instant::now();
                let step = self.venv.step(&clipped);
                summary.env_s += env_start.elapsed().as_secs_f64();
                self.book.state.timesteps += n_envs as u64;
                self.normalizer.update(&step.obs);
                next_obs_n.clear();
                self.normalizer.normalize_into(&step.obs, &mut next_obs_n);
                let mut rewards: Vec<f32> = step.rewards.iter().map(|r| *r as f32).collect();
                // [3] truncation bootstrap with the critic's new state
                let truncated: Vec<usize> = (0..n_envs)
                    .filter(|&e| step.truncated[e] && !step.terminated[e])
                    .collect();
                if !truncated.is_empty() {
                    let terminal: Vec<&[f32]> = truncated
                        .iter()
                        .map(|&e| &step.terminal_obs[e].as_ref().unwrap_or(&step.obs[e])[..])
                        .collect();
                    term.clear();
                    self.normalizer.normalize_into(&terminal, &mut term);
                    let mut s = LstmState::default();
                    for &e in &truncated {
                        s.h.extend_from_slice(&self.lstm_states.h[e * w..(e + 1) * w]);
                        s.c.extend_from_slice(&self.lstm_states.c[e * w..(e + 1) * w]);
                    }
                    let no_starts = vec![false; truncated.len()];
                    lstm::step(&PAPER, &params, &term, &no_starts, &mut s, &mut tv_ws);
                    for (k, &e) in truncated.iter().enumerate() {
                        rewards[e] += (p.gamma * tv_ws.v[k] as f64) as f32;
                    }
                }
                self.book
                    .end_episodes(&step, self.cfg.train.best_window, &mut last_dones);
                rollout.base.obs.extend_from_slice(&obs_n);
                rollout.base.actions.extend_from_slice(&actions);
                rollout.base.log_probs.extend_from_slice(&log_probs);
                rollout.base.rewards.extend_from_slice(&rewards);
                rollout
                    .base
                    .episode_starts
                    .extend_from_slice(&episode_starts);
                std::mem::swap(&mut obs_n, &mut next_obs_n);
                episode_starts.clone_from(&last_dones);
                self.best_rule()?;
            }
            // [4] V(s_T) from the current states, not advancing them
            let mut s = self.lstm_states.clone();
            lstm::step(&PAPER, &params, &obs_n, &last_dones, &mut s, &mut tv_ws);
            let last_values = tv_ws.v[..n_envs].to_vec();
            let (adv, ret) = gae_advantages(
                &rollout.base,
                &last_values,
                &last_dones,
                p.gamma,
                p.gae_lambda,
            );
            let rollout_s = started.elapsed().as_secs_f64();
            let upd_start = Instant::now();
            let mut mb_rng =
                Xoshiro256PlusPlus::seed_from_u64(mix(self.opts.seed, 2 * update as u64 + 1));
            let stats: UpdateStats = self.ppo.update(&rollout, &adv, &ret, &mut mb_rng);
            let update_s = upd_start.elapsed().as_secs_f64();
            self.book.state.updates = update;
            summary.updates += 1;
            summary.rollout_s += rollout_s;
            summary.update_s += update_s;
            let rec = self.book.record(
                self.cfg,
                update,
                &stats,
                &rollout.base,
                &ret,
                rollout_s,
                update_s,
            );
            write_metrics_row(metrics.as_mut(), &metrics_path, &rec)?;
            on_progress(&Progress {
                last_update: Some(rec.clone()),
                ..self.book.progress(self.cfg, total)
            });
            self.book.state.episode_starts.clone_from(&episode_starts);
            if self.opts.stop.load(Ordering::Relaxed) {
                summary.interrupted = true;
                self.write_periodic()?;
                break;
            }
            if self.book.state.timesteps >= next_periodic {
                self.write_periodic()?;
                next_periodic += every;
            }
        }
        if self.opts.write && !summary.interrupted {
            self.checkpoint("throng train (final)")
                .save(&self.opts.out.join("final"))?;
            self.write_periodic()?;
        }
        Ok(self.book.finish(summary))
    }

    /// The configured best rule ([`TrainerBook::best_check`]); saves `best/`.
    fn best_rule(&mut self) -> Result<(), TrainError> {
        if let Some(src) = self.book.best_check(&self.cfg.train)
            && self.opts.write
        {
            self.checkpoint(&src).save(&self.opts.out.join("best"))?;
        }
        Ok(())
    }

    fn checkpoint(&self, source: &str) -> Checkpoint {
        let device = self.opts.device.device();
        Checkpoint {
            net: Network::Lstm(LstmNet::from_flat(self.ppo.params.clone(), &device)),
            normalizer: self.normalizer.clone(),
            meta: self.book.meta(self.cfg, self.opts, ARCH.into(), source),
        }
    }

    fn write_periodic(&mut self) -> Result<(), TrainError> {
        if !self.opts.write {
            return Ok(());
        }
        let text = self.book.periodic_text(&self.venv)?;
        let (ppo, states) = (&self.ppo, &self.lstm_states);
        save_periodic(
            &self.checkpoint("throng train (periodic)"),
            &self.opts.out,
            &text,
            |path| ppo.save_optimizer(path),
            |tmp| save_states(&tmp.join(STATE_FILE), states),
        )
    }
}
