//! PPO's update (SB3 2.7.1 `PPO.train`, in the spirit of CleanRL's single file: every detail
//! visible). Implementation details followed, each marked `[PPO-n]` where it happens:
//! 1. orthogonal init, gains √2 (hidden), 0.01 (actor head), 1 (value head), zero biases;
//!    state-independent log σ initialised to 0;
//! 2. Adam, ε = 1e-5, constant learning rate;
//! 3. every epoch a fresh random permutation of the whole rollout, split in minibatches;
//! 4. advantages normalised per minibatch with the sample std (torch's default), + 1e-8;
//! 5. clipped surrogate objective, `−E[min(r·Â, clip(r, 1 ± ε)·Â)]`;
//! 6. unclipped value loss, `MSE(R̂, V)` (SB3's `clip_range_vf = None`);
//! 7. entropy bonus of the diagonal Gaussian;
//! 8. global gradient-norm clipping at 0.5 (`clip_grad_norm_`: coef = max/(norm + 1e-6));
//! 9. log-probs of the *unclipped* sampled actions (the env sees them clipped).

use super::gaussian::HALF_LN_2PI;
use super::init::orthogonal;
use super::policy::{ACTION_DIM, ActorCritic, HIDDEN, Tanh};
use super::ppo_config::PpoConfig;
use super::rollout::Rollout;
use super::state_dict::{NamedTensor, StateDict};
use crate::obs::OBS_DIM;
use burn::module::{Module, ParamId};
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use rand::seq::SliceRandom;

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

/// The learner: an actor-critic on an autodiff device and its optimiser.
pub struct Ppo {
    /// The network being trained.
    pub model: ActorCritic,
    optim: ModuleOptimizer,
    device: Device,
    /// Hyper-parameters.
    pub cfg: PpoConfig,
}

/// A state dict of the SB3 architecture with SB3's initialisation [PPO-1].
pub fn initial_state_dict(cfg: &PpoConfig, rng: &mut impl rand::Rng) -> StateDict {
    let mut sd = StateDict::new();
    let mut linear = |name: &str, i: usize, o: usize, gain: f64| {
        let w = if cfg.ortho_init {
            orthogonal(o, i, gain, rng)
        } else {
            // NOTE: without ortho init, a small uniform init keeps the network well-conditioned.
            let bound = 1.0 / (i as f64).sqrt();
            (0..o * i)
                .map(|_| (rand::RngExt::random_range(&mut *rng, -bound..bound)) as f32)
                .collect()
        };
        sd.insert(
            format!("{name}.weight"),
            NamedTensor {
                shape: vec![o, i],
                values: w,
            },
        );
        sd.insert(
            format!("{name}.bias"),
            NamedTensor {
                shape: vec![o],
                values: vec![0.0; o],
            },
        );
    };
    let s2 = std::f64::consts::SQRT_2;
    linear("mlp_extractor.policy_net.0", OBS_DIM, HIDDEN, s2);
    linear("mlp_extractor.policy_net.2", HIDDEN, HIDDEN, s2);
    linear("mlp_extractor.value_net.0", OBS_DIM, HIDDEN, s2);
    linear("mlp_extractor.value_net.2", HIDDEN, HIDDEN, s2);
    linear("action_net", HIDDEN, ACTION_DIM, 0.01);
    linear("value_net", HIDDEN, 1, 1.0);
    sd.insert(
        "log_std".into(),
        NamedTensor {
            shape: vec![ACTION_DIM],
            values: vec![cfg.log_std_init as f32; ACTION_DIM],
        },
    );
    sd
}

fn param_ids(m: &ActorCritic) -> Vec<(ParamId, usize)> {
    let mut ids = Vec::new();
    for l in [&m.pi1, &m.pi2, &m.action, &m.vf1, &m.vf2, &m.value] {
        ids.push((l.weight.id, 2));
        if let Some(b) = &l.bias {
            ids.push((b.id, 1));
        }
    }
    ids.push((m.log_std.id, 1));
    ids
}

impl Ppo {
    /// A learner for `model` (moved onto the autodiff version of `device`) [PPO-2].
    pub fn new(model: ActorCritic, cfg: PpoConfig, device: &Device) -> Self {
        let device = device.clone().autodiff();
        let model = model.to_device(&device).train();
        let optim = AdamConfig::new().with_epsilon(cfg.adam_eps as f32).init();
        Self {
            model,
            optim,
            device,
            cfg,
        }
    }

    /// A copy of the network without autodiff, for rollouts and checkpoints.
    pub fn inference_model(&self) -> ActorCritic {
        self.model.valid()
    }

    /// Saves the optimiser state (for `--resume`).
    ///
    /// # Errors
    /// The file cannot be written.
    pub fn save_optimizer(&self, path: &std::path::Path) -> Result<(), String> {
        self.optim.save(path).map_err(|e| e.to_string())
    }

    /// Restores the optimiser state.
    ///
    /// # Errors
    /// The file cannot be read or does not fit.
    pub fn load_optimizer(&mut self, path: &std::path::Path) -> Result<(), String> {
        let optim = AdamConfig::new()
            .with_epsilon(self.cfg.adam_eps as f32)
            .init();
        self.optim = optim.load(path).map_err(|e| e.to_string())?;
        Ok(())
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
        let mut stats = UpdateStats::default();
        let mut batches = 0usize;
        for _ in 0..self.cfg.n_epochs {
            idx.shuffle(rng); // [PPO-3]
            for chunk in idx.chunks(bs) {
                let s = self.minibatch_step(rollout, advantages, returns, chunk);
                stats.policy_loss += s.policy_loss;
                stats.value_loss += s.value_loss;
                stats.entropy += s.entropy;
                stats.approx_kl += s.approx_kl;
                stats.clip_fraction += s.clip_fraction;
                batches += 1;
            }
        }
        let k = batches.max(1) as f64;
        UpdateStats {
            policy_loss: stats.policy_loss / k,
            value_loss: stats.value_loss / k,
            entropy: stats.entropy / k,
            approx_kl: stats.approx_kl / k,
            clip_fraction: stats.clip_fraction / k,
            gradient_steps: batches,
        }
    }

    fn minibatch_step(
        &mut self,
        r: &Rollout,
        advantages: &[f32],
        returns: &[f32],
        idx: &[usize],
    ) -> UpdateStats {
        let b = idx.len();
        let dev = &self.device;
        let mut obs = Vec::with_capacity(b * OBS_DIM);
        let mut act = Vec::with_capacity(b * ACTION_DIM);
        for &i in idx {
            obs.extend_from_slice(&r.obs[i * OBS_DIM..(i + 1) * OBS_DIM]);
            act.extend_from_slice(&r.actions[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
        }
        let old_lp: Vec<f32> = idx.iter().map(|&i| r.log_probs[i]).collect();
        let mut adv: Vec<f32> = idx.iter().map(|&i| advantages[i]).collect();
        if self.cfg.normalize_advantage && b > 1 {
            // [PPO-4] sample std (ddof = 1), as torch's `Tensor.std()`
            let m = adv.iter().map(|a| *a as f64).sum::<f64>() / b as f64;
            let sd =
                (adv.iter().map(|a| (*a as f64 - m).powi(2)).sum::<f64>() / (b - 1) as f64).sqrt();
            adv.iter_mut()
                .for_each(|a| *a = ((*a as f64 - m) / (sd + 1e-8)) as f32);
        }
        let ret: Vec<f32> = idx.iter().map(|&i| returns[i]).collect();

        let obs = Tensor::<2>::from_data(TensorData::new(obs, [b, OBS_DIM]), dev); // [b, 115]
        let act = Tensor::<2>::from_data(TensorData::new(act, [b, ACTION_DIM]), dev); // [b, 5]
        let old_lp_t = Tensor::<1>::from_data(TensorData::new(old_lp.clone(), [b]), dev); // [b]
        let adv = Tensor::<1>::from_data(TensorData::new(adv, [b]), dev); // [b]
        let ret = Tensor::<1>::from_data(TensorData::new(ret, [b]), dev); // [b]

        let l = ppo_losses(&self.model, obs, act, old_lp_t, adv, ret, &self.cfg);
        let (policy_loss, value_loss, entropy, log_ratio) =
            (l.policy, l.value, l.entropy, l.log_ratio);
        let eps = self.cfg.clip_range;
        let loss = policy_loss.clone() - entropy.clone().mul_scalar(self.cfg.ent_coef)
            + value_loss.clone().mul_scalar(self.cfg.vf_coef);

        let grads = loss.backward();
        let mut gp = GradientsParams::from_grads(grads, &self.model);
        self.clip_global_grad_norm(&mut gp); // [PPO-8]
        let lr = self.cfg.learning_rate;
        self.model = self.optim.step(lr, self.model.clone(), gp);

        let lr_host: Vec<f32> = log_ratio
            .inner()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_default();
        let approx_kl = lr_host
            .iter()
            .map(|l| ((*l as f64).exp() - 1.0) - *l as f64)
            .sum::<f64>()
            / b as f64;
        let clip_fraction = lr_host
            .iter()
            .filter(|l| ((**l as f64).exp() - 1.0).abs() > eps)
            .count() as f64
            / b as f64;
        UpdateStats {
            policy_loss: policy_loss.inner().into_scalar::<f32>() as f64,
            value_loss: value_loss.inner().into_scalar::<f32>() as f64,
            entropy: entropy.inner().into_scalar::<f32>() as f64,
            approx_kl,
            clip_fraction,
            gradient_steps: 1,
        }
    }

    fn clip_global_grad_norm(&self, gp: &mut GradientsParams) {
        let ids = param_ids(&self.model);
        let mut sq = 0.0f64;
        for &(id, rank) in &ids {
            sq += match rank {
                2 => gp
                    .get::<2>(id)
                    .map_or(0.0, |g| (g.clone() * g).sum().into_scalar::<f32>() as f64),
                _ => gp
                    .get::<1>(id)
                    .map_or(0.0, |g| (g.clone() * g).sum().into_scalar::<f32>() as f64),
            };
        }
        let coef = self.cfg.max_grad_norm / (sq.sqrt() + 1e-6);
        if coef >= 1.0 {
            return;
        }
        for &(id, rank) in &ids {
            match rank {
                2 => {
                    if let Some(g) = gp.remove::<2>(id) {
                        gp.register(id, g.mul_scalar(coef));
                    }
                }
                _ => {
                    if let Some(g) = gp.remove::<1>(id) {
                        gp.register(id, g.mul_scalar(coef));
                    }
                }
            }
        }
    }
}

/// The loss terms of one minibatch.
pub struct Losses {
    /// [PPO-5] `−E[min(r·Â, clip(r, 1 − ε, 1 + ε)·Â)]`, shape `[1]`.
    pub policy: Tensor<1>,
    /// [PPO-6] `E[(R̂ − V)²]`, shape `[1]`.
    pub value: Tensor<1>,
    /// [PPO-7] H of the Gaussian, shape `[1]`.
    pub entropy: Tensor<1>,
    /// `log π(a) − log π_old(a)`, shape `[b]`.
    pub log_ratio: Tensor<1>,
}

/// PPO's loss terms for normalised observations `[b, 115]`, raw actions `[b, 5]`, old
/// log-probs, (already normalised) advantages and returns `[b]`.
pub fn ppo_losses(
    model: &ActorCritic,
    obs: Tensor<2>,
    act: Tensor<2>,
    old_lp: Tensor<1>,
    adv: Tensor<1>,
    ret: Tensor<1>,
    cfg: &PpoConfig,
) -> Losses {
    let (mu, v) = model.forward_with(obs, Tanh::ViaSigmoid); // [b, 5], [b, 1]
    let log_std = model.log_std.val(); // [5]
    let ls = log_std.clone().unsqueeze::<2>(); // [1, 5]
    let diff = act - mu; // [b, 5]
    let inv_var = ls.clone().mul_scalar(-2.0).exp(); // [1, 5]
    // [PPO-9] log π(a) of the stored raw action
    let lp = (diff.clone() * diff * inv_var).mul_scalar(-0.5) - ls;
    let lp = lp
        .sum_dim(1)
        .squeeze_dim::<1>(1)
        .sub_scalar(HALF_LN_2PI * ACTION_DIM as f64); // [b]
    let log_ratio = lp - old_lp;
    let ratio = log_ratio.clone().exp(); // [b]
    let eps = cfg.clip_range;
    let pg_loss1 = adv.clone() * ratio.clone();
    let pg_loss2 = adv * ratio.clamp(1.0 - eps, 1.0 + eps);
    let policy = pg_loss1.min_pair(pg_loss2).mean().neg();
    let v_err = ret - v.squeeze_dim::<1>(1);
    let value = (v_err.clone() * v_err).mean();
    // H = Σ (½ + ½ ln 2π + log σ), identical for every sample
    let entropy = log_std.add_scalar(0.5 + HALF_LN_2PI).sum();
    Losses {
        policy,
        value,
        entropy,
        log_ratio,
    }
}

/// Means and values of a batch of normalised observations on an inference model (training's
/// rollouts; evaluation uses [`ActorCritic::forward`]).
pub fn policy_outputs(model: &ActorCritic, obs_n: &[f32], device: &Device) -> (Vec<f32>, Vec<f32>) {
    let b = obs_n.len() / OBS_DIM;
    let x = Tensor::<2>::from_data(TensorData::new(obs_n.to_vec(), [b, OBS_DIM]), device);
    // NOTE: the same tanh as the update, so the first minibatch's ratios are exactly 1.
    let (mu, v) = model.forward_with(x, Tanh::ViaSigmoid);
    (
        mu.into_data().try_to_vec::<f32>().unwrap_or_default(),
        v.into_data().try_to_vec::<f32>().unwrap_or_default(),
    )
}

/// The log σ of a model.
pub fn log_std(model: &ActorCritic) -> Vec<f32> {
    model
        .log_std
        .val()
        .into_data()
        .try_to_vec::<f32>()
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::gaussian;
    use rand::SeedableRng;

    #[test]
    fn clipped_objective_on_a_toy_batch_matches_hand_computation() {
        let cfg = PpoConfig::default();
        let dev = Device::flex();
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(9);
        let model =
            ActorCritic::from_sb3_state_dict(&initial_state_dict(&cfg, &mut rng), &dev).unwrap();
        let obs: Vec<f32> = (0..3 * OBS_DIM)
            .map(|k| ((k % 13) as f32 - 6.0) / 6.0)
            .collect();
        let (mu, v) = policy_outputs(&model, &obs, &dev);
        let ls = log_std(&model);
        // actions one σ (=1) off the mean; old log-probs chosen to give ratios e^0.5, 1, e^−0.5
        let act: Vec<f32> = mu.iter().map(|m| m + 1.0).collect();
        let lp: Vec<f64> = (0..3)
            .map(|i| gaussian::log_prob(&act[i * 5..i * 5 + 5], &mu[i * 5..i * 5 + 5], &ls))
            .collect();
        let shifts = [0.5, 0.0, -0.5];
        let old: Vec<f32> = lp.iter().zip(shifts).map(|(l, s)| (l - s) as f32).collect();
        let adv = [1.0f32, -2.0, -1.0];
        let ret = [0.5f32, 0.0, -1.0];
        let t1 = |x: &[f32]| Tensor::<1>::from_data(TensorData::new(x.to_vec(), [x.len()]), &dev);
        let l = ppo_losses(
            &model,
            Tensor::<2>::from_data(TensorData::new(obs, [3, OBS_DIM]), &dev),
            Tensor::<2>::from_data(TensorData::new(act, [3, 5]), &dev),
            t1(&old),
            t1(&adv),
            t1(&ret),
            &cfg,
        );
        // min(r·A, clip(r)·A): e^.5·1 → clipped 1.2; 1·(−2) = −2; e^−.5·(−1) vs 0.8·(−1) → −0.8
        let want_pg = -(1.2 + -2.0 + -0.8) / 3.0;
        let got_pg = l.policy.into_scalar::<f32>() as f64;
        assert!((got_pg - want_pg).abs() < 1e-5, "{got_pg} vs {want_pg}");
        let want_v: f64 = ret
            .iter()
            .zip(&v)
            .map(|(r, v)| (*r as f64 - *v as f64).powi(2))
            .sum::<f64>()
            / 3.0;
        assert!((l.value.into_scalar::<f32>() as f64 - want_v).abs() < 1e-5);
        assert!((l.entropy.into_scalar::<f32>() as f64 - gaussian::entropy(&ls)).abs() < 1e-5);
    }
}
