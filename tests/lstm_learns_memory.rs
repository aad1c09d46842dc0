//! Claim: the recurrent PPO (sb3-contrib semantics) learns a task that needs memory, and the
//! MLP policy cannot. The cue task: each episode shows a cue c = ±1 in its first observation
//! only; every step pays −|a₀ − c|. From step 1 on the observation is the same for both cues,
//! so a feed-forward policy's action cannot depend on c (its error is ≥ 1); an LSTM can carry c.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{RngExt, SeedableRng};
use throng::obs::ACTION_DIM;
use throng::obs::OBS_DIM;
use throng::rl::ActorCritic;
use throng::rl::config::PpoConfig;
use throng::rl::networks::lstm::{self, LstmDims, LstmOffsets, LstmState, LstmWorkspace};
use throng::rl::networks::mlp::fused::{self as fused_mlp, Workspace};
use throng::rl::ops::gaussian;
use throng::rl::ppo::RecurrentPpo;
use throng::rl::ppo::recurrent_rollout::RecurrentRollout;
use throng::rl::ppo::rollout::{Rollout, gae_advantages};
use throng::rl::ppo::{Ppo, initial_state_dict};

const LEN: usize = 4;
const ENVS: usize = 16;
const STEPS: usize = 32;
const UPDATES: usize = 60;

const NET: LstmOffsets = LstmOffsets::new(LstmDims {
    input: OBS_DIM,
    hidden: 16,
    head: 16,
    action: ACTION_DIM,
});

/// Envs of the cue task: the cue of each env's episode and its step.
struct Cues {
    cue: Vec<f32>,
    t: Vec<usize>,
    rng: Xoshiro256PlusPlus,
}

impl Cues {
    fn new(seed: u64) -> Self {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
        let cue = (0..ENVS)
            .map(|_| if rng.random::<bool>() { 1.0 } else { -1.0 })
            .collect();
        Self {
            cue,
            t: vec![0; ENVS],
            rng,
        }
    }

    fn obs(&self) -> Vec<f32> {
        let mut x = vec![0.0f32; ENVS * OBS_DIM];
        for e in 0..ENVS {
            let o = &mut x[e * OBS_DIM..(e + 1) * OBS_DIM];
            if self.t[e] == 0 {
                o[0] = self.cue[e];
                o[1] = 1.0;
            }
            o[2] = self.t[e] as f32 / LEN as f32;
        }
        x
    }

    /// Rewards and dones of one step of every env (a done env starts its next episode).
    fn step(&mut self, actions: &[f32]) -> (Vec<f32>, Vec<bool>) {
        let mut r = Vec::with_capacity(ENVS);
        let mut done = Vec::with_capacity(ENVS);
        for e in 0..ENVS {
            let a = actions[e * ACTION_DIM].clamp(-1.0, 1.0);
            r.push(-(a - self.cue[e]).abs());
            self.t[e] += 1;
            let d = self.t[e] == LEN;
            if d {
                self.t[e] = 0;
                self.cue[e] = if self.rng.random::<bool>() { 1.0 } else { -1.0 };
            }
            done.push(d);
        }
        (r, done)
    }
}

fn cfg() -> PpoConfig {
    PpoConfig {
        n_envs: ENVS,
        n_steps: STEPS,
        batch_size: 128,
        n_epochs: 4,
        learning_rate: 3e-3,
        gamma: 0.0,
        ent_coef: 0.0,
        update_shards: 2,
        ..PpoConfig::default()
    }
}

/// Mean |clip(μ₀) − c| of the deterministic policy at step 0 and at steps ≥ 1, over both cues.
fn errors(mut act: impl FnMut(&[f32], bool) -> f32) -> (f64, f64) {
    let (mut first, mut later) = (0.0, 0.0);
    for cue in [1.0f32, -1.0] {
        for t in 0..LEN {
            let mut o = vec![0.0f32; OBS_DIM];
            if t == 0 {
                o[0] = cue;
                o[1] = 1.0;
            }
            o[2] = t as f32 / LEN as f32;
            let err = f64::from((act(&o, t == 0).clamp(-1.0, 1.0) - cue).abs());
            if t == 0 {
                first += err / 2.0;
            } else {
                later += err / (2.0 * (LEN - 1) as f64);
            }
        }
    }
    (first, later)
}

fn train_lstm(seed: u64) -> (f64, f64) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut ppo = RecurrentPpo::new(NET, NET.initial_params(0.0, &mut rng), cfg());
    let mut env = Cues::new(seed + 1);
    let mut state = LstmState::zeros(&NET, ENVS);
    let mut starts = vec![true; ENVS];
    let mut ws = LstmWorkspace::default();
    let w = 2 * NET.dims.hidden;
    for _ in 0..UPDATES {
        let mut r = RecurrentRollout {
            base: Rollout {
                n_envs: ENVS,
                ..Default::default()
            },
            state_width: w,
            ..Default::default()
        };
        let ls = ppo.log_std().to_vec();
        let mut dones = vec![false; ENVS];
        for _ in 0..STEPS {
            let x = env.obs();
            r.h.extend_from_slice(&state.h);
            r.c.extend_from_slice(&state.c);
            lstm::step(&NET, &ppo.params, &x, &starts, &mut state, &mut ws);
            let mut acts = Vec::new();
            for e in 0..ENVS {
                let m = &ws.mu[e * ACTION_DIM..(e + 1) * ACTION_DIM];
                let a = gaussian::sample(m, &ls, &mut rng);
                r.base.log_probs.push(gaussian::log_prob(&a, m, &ls) as f32);
                acts.extend_from_slice(&a);
            }
            r.base.values.extend_from_slice(&ws.v[..ENVS]);
            let (rew, d) = env.step(&acts);
            r.base.obs.extend_from_slice(&x);
            r.base.actions.extend_from_slice(&acts);
            r.base.rewards.extend_from_slice(&rew);
            r.base.episode_starts.extend_from_slice(&starts);
            starts.clone_from(&d);
            dones = d;
        }
        let (adv, ret) = gae_advantages(&r.base, &[0.0; ENVS], &dones, 0.0, 0.95);
        ppo.update(&r, &adv, &ret, &mut rng);
    }
    let mut s = LstmState::zeros(&NET, 1);
    let mut w1 = LstmWorkspace::default();
    let p = ppo.params.clone();
    errors(|o, first| {
        if first {
            s = LstmState::zeros(&NET, 1);
        }
        lstm::step(&NET, &p, o, &[first], &mut s, &mut w1);
        w1.mu[0]
    })
}

fn train_mlp(seed: u64) -> (f64, f64) {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let c = cfg();
    let dev = burn::tensor::Device::flex();
    let model = ActorCritic::from_sb3_state_dict(&initial_state_dict(&c, &mut rng), &dev).unwrap();
    let mut ppo = Ppo::new(&model.into(), c, &dev);
    let mut env = Cues::new(seed + 1);
    let mut starts = vec![true; ENVS];
    let mut ws = Workspace::default();
    for _ in 0..UPDATES {
        let mut r = Rollout {
            n_envs: ENVS,
            ..Default::default()
        };
        let ls = ppo.log_std().to_vec();
        let mut dones = vec![false; ENVS];
        for _ in 0..STEPS {
            let x = env.obs();
            fused_mlp::forward(&ppo.params, &x, &mut ws);
            let mut acts = Vec::new();
            for e in 0..ENVS {
                let m = &ws.mu[e * ACTION_DIM..(e + 1) * ACTION_DIM];
                let a = gaussian::sample(m, &ls, &mut rng);
                r.log_probs.push(gaussian::log_prob(&a, m, &ls) as f32);
                acts.extend_from_slice(&a);
            }
            r.values.extend_from_slice(&ws.v[..ENVS]);
            let (rew, d) = env.step(&acts);
            r.obs.extend_from_slice(&x);
            r.actions.extend_from_slice(&acts);
            r.rewards.extend_from_slice(&rew);
            r.episode_starts.extend_from_slice(&starts);
            starts.clone_from(&d);
            dones = d;
        }
        let (adv, ret) = gae_advantages(&r, &[0.0; ENVS], &dones, 0.0, 0.95);
        ppo.update(&r, &adv, &ret, &mut rng);
    }
    let p = ppo.params.clone();
    let mut w1 = Workspace::default();
    errors(|o, _| {
        fused_mlp::forward(&p, o, &mut w1);
        w1.mu[0]
    })
}

#[test]
fn the_lstm_recalls_a_cue_from_the_first_observation_and_the_mlp_cannot() {
    let (lstm_first, lstm_later) = train_lstm(7);
    let (mlp_first, mlp_later) = train_mlp(7);
    // both learn the step they can see
    assert!(lstm_first < 0.3, "LSTM at step 0: {lstm_first}");
    assert!(mlp_first < 0.3, "MLP at step 0: {mlp_first}");
    // only the LSTM remembers: the MLP's later steps see one observation for both cues
    assert!(lstm_later < 0.3, "LSTM from step 1: {lstm_later}");
    assert!(mlp_later >= 0.99, "MLP from step 1: {mlp_later}");
}
