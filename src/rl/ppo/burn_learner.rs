//! The PPO loss gradient of any [`Network`] through burn's autodiff, as a [`ShardGrad`]: the
//! learner of SARL and DS-RNN, and for the MLP the oracle the fused hand-written backward pass
//! is tested against.
//!
//! Per shard: the flat parameters become a network on the autodiff device
//! ([`ParamOffsets::network_from_flat`]), the loss of [`ppo_losses_of`] is differentiated, and
//! a [`ModuleMapper`] turns the network's parameters into their gradients, which leave through
//! the network's own SB3 state dict and the layout: no per-network code.

use crate::obs::ACTION_DIM;
use crate::rl::loss::autodiff::{LossInputs, Losses, ppo_losses_of};
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::shard::{Shard, ShardGrad};
use crate::rl::networks::mlp::module::Tanh;
use crate::rl::networks::network::Network;
use crate::rl::networks::param_offsets::ParamOffsets;
use burn::module::{ModuleMapper, Param};
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};
use std::sync::Arc;

/// A network's loss gradient on an autodiff device.
pub struct BurnGrad {
    layout: Arc<ParamOffsets>,
    device: Device,
}

impl BurnGrad {
    /// Gradients of `layout`'s network on the autodiff version of `device`.
    pub fn new(layout: Arc<ParamOffsets>, device: &Device) -> Self {
        Self {
            layout,
            device: device.clone().autodiff(),
        }
    }
}

fn t1(x: &[f32], dev: &Device) -> Tensor<1> {
    Tensor::from_data(TensorData::new(x.to_vec(), [x.len()]), dev)
}

/// μ `[b, 5]` and V `[b, 1]` as the update computes them: the MLP's tanh through the sigmoid
/// ([`Tanh::ViaSigmoid`], as its burn learner always has), the others' own forward.
pub fn training_forward(net: &Network, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
    match net {
        Network::Mlp(n) => n.forward_with(obs, Tanh::ViaSigmoid),
        other => other.forward(obs),
    }
}

/// PPO's loss terms of `net` on a minibatch.
pub fn network_losses(net: &Network, x: LossInputs, clip_range: f64) -> Losses {
    let (mu, v) = training_forward(net, x.obs.clone());
    ppo_losses_of(mu, v, net.log_std(), x, clip_range)
}

/// Replaces every parameter by its gradient (zeros where it has none, e.g. buffers).
struct ToGradients<'a>(&'a GradientsParams);

impl ModuleMapper for ToGradients<'_> {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let g = self
            .0
            .get::<D>(param.id)
            .unwrap_or_else(|| param.val().inner().zeros_like());
        Param::from_tensor(g)
    }
}

/// The minibatch tensors of a shard on `dev`.
pub fn shard_inputs(s: &Shard<'_>, dev: &Device) -> LossInputs {
    let b = s.returns.len();
    let dim = s.obs.len() / b.max(1);
    LossInputs {
        obs: Tensor::from_data(TensorData::new(s.obs.to_vec(), [b, dim]), dev),
        actions: Tensor::from_data(TensorData::new(s.actions.to_vec(), [b, ACTION_DIM]), dev),
        old_log_probs: t1(s.old_log_probs, dev),
        advantages: t1(s.advantages, dev),
        returns: t1(s.returns, dev),
    }
}

impl ShardGrad for BurnGrad {
    fn n_params(&self) -> usize {
        self.layout.n_params()
    }

    fn loss_grad(
        &mut self,
        params: &[f32],
        s: &Shard<'_>,
        c: LossCoefs,
        grad: &mut [f32],
    ) -> ShardStats {
        let dev = &self.device;
        let b = s.returns.len();
        let model = self.layout.network_from_flat(params, dev).train();
        let l = network_losses(&model, shard_inputs(s, dev), f64::from(c.clip_range));
        // the shard's share of the minibatch means; the entropy bonus once per minibatch
        let share = f64::from(s.weight) * b as f64;
        let mut loss = (l.policy.clone() + l.value.clone().mul_scalar(c.vf_coef)).mul_scalar(share);
        if s.entropy {
            loss = loss - l.entropy.mul_scalar(c.ent_coef);
        }
        let g = loss.backward();
        let gp = match &model {
            Network::Mlp(n) => GradientsParams::from_grads(g, n),
            Network::Sarl(n) => GradientsParams::from_grads(g, n),
            Network::DsRnn(n) => GradientsParams::from_grads(g, n),
            Network::Lstm(n) => GradientsParams::from_grads(g, n.tensors()),
        };
        let grads = model.map_params(&mut ToGradients(&gp));
        grad.copy_from_slice(&self.layout.gather(&grads.to_sb3_state_dict()));
        let lr: Vec<f64> = l
            .log_ratio
            .inner()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap_or_default()
            .into_iter()
            .map(f64::from)
            .collect();
        let scalar = |t: Tensor<1>| f64::from(t.inner().into_scalar::<f32>()) * b as f64;
        ShardStats {
            policy_loss: scalar(l.policy),
            value_loss: scalar(l.value),
            approx_kl: lr.iter().map(|l| (l.exp() - 1.0) - l).sum(),
            clipped: lr
                .iter()
                .filter(|l| (l.exp() - 1.0).abs() > f64::from(c.clip_range))
                .count(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obs::OBS_DIM;
    use crate::rl::config::ppo::PpoConfig;
    use crate::rl::networks::Architecture;
    use crate::rl::ppo::sb3_init::initial_sb3_state_dict;
    use rand::{RngExt, SeedableRng};

    /// The shard's loss `Σ share·(L_pg + c_v·L_v) − c_H·H` on the plain device.
    fn loss(layout: &ParamOffsets, p: &[f32], s: &Shard<'_>, c: LossCoefs) -> f64 {
        let dev = Device::flex();
        let net = layout.network_from_flat(p, &dev);
        let l = network_losses(&net, shard_inputs(s, &dev), f64::from(c.clip_range));
        let v = |t: Tensor<1>| f64::from(t.into_scalar::<f32>());
        let share = f64::from(s.weight) * s.returns.len() as f64;
        share * (v(l.policy) + f64::from(c.vf_coef) * v(l.value))
            - f64::from(c.ent_coef) * v(l.entropy)
    }

    /// Along each tensor's own gradient direction d = g_T/‖g_T‖, the central difference of the
    /// loss must equal ‖g_T‖; a wrong or missing term changes either side.
    fn check_against_finite_differences(arch: Architecture) {
        let layout = Arc::new(ParamOffsets::of(arch));
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(5);
        let mut p = layout
            .flat_from_state_dict(&initial_sb3_state_dict(
                arch,
                &PpoConfig::default(),
                &mut rng,
            ))
            .unwrap();
        // non-trivial heads and log σ, so every gradient term is exercised
        for (name, r) in layout.tensors() {
            if !name.starts_with("features_extractor") {
                p[r].iter_mut()
                    .for_each(|x| *x += rng.random_range(-0.3..0.3));
            }
        }
        let b = 12;
        let mut v =
            |n: usize, r: f32| -> Vec<f32> { (0..n).map(|_| rng.random_range(-r..r)).collect() };
        let (obs, actions, adv, ret) = (v(b * OBS_DIM, 2.0), v(b * 5, 1.5), v(b, 2.0), v(b, 1.0));
        // old log-probs near the current ones: ratios inside and outside the clip range
        let old: Vec<f32> = {
            let dev = Device::flex();
            let net = layout.network_from_flat(&p, &dev);
            let (mu, _) = net.forward(Tensor::from_data(
                TensorData::new(obs.clone(), [b, OBS_DIM]),
                &dev,
            ));
            let mu = mu.into_data().try_to_vec::<f32>().unwrap();
            let ls = &p[layout.log_std()];
            let shift = v(b, 0.4);
            (0..b)
                .map(|i| {
                    (crate::rl::ops::gaussian::log_prob(
                        &actions[i * 5..i * 5 + 5],
                        &mu[i * 5..i * 5 + 5],
                        ls,
                    ) - f64::from(shift[i])) as f32
                })
                .collect()
        };
        let s = Shard {
            obs: &obs,
            actions: &actions,
            old_log_probs: &old,
            advantages: &adv,
            returns: &ret,
            weight: 1.0 / b as f32,
            entropy: true,
        };
        let c = LossCoefs::of(&PpoConfig::default());
        let mut g = vec![0.0; layout.n_params()];
        BurnGrad::new(layout.clone(), &Device::flex()).loss_grad(&p, &s, c, &mut g);
        let mut checked = 0;
        for (name, r) in layout.tensors() {
            let norm = g[r.clone()]
                .iter()
                .map(|x| f64::from(*x).powi(2))
                .sum::<f64>()
                .sqrt();
            if norm < 1e-3 {
                continue; // too small for an f32 difference quotient
            }
            let eps = 1e-3;
            let step = |sign: f64| {
                let mut q = p.clone();
                for k in r.clone() {
                    q[k] += (sign * eps * f64::from(g[k]) / norm) as f32;
                }
                loss(&layout, &q, &s, c)
            };
            let fd = (step(1.0) - step(-1.0)) / (2.0 * eps);
            assert!(
                (fd - norm).abs() < 0.05 * norm + 1e-4,
                "{arch} {name}: difference quotient {fd} vs gradient norm {norm}"
            );
            checked += 1;
        }
        assert!(
            checked >= 10,
            "{arch}: only {checked} tensors had a gradient to check"
        );
    }

    #[test]
    fn sarl_gradient_matches_finite_differences() {
        check_against_finite_differences(Architecture::Sarl);
    }

    #[test]
    fn ds_rnn_gradient_matches_finite_differences() {
        check_against_finite_differences(Architecture::DsRnn);
    }
}
