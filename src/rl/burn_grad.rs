//! The PPO loss gradient of a burn module through burn's autodiff, as a [`ShardGrad`]: the
//! generic path for networks without a fused learner, and the oracle the fused MLP's
//! hand-written backward pass is tested against.

use super::data_parallel::{LossCoefs, Shard, ShardGrad, ShardStats};
use super::fused_mlp::{self, N_PARAMS};
use super::policy::{ACTION_DIM, ActorCritic};
use super::ppo::{LossInputs, ppo_losses};
use super::state_dict::{NamedTensor, StateDict};
use crate::obs::OBS_DIM;
use burn::module::Module;
use burn::optim::GradientsParams;
use burn::tensor::{Device, Tensor, TensorData};

/// [`ActorCritic`] on an autodiff device.
pub struct BurnMlpGrad {
    device: Device,
}

impl BurnMlpGrad {
    /// Gradients on the autodiff version of `device`.
    pub fn new(device: &Device) -> Self {
        Self {
            device: device.clone().autodiff(),
        }
    }
}

fn t1(x: &[f32], dev: &Device) -> Tensor<1> {
    Tensor::from_data(TensorData::new(x.to_vec(), [x.len()]), dev)
}

impl ShardGrad for BurnMlpGrad {
    fn n_params(&self) -> usize {
        N_PARAMS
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
        let model = ActorCritic::from_sb3_state_dict(&fused_mlp::state_dict_from_flat(params), dev)
            .expect("the flat layout is the SB3 MLP")
            .train();
        let l = ppo_losses(
            &model,
            LossInputs {
                obs: Tensor::from_data(TensorData::new(s.obs.to_vec(), [b, OBS_DIM]), dev),
                actions: Tensor::from_data(
                    TensorData::new(s.actions.to_vec(), [b, ACTION_DIM]),
                    dev,
                ),
                old_log_probs: t1(s.old_log_probs, dev),
                advantages: t1(s.advantages, dev),
                returns: t1(s.returns, dev),
            },
            f64::from(c.clip_range),
        );
        // the shard's share of the minibatch means; the entropy bonus once per minibatch
        let share = f64::from(s.weight) * b as f64;
        let mut loss = (l.policy.clone() + l.value.clone().mul_scalar(c.vf_coef)).mul_scalar(share);
        if s.entropy {
            loss = loss - l.entropy.mul_scalar(c.ent_coef);
        }
        let gp = GradientsParams::from_grads(loss.backward(), &model);
        let mut sd = StateDict::new();
        let mut put = |name: &str, t: Option<Vec<f32>>, shape: Vec<usize>| {
            let n = shape.iter().product();
            sd.insert(
                name.to_string(),
                NamedTensor {
                    shape,
                    values: t.unwrap_or_else(|| vec![0.0; n]),
                },
            );
        };
        let host = |t: Tensor<2>| t.into_data().try_to_vec::<f32>().ok();
        for (name, lin) in model.linears() {
            let [i, o] = lin.weight.val().dims();
            // burn holds (in, out); the flat layout is PyTorch's (out, in)
            put(
                &format!("{name}.weight"),
                gp.get::<2>(lin.weight.id).and_then(|g| host(g.transpose())),
                vec![o, i],
            );
            let bias = lin.bias.as_ref().expect("SB3 linears have biases");
            put(
                &format!("{name}.bias"),
                gp.get::<1>(bias.id)
                    .and_then(|g| g.into_data().try_to_vec::<f32>().ok()),
                vec![o],
            );
        }
        put(
            "log_std",
            gp.get::<1>(model.log_std.id)
                .and_then(|g| g.into_data().try_to_vec::<f32>().ok()),
            vec![ACTION_DIM],
        );
        grad.copy_from_slice(
            &fused_mlp::flat_from_state_dict(&sd).expect("every tensor of the SB3 MLP"),
        );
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
