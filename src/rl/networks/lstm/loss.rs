//! The PPO loss of a packed batch of sequences and its gradient: forward, the loss at the
//! heads' outputs, then backpropagation through time.

use super::backward::backward;
use super::forward::forward;
use super::offsets::LstmOffsets;
use super::workspace::{LstmWorkspace, SeqBatch, grow};
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::head_grad::{Targets, head_loss_grad};

/// The PPO targets of a packed batch, row for row; `weight` is 1 / (real samples in the
/// minibatch): the masked means of `RecurrentPPO.train`.
pub type SeqTargets<'a> = Targets<'a>;

/// The PPO loss of a packed batch [PPO-4…PPO-9] (`RecurrentPPO.train`: every mean over the
/// mask, i.e. over the real samples only) and its gradient with respect to every parameter
/// (into `grad`, `[n_params]`).
pub fn loss_grad(
    lay: &LstmOffsets,
    p: &[f32],
    b: &SeqBatch<'_>,
    t: &SeqTargets<'_>,
    c: LossCoefs,
    ws: &mut LstmWorkspace,
    grad: &mut [f32],
) -> ShardStats {
    assert_eq!(
        grad.len(),
        lay.n_params,
        "gradient buffer of another network"
    );
    let a = lay.dims.action;
    let n = b.rows();
    forward(lay, p, b, ws);
    grow(&mut ws.dmu, n * a);
    grow(&mut ws.dv, n);
    let (st, d_log_std) = head_loss_grad(
        &ws.mu[..n * a],
        &ws.v[..n],
        &p[lay.log_std..],
        t,
        c,
        &mut ws.dmu[..n * a],
        &mut ws.dv[..n],
    );
    grad[lay.log_std..].copy_from_slice(&d_log_std);
    backward(lay, p, b, ws, grad);
    st
}
