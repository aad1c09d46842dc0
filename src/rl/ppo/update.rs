//! PPO's update (SB3 2.7.1 `PPO.train`, in the spirit of CleanRL's single file: every detail
//! visible). Implementation details followed, each marked `[PPO-n]` where it happens:
//! 1. orthogonal init, gains √2 (hidden, and SARL's and DS-RNN's extractor layers:
//!    [`crate::rl::ppo::sb3_init`]), 0.01 (actor head), 1 (value head), zero biases; state-independent
//!    log σ initialised to 0;
//! 2. Adam, ε = 1e-5, constant learning rate;
//! 3. every epoch a fresh random permutation of the whole rollout, split in minibatches;
//! 4. advantages normalised per minibatch with the sample std (torch's default), + 1e-8;
//! 5. clipped surrogate objective, `−E[min(r·Â, clip(r, 1 ± ε)·Â)]`;
//! 6. unclipped value loss, `MSE(R̂, V)` (SB3's `clip_range_vf = None`);
//! 7. entropy bonus of the diagonal Gaussian;
//! 8. global gradient-norm clipping at 0.5 (`clip_grad_norm_`: coef = max/(norm + 1e-6));
//! 9. log-probs of the *unclipped* sampled actions (the env sees them clipped).
//!
//! Each minibatch's gradient is computed data-parallel over `update_shards` shards
//! ([`crate::rl::ppo::data_parallel`]); the default learner is the fused MLP ([`crate::rl::networks::mlp::fused`]),
//! `learner = "burn"` runs the same loss through burn's autodiff, for any network
//! ([`crate::rl::ppo::burn_learner`]). The parameters are one flat vector ([`crate::rl::networks::param_offsets`]).
//! The loss itself, details 5–9, is written once in [`crate::rl::loss`]: as burn tensors
//! (`autodiff`, the oracle) and as its gradient at the network's outputs (`head_grad`, what
//! the hand-written passes start their backward from).

use crate::rl::config::ppo::PpoConfig;
use crate::rl::loss::autodiff::{LossInputs, Losses, ppo_losses_of};
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::networks::mlp::module::{ActorCritic, Tanh};
use crate::rl::networks::network::Network;
use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::ops::adam::{Adam, clip_global_norm};
use crate::rl::ops::gaussian::{self};
#[cfg(test)]
use crate::rl::ppo::data_parallel::{Minibatch, minibatch_grad};
use crate::rl::ppo::data_parallel::{Worker, with_team};
use crate::rl::ppo::learner::Learner;
use crate::rl::ppo::learner::learner_for;
use crate::rl::ppo::rollout::Rollout;
use burn::tensor::Device;
use rand::seq::SliceRandom;
use std::sync::Arc;

/// Diagnostics of one update (SB3's `train/*` names).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Mean clipped-surrogate loss.
    pub policy_loss: f64,
    /// Mean value loss.
    pub value_loss: f64,
    /// Mean entropy.
    pub entropy: f64,
    /// Mean approximate KL `E[(r − 1) − log r]`.
    pub approx_kl: f64,
    /// Fraction of samples with |r − 1| > ε.
    pub clip_fraction: f64,
    /// Minibatch gradient steps taken.
    pub gradient_steps: usize,
}

impl UpdateStats {
    /// The sums of an update before its first minibatch. H is the same for every sample and
    /// minibatch of an update: its mean is itself.
    pub(crate) fn start(log_std: &[f32]) -> Self {
        Self {
            entropy: gaussian::entropy(log_std),
            ..Self::default()
        }
    }

    /// Adds the means of a minibatch of `b` samples whose shards summed to `s`.
    pub(crate) fn add_minibatch(&mut self, s: &ShardStats, b: usize) {
        let b = b as f64;
        self.policy_loss += s.policy_loss / b;
        self.value_loss += s.value_loss / b;
        self.approx_kl += s.approx_kl / b;
        self.clip_fraction += s.clipped as f64 / b;
        self.gradient_steps += 1;
    }

    /// The update's means over its minibatches.
    pub(crate) fn mean(self) -> Self {
        let k = self.gradient_steps.max(1) as f64;
        Self {
            policy_loss: self.policy_loss / k,
            value_loss: self.value_loss / k,
            entropy: self.entropy,
            approx_kl: self.approx_kl / k,
            clip_fraction: self.clip_fraction / k,
            gradient_steps: self.gradient_steps,
        }
    }
}

/// Normalises `adv` in place [PPO-4] over its (real) samples: `(A − mean) / (std + 1e-8)`, the
/// sample std (ddof = 1) as torch's `Tensor.std()`. One sample is left as it is (its std is
/// undefined; SB3 skips it, sb3-contrib would divide by NaN).
pub fn normalize_advantages(adv: &mut [f32]) {
    let b = adv.len();
    if b < 2 {
        return;
    }
    let m = adv.iter().map(|a| f64::from(*a)).sum::<f64>() / b as f64;
    let sd = (adv.iter().map(|a| (f64::from(*a) - m).powi(2)).sum::<f64>() / (b - 1) as f64).sqrt();
    adv.iter_mut()
        .for_each(|a| *a = ((f64::from(*a) - m) / (sd + 1e-8)) as f32);
}

/// The learner: the network's flat parameters, Adam, and one worker per shard.
pub struct Ppo {
    /// Flat parameters ([`ParamOffsets`]).
    pub params: Vec<f32>,
    layout: Arc<ParamOffsets>,
    adam: Adam,
    workers: Vec<Worker>,
    grad: Vec<f32>,
    adv: Vec<f32>,
    device: Device,
    /// Hyper-parameters.
    pub cfg: PpoConfig,
}

impl Ppo {
    /// A learner starting from `model`; `device` runs the burn learner and holds the
    /// inference copies [PPO-2].
    pub fn new(model: &Network, cfg: PpoConfig, device: &Device) -> Self {
        let layout = Arc::new(ParamOffsets::of_network(model));
        let params = layout.flat_from_network(model);
        let workers = (0..cfg.update_shards.max(1))
            .map(|_| Worker::new(learner_for(&layout, cfg.learner, device)))
            .collect();
        Self {
            adam: Adam::new(params.len(), cfg.learning_rate as f32, cfg.adam_eps as f32),
            grad: vec![0.0; params.len()],
            params,
            layout,
            workers,
            adv: Vec::new(),
            device: device.clone(),
            cfg,
        }
    }

    /// The flat layout of the parameters.
    pub fn offsets(&self) -> &ParamOffsets {
        &self.layout
    }

    /// The network as a burn module, for rollouts, checkpoints and evaluation.
    pub fn inference_model(&self) -> Network {
        self.layout.network_from_flat(&self.params, &self.device)
    }

    /// The state-independent log σ.
    pub fn log_std(&self) -> &[f32] {
        &self.params[self.layout.log_std()]
    }

    /// One PPO update over `rollout` with its advantages and returns.
    pub fn update(
        &mut self,
        rollout: &Rollout,
        advantages: &[f32],
        returns: &[f32],
        rng: &mut impl rand::Rng,
    ) -> UpdateStats {
        let n = rollout.values.len();
        let bs = self.cfg.batch_size.min(n).max(1);
        let mut idx: Vec<usize> = (0..n).collect();
        let mut stats = UpdateStats::start(self.log_std());
        let coefs = LossCoefs::of(&self.cfg);
        let Self {
            params,
            adam,
            workers,
            grad,
            adv,
            cfg,
            ..
        } = self;
        let threads = rayon::current_num_threads();
        let (new_params, ()) = with_team(
            workers,
            threads,
            rollout,
            returns,
            std::mem::take(params),
            |team| {
                for _ in 0..cfg.n_epochs {
                    idx.shuffle(rng); // [PPO-3]
                    for chunk in idx.chunks(bs) {
                        let b = chunk.len();
                        adv.clear();
                        adv.extend(chunk.iter().map(|&i| advantages[i]));
                        if cfg.normalize_advantage {
                            normalize_advantages(adv);
                        }
                        team.set_minibatch(chunk, adv, coefs);
                        let s = team.grad(grad);
                        clip_global_norm(grad, cfg.max_grad_norm); // [PPO-8]
                        team.with_params(|p| adam.step(p, grad));
                        stats.add_minibatch(&s, b);
                    }
                }
            },
        );
        *params = new_params;
        stats.mean()
    }
}

impl Learner for Ppo {
    fn log_std(&self) -> &[f32] {
        &self.params[self.layout.log_std()]
    }

    fn network(&self, _: &Device) -> Network {
        self.inference_model()
    }

    fn adam(&self) -> &Adam {
        &self.adam
    }

    fn adam_mut(&mut self) -> &mut Adam {
        &mut self.adam
    }
}

/// PPO's loss terms on a burn [`ActorCritic`] (the MLP's autodiff learner and the tests); its
/// tanh goes through the sigmoid, as the update has always computed it.
pub fn ppo_losses(model: &ActorCritic, x: LossInputs, clip_range: f64) -> Losses {
    let (mu, v) = model.forward_with(x.obs.clone(), Tanh::ViaSigmoid); // [b, 5], [b, 1]
    ppo_losses_of(mu, v, model.log_std.val(), x, clip_range)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obs::OBS_DIM;
    use crate::rl::grad_check::{assert_stats_agree, shifted_old_log_probs, whole_batch};
    use crate::rl::loss::coefs::ShardStats;
    use crate::rl::loss::shard::{Shard, ShardGrad};
    use crate::rl::networks::mlp::fused as fused_mlp;
    use crate::rl::networks::mlp::fused::{N_PARAMS, Workspace};
    use crate::rl::ops::gaussian;
    use crate::rl::ppo::burn_learner::BurnGrad;
    use crate::rl::ppo::sb3_init::initial_mlp_state_dict;
    use burn::tensor::Tensor;
    use burn::tensor::TensorData;
    use rand::{RngExt, SeedableRng};

    fn net(seed: u64) -> (ActorCritic, Vec<f32>) {
        net_of(seed, OBS_DIM)
    }

    /// An MLP reading `input` values (115 + lidar rays) and its flat parameters.
    fn net_of(seed: u64, input: usize) -> (ActorCritic, Vec<f32>) {
        let cfg = PpoConfig::default();
        let shape = fused_mlp::MlpShape::new(input);
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        let sd = initial_mlp_state_dict(&cfg, input, &mut rng);
        let mut flat = shape.flat_from_state_dict(&sd).unwrap();
        // non-trivial heads and log σ, so every gradient term is exercised
        for (k, p) in flat.iter_mut().enumerate() {
            if k >= shape.wact() {
                *p += rng.random_range(-0.3..0.3);
            }
        }
        let model = ActorCritic::from_sb3_state_dict_with_input(
            &fused_mlp::state_dict_from_flat(&flat),
            input,
            &Device::flex(),
        )
        .unwrap();
        (model, flat)
    }

    #[test]
    fn advantages_are_normalised_with_the_sample_std() {
        let mut a = [1.0f32, 2.0, 3.0];
        normalize_advantages(&mut a);
        // mean 2, std (ddof 1) 1
        assert!((a[0] + 1.0).abs() < 1e-6 && a[1].abs() < 1e-6 && (a[2] - 1.0).abs() < 1e-6);
        let mut one = [5.0f32];
        normalize_advantages(&mut one);
        assert_eq!(one, [5.0]);
    }

    #[test]
    fn clipped_objective_on_a_toy_batch_matches_hand_computation() {
        let (model, flat) = net(9);
        let dev = Device::flex();
        let obs: Vec<f32> = (0..3 * OBS_DIM)
            .map(|k| ((k % 13) as f32 - 6.0) / 6.0)
            .collect();
        let mut ws = Workspace::default();
        fused_mlp::forward(&flat, &obs, &mut ws);
        let (mu, v) = (ws.mu[..15].to_vec(), ws.v[..3].to_vec());
        let ls = flat[fused_mlp::LOG_STD..].to_vec();
        // actions one unit off the mean; old log-probs chosen to give ratios e^0.5, 1, e^−0.5
        let act: Vec<f32> = mu.iter().map(|m| m + 1.0).collect();
        let lp: Vec<f64> = (0..3)
            .map(|i| gaussian::log_prob(&act[i * 5..i * 5 + 5], &mu[i * 5..i * 5 + 5], &ls))
            .collect();
        let shifts = [0.5, 0.0, -0.5];
        let old: Vec<f32> = lp.iter().zip(shifts).map(|(l, s)| (l - s) as f32).collect();
        let adv = [1.0f32, -2.0, -1.0];
        let ret = [0.5f32, 0.0, -1.0];
        // min(r·A, clip(r)·A): e^.5·1 → clipped 1.2; 1·(−2) = −2; e^−.5·(−1) vs 0.8·(−1) → −0.8
        let want_pg = -(1.2 + -2.0 + -0.8) / 3.0;
        let want_v: f64 = ret
            .iter()
            .zip(&v)
            .map(|(r, v)| (*r as f64 - *v as f64).powi(2))
            .sum::<f64>()
            / 3.0;
        // burn's loss terms
        let t1 = |x: &[f32]| Tensor::<1>::from_data(TensorData::new(x.to_vec(), [x.len()]), &dev);
        let l = ppo_losses(
            &model,
            LossInputs {
                obs: Tensor::from_data(TensorData::new(obs.clone(), [3, OBS_DIM]), &dev),
                actions: Tensor::from_data(TensorData::new(act.clone(), [3, 5]), &dev),
                old_log_probs: t1(&old),
                advantages: t1(&adv),
                returns: t1(&ret),
            },
            0.2,
        );
        let got_pg = l.policy.into_scalar::<f32>() as f64;
        assert!((got_pg - want_pg).abs() < 1e-5, "{got_pg} vs {want_pg}");
        assert!((l.value.into_scalar::<f32>() as f64 - want_v).abs() < 1e-5);
        assert!((l.entropy.into_scalar::<f32>() as f64 - gaussian::entropy(&ls)).abs() < 1e-5);
        // the fused learner's sums
        let shard = Shard {
            obs: &obs,
            actions: &act,
            old_log_probs: &old,
            advantages: &adv,
            returns: &ret,
            weight: 1.0 / 3.0,
            entropy: true,
        };
        let coefs = LossCoefs::of(&PpoConfig::default());
        let mut g = vec![0.0; N_PARAMS];
        let st: ShardStats = fused_mlp::loss_grad(&flat, &shard, coefs, &mut ws, &mut g);
        assert!((st.policy_loss / 3.0 - want_pg).abs() < 1e-5, "{st:?}");
        assert!((st.value_loss / 3.0 - want_v).abs() < 1e-5, "{st:?}");
        assert_eq!(st.clipped, 2);
    }

    fn random_batch(b: usize, seed: u64) -> [Vec<f32>; 5] {
        random_batch_of(b, OBS_DIM, seed)
    }

    fn random_batch_of(b: usize, input: usize, seed: u64) -> [Vec<f32>; 5] {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(seed);
        let mut v =
            |n: usize, r: f32| -> Vec<f32> { (0..n).map(|_| rng.random_range(-r..r)).collect() };
        // log-ratios within ±0.4, so clipped and unclipped samples of both signs occur
        [
            v(b * input, 3.0),
            v(b * 5, 1.5),
            v(b, 0.4),
            v(b, 2.0),
            v(b, 1.0),
        ]
    }

    /// A rollout of given samples (values, rewards and episode starts do not enter the loss).
    fn rollout_of(n_envs: usize, obs: Vec<f32>, actions: Vec<f32>, log_probs: Vec<f32>) -> Rollout {
        let b = log_probs.len();
        Rollout {
            n_envs,
            obs,
            actions,
            log_probs,
            values: vec![0.0; b],
            rewards: vec![0.0; b],
            episode_starts: vec![false; b],
            ..Rollout::default()
        }
    }

    #[test]
    fn fused_gradient_equals_burn_autodiff() {
        fused_gradient_equals_burn_autodiff_at(OBS_DIM);
    }

    #[test]
    fn fused_gradient_equals_burn_autodiff_with_a_lidar() {
        // 115 + 32 rays: every offset past W1 moves, and W1's rows are 147 wide
        fused_gradient_equals_burn_autodiff_at(OBS_DIM + 32);
    }

    fn fused_gradient_equals_burn_autodiff_at(input: usize) {
        let shape = fused_mlp::MlpShape::new(input);
        let (_, flat) = net_of(3, input);
        assert_eq!(flat.len(), shape.n_params());
        let b = 37;
        let [obs, act, shift, adv, ret] = random_batch_of(b, input, 5);
        let mut ws = Workspace::default();
        fused_mlp::forward(&flat, &obs, &mut ws);
        let old = shifted_old_log_probs(&act, &ws.mu, &flat[shape.log_std()..], &shift);
        let shard = whole_batch(&obs, &act, &old, &adv, &ret);
        let coefs = LossCoefs::of(&PpoConfig::default());
        let mut fused = vec![0.0; shape.n_params()];
        let sf = fused_mlp::loss_grad(&flat, &shard, coefs, &mut ws, &mut fused);
        let mut burn = vec![0.0; shape.n_params()];
        let sb = BurnGrad::new(Arc::new(ParamOffsets::mlp(shape)), &Device::flex())
            .loss_grad(&flat, &shard, coefs, &mut burn);
        assert_stats_agree(&sf, &sb, b);
        // every tensor's gradient, relative to its own scale
        let segments = [
            ("W1", shape.w1(), shape.b1()),
            ("b1", shape.b1(), shape.w2pi()),
            ("W2", shape.w2pi(), shape.b2()),
            ("b2", shape.b2(), shape.wact()),
            ("action_net", shape.wact(), shape.wv()),
            ("value_net", shape.wv(), shape.log_std()),
            ("log_std", shape.log_std(), shape.n_params()),
        ];
        // the paper's constants are the 115 shape's offsets
        if input == OBS_DIM {
            assert_eq!(
                (fused_mlp::B1, fused_mlp::WACT, N_PARAMS),
                (shape.b1(), shape.wact(), shape.n_params())
            );
        }
        for (name, a, z) in segments {
            let scale = burn[a..z].iter().map(|g| g.abs()).fold(0.0f32, f32::max);
            assert!(scale > 0.0, "{name}: zero gradient");
            let worst = fused[a..z]
                .iter()
                .zip(&burn[a..z])
                .map(|(x, y)| (x - y).abs())
                .fold(0.0f32, f32::max);
            assert!(worst <= 2e-4 * scale, "{name}: {worst} vs scale {scale}");
        }
    }

    #[test]
    fn shards_sum_to_the_minibatch_gradient_whatever_the_thread_count() {
        let (model, _) = net(4);
        let b = 64;
        let [obs, act, shift, adv, ret] = random_batch(b, 6);
        let rollout = rollout_of(1, obs, act, shift);
        let idx: Vec<usize> = (0..b).rev().collect();
        let advs: Vec<f32> = idx.iter().map(|&i| adv[i]).collect();
        let grad_with = |shards: usize, threads: usize| {
            let cfg = PpoConfig {
                update_shards: shards,
                ..PpoConfig::default()
            };
            let mut ppo = Ppo::new(&model.clone().into(), cfg, &Device::flex());
            let mb = Minibatch {
                rollout: &rollout,
                idx: &idx,
                advantages: &advs,
                returns: &ret,
            };
            let coefs = LossCoefs::of(&PpoConfig::default());
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut g = vec![0.0; N_PARAMS];
            pool.install(|| minibatch_grad(&mut ppo.workers, &ppo.params, &mb, coefs, &mut g));
            g
        };
        let one = grad_with(1, 1);
        let two = grad_with(2, 2);
        assert_eq!(two, grad_with(2, 1), "2 shards: 1 thread vs 2 threads");
        assert_eq!(grad_with(3, 2), grad_with(3, 1));
        let scale = one.iter().map(|g| g.abs()).fold(0.0f32, f32::max);
        let worst = one
            .iter()
            .zip(&two)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max);
        assert!(
            worst <= 1e-5 * scale,
            "1 vs 2 shards: {worst} (scale {scale})"
        );
        assert_ne!(one, vec![0.0; N_PARAMS]);
    }

    #[test]
    fn an_update_is_the_same_on_one_two_or_three_threads() {
        let (model, _) = net(7);
        let b = 200;
        let [obs, act, lp, adv, ret] = random_batch(b, 8);
        let rollout = rollout_of(4, obs, act, lp);
        let run = |shards: usize, threads: usize| {
            let cfg = PpoConfig {
                update_shards: shards,
                batch_size: 64,
                n_epochs: 2,
                ..PpoConfig::default()
            };
            let mut ppo = Ppo::new(&model.clone().into(), cfg, &Device::flex());
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
            let stats = pool.install(|| ppo.update(&rollout, &adv, &ret, &mut rng));
            (ppo.params, stats)
        };
        let (p1, s1) = run(3, 1);
        assert_eq!(
            s1.gradient_steps, 8,
            "4 minibatches (the last of 8) × 2 epochs"
        );
        for threads in [2, 3] {
            let (p, s) = run(3, threads);
            assert_eq!(p, p1, "3 shards on {threads} threads");
            assert_eq!(s, s1);
        }
        let (p2, _) = run(2, 2);
        assert_ne!(p2, model_params(&model), "the update moved the parameters");
    }

    fn model_params(m: &ActorCritic) -> Vec<f32> {
        fused_mlp::flat_from_state_dict(&m.to_sb3_state_dict()).unwrap()
    }
}
