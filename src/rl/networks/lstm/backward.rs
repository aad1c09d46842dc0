//! Backpropagation through time: from the loss's gradients at μ and V back through the heads,
//! then step by step (last first) through both LSTMs, then to the weights of every step.

use super::cell::lstm_cell_backward;
use super::offsets::{LstmDims, LstmOffsets};
use super::workspace::{LstmWorkspace, SeqBatch, grow, step_offsets};
use crate::rl::ops::kernels::{Mat, column_sums, matmul, tanh_backward};

/// Back through one hidden head layer `y = x·Wᵀ + b` of one LSTM (`W` `[o, i]` and `b` at
/// `at = (w, b)` in the flat vector; `dy`, `x` with their row strides, `dx` of `x`'s stride):
/// ∂b = Σ ∂y and ∂W = ∂yᵀ·x into `grad`, ∂x = ∂y·W into `dx`.
#[expect(
    clippy::too_many_arguments,
    reason = "a layer's place, shape and three strided views"
)]
fn head_layer_backward(
    p: &[f32],
    grad: &mut [f32],
    (w, bias): (usize, usize),
    (o, i): (usize, usize),
    n: usize,
    (dy, ldy): (&[f32], usize),
    (x, ldx): (&[f32], usize),
    dx: &mut [f32],
) {
    column_sums(&mut grad[bias..bias + o], dy, ldy, n);
    matmul(
        &mut grad[w..w + o * i],
        i,
        Mat::rows(dy, n, o, ldy).t(),
        Mat::rows(x, n, i, ldx),
        false,
    );
    matmul(
        dx,
        ldx,
        Mat::rows(dy, n, o, ldy),
        Mat::rows(&p[w..w + o * i], o, i, i),
        false,
    );
}

/// Back from `ws.dmu`, `ws.dv` through the heads, then through time through both LSTMs.
pub(super) fn backward(
    lay: &LstmOffsets,
    p: &[f32],
    b: &SeqBatch<'_>,
    ws: &mut LstmWorkspace,
    grad: &mut [f32],
) {
    let LstmDims {
        hidden: hd,
        head: d,
        ..
    } = lay.dims;
    let (h2, d2) = (2 * hd, 2 * d);
    let n = b.rows();
    let s = b.batch_sizes.first().copied().unwrap_or(0);
    for (v, w) in [(&mut ws.dz1, d2), (&mut ws.dz2, d2), (&mut ws.dh, h2)] {
        grow(v, n * w);
    }
    grow(&mut ws.dhn, s * h2);
    grow(&mut ws.dcn, s * h2);
    heads_backward(lay, p, n, ws, grad);
    transpose_w_hh(lay, p, ws);
    backward_through_time(lay, b, ws);
    lstm_weights_backward(lay, b, ws, grad);
}

/// The actor and critic heads: ∂ of their weights into `grad`, and ∂h of every row into `ws.dh`.
fn heads_backward(
    lay: &LstmOffsets,
    p: &[f32],
    n: usize,
    ws: &mut LstmWorkspace,
    grad: &mut [f32],
) {
    let LstmDims {
        hidden: hd,
        head: d,
        action: a,
        ..
    } = lay.dims;
    let (h2, d2) = (2 * hd, 2 * d);
    let (z1, z2) = (&ws.z1[..n * d2], &ws.z2[..n * d2]);
    let (dmu, dv) = (&ws.dmu[..n * a], &ws.dv[..n]);
    // heads: ∂W = ∂outᵀ·in, ∂b = Σ ∂out, ∂in = ∂out·W
    matmul(
        &mut grad[lay.w_act..lay.b_act],
        d,
        Mat::rows(dmu, n, a, a).t(),
        Mat::rows(z2, n, d, d2),
        false,
    );
    column_sums(&mut grad[lay.b_act..lay.w_v], dmu, a, n);
    matmul(
        &mut grad[lay.w_v..lay.b_v],
        d,
        Mat::rows(dv, n, 1, 1).t(),
        Mat::rows(&z2[d..], n, d, d2),
        false,
    );
    column_sums(&mut grad[lay.b_v..lay.log_std], dv, 1, n);
    let dz2 = &mut ws.dz2[..n * d2];
    matmul(
        dz2,
        d2,
        Mat::rows(dmu, n, a, a),
        Mat::rows(&p[lay.w_act..lay.b_act], a, d, d),
        false,
    );
    matmul(
        &mut dz2[d..],
        d2,
        Mat::rows(dv, n, 1, 1),
        Mat::rows(&p[lay.w_v..lay.b_v], 1, d, d),
        false,
    );
    tanh_backward(dz2, z2, d2, d2);
    let dz1 = &mut ws.dz1[..n * d2];
    for l in 0..2 {
        let (dy, x) = ((&dz2[l * d..], d2), (&z1[l * d..], d2));
        head_layer_backward(
            p,
            grad,
            (lay.w2[l], lay.b2[l]),
            (d, d),
            n,
            dy,
            x,
            &mut dz1[l * d..],
        );
    }
    tanh_backward(dz1, z1, d2, d2);
    let dh = &mut ws.dh[..n * h2];
    for l in 0..2 {
        let (dy, x) = ((&dz1[l * d..], d2), (&ws.h[l * hd..], h2));
        head_layer_backward(
            p,
            grad,
            (lay.w1[l], lay.b1[l]),
            (d, hd),
            n,
            dy,
            x,
            &mut dh[l * hd..],
        );
    }
}

/// W_hh of both LSTMs back in row-major `[4H, H]` (into `ws.whh`), the right operand of
/// ∂h_prev = ∂G·W_hh.
fn transpose_w_hh(lay: &LstmOffsets, p: &[f32], ws: &mut LstmWorkspace) {
    let hd = lay.dims.hidden;
    // W_hh itself (the flat vector holds W_hhᵀ) for ∂h_prev = ∂G·W_hh, row-major [4H, H]
    grow(&mut ws.whh, 2 * 4 * hd * hd);
    for l in 0..2 {
        let wt = &p[lay.w_hh[l]..lay.w_hh[l] + 4 * hd * hd];
        for (r, row) in ws.whh[l * 4 * hd * hd..(l + 1) * 4 * hd * hd]
            .chunks_exact_mut(hd)
            .enumerate()
        {
            for (k, v) in row.iter_mut().enumerate() {
                *v = wt[k * 4 * hd + r];
            }
        }
    }
}

/// Through time, last step first: each step's gate gradients (into `ws.g`), carrying ∂h_{t−1}
/// and ∂c_{t−1} of the live rows in `ws.dhn`, `ws.dcn`.
fn backward_through_time(lay: &LstmOffsets, b: &SeqBatch<'_>, ws: &mut LstmWorkspace) {
    let hd = lay.dims.hidden;
    let (h2, h8) = (2 * hd, 8 * hd);
    // through time, last step first; dhn/dcn carry ∂h_{t−1}, ∂c_{t−1} of the live rows
    let steps: Vec<(usize, usize)> = step_offsets(b.batch_sizes).collect();
    let mut n_next = 0usize;
    for &(o, nt) in steps.iter().rev() {
        let dhr = &mut ws.dh[o * h2..(o + nt) * h2];
        for (x, y) in dhr[..n_next * h2].iter_mut().zip(&ws.dhn[..n_next * h2]) {
            *x += *y;
        }
        ws.dcn[n_next * h2..nt * h2].fill(0.0);
        lstm_cell_backward(
            &mut ws.g[o * h8..(o + nt) * h8],
            &ws.cp[o * h2..(o + nt) * h2],
            &ws.tc[o * h2..(o + nt) * h2],
            &ws.dh[o * h2..(o + nt) * h2],
            &mut ws.dcn[..nt * h2],
            hd,
        );
        for l in 0..2 {
            matmul(
                &mut ws.dhn[l * hd..],
                h2,
                Mat::rows(&ws.g[o * h8 + l * 4 * hd..], nt, 4 * hd, h8),
                Mat::rows(
                    &ws.whh[l * 4 * hd * hd..(l + 1) * 4 * hd * hd],
                    4 * hd,
                    hd,
                    hd,
                ),
                false,
            );
        }
        for (r, &st) in b.starts[o..o + nt].iter().enumerate() {
            if st {
                ws.dhn[r * h2..(r + 1) * h2].fill(0.0);
                ws.dcn[r * h2..(r + 1) * h2].fill(0.0);
            }
        }
        n_next = nt;
    }
}

/// The LSTMs' weights, every step at once, from the gate gradients in `ws.g`.
fn lstm_weights_backward(
    lay: &LstmOffsets,
    b: &SeqBatch<'_>,
    ws: &mut LstmWorkspace,
    grad: &mut [f32],
) {
    let LstmDims {
        input: inp,
        hidden: hd,
        ..
    } = lay.dims;
    let (h2, h8) = (2 * hd, 8 * hd);
    let n = b.rows();
    // weights of every step at once (transposed, as stored): ∂W_ihᵀ = xᵀ·∂G,
    // ∂W_hhᵀ = h_prevᵀ·∂G, ∂b_ih = ∂b_hh = Σ ∂G
    let g = &ws.g[..n * h8];
    matmul(
        &mut grad[lay.w_ih..lay.w_ih + h8 * inp],
        h8,
        Mat::rows(b.x, n, inp, inp).t(),
        Mat::rows(g, n, h8, h8),
        false,
    );
    for l in 0..2 {
        matmul(
            &mut grad[lay.w_hh[l]..lay.w_hh[l] + 4 * hd * hd],
            4 * hd,
            Mat::rows(&ws.hp[l * hd..], n, hd, h2).t(),
            Mat::rows(&g[l * 4 * hd..], n, 4 * hd, h8),
            false,
        );
        column_sums(
            &mut grad[lay.b_ih[l]..lay.b_ih[l] + 4 * hd],
            &g[l * 4 * hd..],
            h8,
            n,
        );
        let (lo, hi) = grad.split_at_mut(lay.b_hh[l]);
        hi[..4 * hd].copy_from_slice(&lo[lay.b_ih[l]..lay.b_ih[l] + 4 * hd]);
    }
}
