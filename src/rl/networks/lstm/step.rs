//! One step of a batch of envs with the recurrent state carried between steps: the rollout's
//! [`step`], and the actor-only [`actor_step`] that evaluation runs.

use super::cell::lstm_cell;
use super::forward::forward;
use super::offsets::{LstmDims, LstmOffsets};
use super::workspace::{LstmWorkspace, SeqBatch, grow};
use crate::rl::ops::kernels::{Mat, add_bias, bias_tanh, matmul};

/// The recurrent state of a batch of envs: hidden and cell states of both LSTMs `[B, 2H]` each
/// (actor | critic), zero at the start (sb3-contrib's `_last_lstm_states`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LstmState {
    /// Hidden states `[B, 2H]`.
    pub h: Vec<f32>,
    /// Cell states `[B, 2H]`.
    pub c: Vec<f32>,
}

impl LstmState {
    /// Zero states for `envs` envs.
    pub fn zeros(lay: &LstmOffsets, envs: usize) -> Self {
        let w = 2 * lay.dims.hidden;
        Self {
            h: vec![0.0; envs * w],
            c: vec![0.0; envs * w],
        }
    }
}

/// One step for a batch of envs (`RecurrentActorCriticPolicy.forward` with sequence length 1):
/// μ and V into `ws.mu`, `ws.v`; `state` advances (reset first where `starts`).
pub fn step(
    lay: &LstmOffsets,
    p: &[f32],
    x: &[f32],
    starts: &[bool],
    state: &mut LstmState,
    ws: &mut LstmWorkspace,
) {
    step_rows(lay, p, x, starts, &mut state.h, &mut state.c, ws);
}

/// [`step`] on rows of a state held in slices (`h`, `c`: `[B, 2H]`).
pub fn step_rows(
    lay: &LstmOffsets,
    p: &[f32],
    x: &[f32],
    starts: &[bool],
    h: &mut [f32],
    c: &mut [f32],
    ws: &mut LstmWorkspace,
) {
    let b = starts.len();
    let w = 2 * lay.dims.hidden;
    let sizes = [b];
    forward(
        lay,
        p,
        &SeqBatch {
            batch_sizes: if b == 0 { &[] } else { &sizes },
            x,
            starts,
            h0: h,
            c0: c,
        },
        ws,
    );
    h.copy_from_slice(&ws.h[..b * w]);
    c.copy_from_slice(&ws.c[..b * w]);
}

/// The actor's half of [`step`], for evaluation, which needs no V: μ of `n` rows of inputs
/// into `ws.mu`, and the actor LSTM's state (`h`, `c`: `[n, H]`) advances. The same kernels on
/// the actor's columns of the same weights, so μ equals [`step`]'s bit for bit (tested) at
/// half its cost.
pub fn actor_step(
    lay: &LstmOffsets,
    p: &[f32],
    x: &[f32],
    h: &mut [f32],
    c: &mut [f32],
    ws: &mut LstmWorkspace,
) {
    assert_eq!(p.len(), lay.n_params, "not the flat LSTM policy");
    let LstmDims {
        input: inp,
        hidden: hd,
        head: d,
        action: a,
    } = lay.dims;
    let (h4, h8) = (4 * hd, 8 * hd);
    let n = h.len() / hd;
    assert!(
        x.len() == n * inp && c.len() == n * hd,
        "inputs of another batch"
    );
    for (v, w) in [
        (&mut ws.g, h4),
        (&mut ws.cp, hd),
        (&mut ws.tc, hd),
        (&mut ws.z1, d),
        (&mut ws.z2, d),
        (&mut ws.mu, a),
    ] {
        grow(v, n * w);
    }
    let g = &mut ws.g[..n * h4];
    // W_ih is `[I, 8H]` with the actor's gates in the first 4H columns
    matmul(
        g,
        h4,
        Mat::rows(x, n, inp, inp),
        Mat::rows(&p[lay.w_ih..lay.w_ih + h8 * inp], inp, h4, h8),
        false,
    );
    let bias: Vec<f32> = (0..h4)
        .map(|j| p[lay.b_ih[0] + j] + p[lay.b_hh[0] + j])
        .collect();
    add_bias(g, h4, &bias);
    matmul(
        g,
        h4,
        Mat::rows(h, n, hd, hd),
        Mat::rows(&p[lay.w_hh[0]..lay.w_hh[0] + h4 * hd], hd, h4, h4),
        true,
    );
    let cp = &mut ws.cp[..n * hd];
    cp.copy_from_slice(c);
    lstm_cell(g, cp, c, &mut ws.tc[..n * hd], h, hd);
    for (layer, (w, b, k)) in [(lay.w1[0], lay.b1[0], hd), (lay.w2[0], lay.b2[0], d)]
        .into_iter()
        .enumerate()
    {
        let (x, z) = if layer == 0 {
            (&*h, &mut ws.z1)
        } else {
            (&ws.z1[..], &mut ws.z2)
        };
        let z = &mut z[..n * d];
        matmul(
            z,
            d,
            Mat::rows(x, n, k, k),
            Mat::rows(&p[w..w + d * k], d, k, k).t(),
            false,
        );
        bias_tanh(z, d, &p[b..b + d]);
    }
    let mu = &mut ws.mu[..n * a];
    matmul(
        mu,
        a,
        Mat::rows(&ws.z2, n, d, d),
        Mat::rows(&p[lay.w_act..lay.b_act], a, d, d).t(),
        false,
    );
    add_bias(mu, a, &p[lay.b_act..lay.w_v]);
}
