//! sb3-contrib's `RecurrentPPO.train`: PPO's update ([`crate::rl::ppo::update`], the same `[PPO-n]`
//! details) over minibatches of sequences ([`crate::rl::ppo::recurrent_rollout`]) of the LSTM policy
//! ([`crate::rl::networks::lstm`]). What differs from the MLP's update:
//! - minibatches are not a permutation but the rotated rollout cut in consecutive chunks, and
//!   each one is cut into sequences that start from their stored LSTM states
//!   (`RecurrentRolloutBuffer.get`, `_get_samples`);
//! - every mean of the loss and of the advantage normalisation is over the mask, i.e. the real
//!   samples of the minibatch (`advantages[mask].mean()`, `advantages[mask].std()`, ddof = 1);
//! - the gradient goes through time (`evaluate_actions` → `_process_sequence`).
//!
//! Each minibatch's gradient is computed data-parallel over `update_shards` shards (whole
//! sequences each, cut at fixed fractions of the minibatch) and summed in shard order, so results
//! do not depend on the thread count.

use crate::rl::config::ppo::PpoConfig;
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::networks::lstm;
use crate::rl::networks::lstm::loss::SeqTargets;
use crate::rl::networks::lstm::module::LstmNet;
use crate::rl::networks::lstm::offsets::LstmOffsets;
use crate::rl::networks::lstm::workspace::{LstmWorkspace, SeqBatch};
use crate::rl::networks::network::Network;
use crate::rl::ops::adam::{Adam, clip_global_norm};
use crate::rl::ppo::learner::Learner;
use crate::rl::ppo::recurrent_rollout::{
    RecurrentRollout, Sequence, create_sequences, epoch_minibatches, pack,
};
use crate::rl::ppo::update::{UpdateStats, normalize_advantages};
use burn::tensor::Device;
use rand::RngExt;
use rayon::prelude::*;

/// One shard's gathered rows, workspace and gradient.
#[derive(Default)]
struct SeqWorker {
    ws: LstmWorkspace,
    batch_sizes: Vec<usize>,
    x: Vec<f32>,
    starts: Vec<bool>,
    h0: Vec<f32>,
    c0: Vec<f32>,
    actions: Vec<f32>,
    old_log_probs: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
    grad: Vec<f32>,
    stats: ShardStats,
}

/// What every shard of a minibatch reads.
struct MinibatchView<'a> {
    rollout: &'a RecurrentRollout,
    /// Normalised advantages by env-major index (valid on this minibatch's indices).
    advantages: &'a [f32],
    /// Returns, time-major as the rollout.
    returns: &'a [f32],
    weight: f32,
    coefs: LossCoefs,
}

impl SeqWorker {
    /// Gathers `seqs`, packed, and writes their loss gradient to `self.grad`.
    fn run(
        &mut self,
        lay: &LstmOffsets,
        params: &[f32],
        seqs: &[Sequence],
        mb: &MinibatchView<'_>,
        entropy: bool,
    ) {
        let r = mb.rollout;
        let (inp, a, w) = (lay.dims.input, lay.dims.action, r.state_width);
        let p = pack(seqs);
        self.batch_sizes.clone_from(&p.batch_sizes);
        for v in [&mut self.x, &mut self.h0, &mut self.c0, &mut self.actions] {
            v.clear();
        }
        self.starts.clear();
        self.old_log_probs.clear();
        self.advantages.clear();
        self.returns.clear();
        for &j in &p.rows {
            let i = r.row(j);
            self.x
                .extend_from_slice(&r.base.obs[i * inp..(i + 1) * inp]);
            self.actions
                .extend_from_slice(&r.base.actions[i * a..(i + 1) * a]);
            self.starts.push(r.base.episode_starts[i]);
            self.old_log_probs.push(r.base.log_probs[i]);
            self.advantages.push(mb.advantages[j]);
            self.returns.push(mb.returns[i]);
        }
        for &j in &p.firsts {
            let i = r.row(j);
            self.h0.extend_from_slice(&r.h[i * w..(i + 1) * w]);
            self.c0.extend_from_slice(&r.c[i * w..(i + 1) * w]);
        }
        self.grad.resize(lay.n_params, 0.0);
        let b = SeqBatch {
            batch_sizes: &self.batch_sizes,
            x: &self.x,
            starts: &self.starts,
            h0: &self.h0,
            c0: &self.c0,
        };
        let t = SeqTargets {
            actions: &self.actions,
            old_log_probs: &self.old_log_probs,
            advantages: &self.advantages,
            returns: &self.returns,
            weight: mb.weight,
            entropy,
        };
        self.stats = if p.rows.is_empty() {
            self.grad.fill(0.0);
            ShardStats::default()
        } else {
            lstm::loss_grad(lay, params, &b, &t, mb.coefs, &mut self.ws, &mut self.grad)
        };
        if entropy && p.rows.is_empty() {
            // NOTE: the entropy bonus is the same for every sample; shard 0 carries it even
            // when it holds no sequence.
            let g = &mut self.grad[lay.log_std..];
            g.iter_mut().for_each(|x| *x = -mb.coefs.ent_coef);
        }
    }
}

/// The recurrent learner: flat parameters ([`LstmOffsets`]), Adam, one worker per shard.
pub struct RecurrentPpo {
    /// Flat parameters.
    pub params: Vec<f32>,
    /// Where each tensor lives.
    pub layout: LstmOffsets,
    adam: Adam,
    workers: Vec<SeqWorker>,
    grad: Vec<f32>,
    adv: Vec<f32>,
    /// Hyper-parameters.
    pub cfg: PpoConfig,
}

/// Splits a minibatch's sequences into `shards` parts of whole sequences: sequence `k` goes to
/// the shard its first position falls in, `⌊at·S / n⌋`.
fn shard_ranges(seqs: &[Sequence], n: usize, shards: usize) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::with_capacity(shards);
    let mut lo = 0;
    for k in 0..shards {
        let hi = if k + 1 == shards {
            seqs.len()
        } else {
            lo + seqs[lo..]
                .iter()
                .take_while(|s| s.at * shards < (k + 1) * n)
                .count()
        };
        out.push(lo..hi);
        lo = hi;
    }
    out
}

impl RecurrentPpo {
    /// A learner starting from `params` [PPO-2].
    ///
    /// # Panics
    /// When `params` is not of `layout` (a caller bug).
    pub fn new(layout: LstmOffsets, params: Vec<f32>, cfg: PpoConfig) -> Self {
        assert_eq!(
            params.len(),
            layout.n_params,
            "parameters of another network"
        );
        Self {
            adam: Adam::new(params.len(), cfg.learning_rate as f32, cfg.adam_eps as f32),
            grad: vec![0.0; params.len()],
            workers: (0..cfg.update_shards.max(1))
                .map(|_| SeqWorker::default())
                .collect(),
            adv: Vec::new(),
            params,
            layout,
            cfg,
        }
    }

    /// The state-independent log σ.
    pub fn log_std(&self) -> &[f32] {
        &self.params[self.layout.log_std..]
    }

    /// One update over `rollout` with its advantages and returns (time-major).
    pub fn update(
        &mut self,
        rollout: &RecurrentRollout,
        advantages: &[f32],
        returns: &[f32],
        rng: &mut impl rand::Rng,
    ) -> UpdateStats {
        let n = rollout.len();
        let t_len = rollout.base.steps().max(1);
        let bs = self.cfg.batch_size.max(1);
        let coefs = LossCoefs::of(&self.cfg);
        let mut stats = UpdateStats::start(self.log_std());
        self.adv.resize(n, 0.0);
        let shards = self.workers.len();
        let mut mb_adv: Vec<f32> = Vec::with_capacity(bs);
        for _ in 0..self.cfg.n_epochs {
            // `np.random.randint(buffer_size · n_envs)`, once per epoch
            let split = if n == 0 { 0 } else { rng.random_range(0..n) };
            for batch in epoch_minibatches(n, bs, split) {
                let seqs = create_sequences(
                    &batch,
                    |j| rollout.base.episode_starts[rollout.row(j)],
                    |j| j.is_multiple_of(t_len),
                );
                if self.cfg.normalize_advantage {
                    mb_adv.clear();
                    mb_adv.extend(batch.iter().map(|&j| advantages[rollout.row(j)]));
                    normalize_advantages(&mut mb_adv);
                    for (&j, a) in batch.iter().zip(&mb_adv) {
                        self.adv[j] = *a;
                    }
                } else {
                    for &j in &batch {
                        self.adv[j] = advantages[rollout.row(j)];
                    }
                }
                let view = MinibatchView {
                    rollout,
                    advantages: &self.adv,
                    returns,
                    weight: 1.0 / batch.len() as f32,
                    coefs,
                };
                let ranges = shard_ranges(&seqs, batch.len(), shards);
                let (lay, params) = (&self.layout, &self.params);
                self.workers
                    .par_iter_mut()
                    .zip(ranges)
                    .enumerate()
                    .for_each(|(k, (w, r))| w.run(lay, params, &seqs[r], &view, k == 0));
                self.grad.copy_from_slice(&self.workers[0].grad);
                let mut s = self.workers[0].stats;
                for w in &self.workers[1..] {
                    self.grad
                        .iter_mut()
                        .zip(&w.grad)
                        .for_each(|(g, x)| *g += *x);
                    s = ShardStats {
                        policy_loss: s.policy_loss + w.stats.policy_loss,
                        value_loss: s.value_loss + w.stats.value_loss,
                        approx_kl: s.approx_kl + w.stats.approx_kl,
                        clipped: s.clipped + w.stats.clipped,
                    };
                }
                clip_global_norm(&mut self.grad, self.cfg.max_grad_norm); // [PPO-8]
                self.adam.step(&mut self.params, &self.grad);
                stats.add_minibatch(&s, batch.len());
            }
        }
        stats.mean()
    }
}

impl Learner for RecurrentPpo {
    fn log_std(&self) -> &[f32] {
        &self.params[self.layout.log_std..]
    }

    fn network(&self, device: &Device) -> Network {
        Network::Lstm(LstmNet::from_flat(self.layout, self.params.clone(), device))
    }

    fn adam(&self) -> &Adam {
        &self.adam
    }

    fn adam_mut(&mut self) -> &mut Adam {
        &mut self.adam
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::networks::lstm::offsets::LstmDims;
    use crate::rl::ppo::rollout::Rollout;
    use rand::SeedableRng;

    const SMALL: LstmOffsets = LstmOffsets::new(LstmDims {
        input: 4,
        hidden: 8,
        head: 6,
        action: 2,
    });

    fn random_rollout(
        envs: usize,
        steps: usize,
        seed: u64,
    ) -> (RecurrentRollout, Vec<f32>, Vec<f32>) {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        let n = envs * steps;
        let w = 2 * SMALL.dims.hidden;
        let mut v =
            |k: usize, r: f32| -> Vec<f32> { (0..k).map(|_| rng.random_range(-r..r)).collect() };
        let base = Rollout {
            n_envs: envs,
            obs_dim: SMALL.dims.input,
            obs: v(n * SMALL.dims.input, 1.0),
            actions: v(n * 2, 1.0),
            log_probs: v(n, 0.3).iter().map(|x| x - 2.0).collect(),
            values: vec![0.0; n],
            rewards: vec![0.0; n],
            episode_starts: (0..n).map(|i| i % 7 == 3).collect(),
        };
        let r = RecurrentRollout {
            base,
            state_width: w,
            h: v(n * w, 0.5),
            c: v(n * w, 0.5),
        };
        (r, v(n, 1.0), v(n, 1.0))
    }

    #[test]
    fn an_update_is_the_same_on_one_or_two_threads_and_moves_the_parameters() {
        let (r, adv, ret) = random_rollout(3, 20, 1);
        let run = |threads: usize| {
            let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(2);
            let p0 = SMALL.initial_params(0.0, &mut rng);
            let cfg = PpoConfig {
                batch_size: 16,
                n_epochs: 2,
                update_shards: 2,
                ..PpoConfig::default()
            };
            let mut ppo = RecurrentPpo::new(SMALL, p0.clone(), cfg);
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let s = pool.install(|| ppo.update(&r, &adv, &ret, &mut rng));
            (p0, ppo.params, s)
        };
        let (p0, p1, s1) = run(1);
        let (_, p2, s2) = run(2);
        assert_eq!(p1, p2);
        assert_eq!(s1, s2);
        assert_ne!(p0, p1);
        assert_eq!(
            s1.gradient_steps,
            2 * 4,
            "60 samples in batches of 16: 4 per epoch"
        );
    }

    #[test]
    fn shards_sum_to_the_whole_minibatch_gradient() {
        let (r, adv, ret) = random_rollout(2, 30, 4);
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(5);
        let p = SMALL.initial_params(0.0, &mut rng);
        let batch: Vec<usize> = (10..50).collect();
        let seqs = create_sequences(
            &batch,
            |j| r.base.episode_starts[r.row(j)],
            |j| j.is_multiple_of(30),
        );
        assert!(seqs.len() > 4);
        let mut a = vec![0.0; 60];
        for &j in &batch {
            a[j] = adv[r.row(j)];
        }
        let view = MinibatchView {
            rollout: &r,
            advantages: &a,
            returns: &ret,
            weight: 1.0 / 40.0,
            coefs: LossCoefs::of(&PpoConfig::default()),
        };
        let grad_of = |shards: usize| {
            let mut total = vec![0.0f32; SMALL.n_params];
            for (k, range) in shard_ranges(&seqs, 40, shards).into_iter().enumerate() {
                let mut w = SeqWorker::default();
                w.run(&SMALL, &p, &seqs[range], &view, k == 0);
                total.iter_mut().zip(&w.grad).for_each(|(t, g)| *t += *g);
            }
            total
        };
        let one = grad_of(1);
        let three = grad_of(3);
        let scale = one.iter().map(|g| g.abs()).fold(0.0f32, f32::max);
        assert!(scale > 0.0);
        let worst = one
            .iter()
            .zip(&three)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max);
        assert!(worst <= 1e-5 * scale, "{worst} vs {scale}");
    }
}
