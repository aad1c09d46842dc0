//! The forward pass over a packed batch of sequences: the input projection of every step at
//! once, then per step the recurrent gemm and the cell, then the actor and critic heads.

use super::cell::lstm_cell;
use super::offsets::{LstmDims, LstmOffsets};
use super::workspace::{LstmWorkspace, SeqBatch, grow, step_offsets};
use crate::rl::ops::kernels::{Mat, add_bias, bias_tanh, matmul};

/// Copies rows `[S, 2H]` of a state into the step's block, zeroing those that start an episode
/// (`_process_sequence`: `(1 − episode_start) · state`).
fn masked_rows(dst: &mut [f32], src: &[f32], starts: &[bool], w: usize) {
    for ((d, s), &st) in dst.chunks_exact_mut(w).zip(src.chunks_exact(w)).zip(starts) {
        if st {
            d.fill(0.0);
        } else {
            d.copy_from_slice(s);
        }
    }
}

/// μ `[N, A]`, V `[N]` (into `ws.mu`, `ws.v`) and the final states of a packed batch; `ws.h`,
/// `ws.c` hold each row's states after its step.
pub fn forward(lay: &LstmOffsets, p: &[f32], b: &SeqBatch<'_>, ws: &mut LstmWorkspace) {
    assert_eq!(p.len(), lay.n_params, "not the flat LSTM policy");
    let LstmDims {
        input: inp,
        hidden: hd,
        head: d,
        action: a,
    } = lay.dims;
    let (h2, h8, d2) = (2 * hd, 8 * hd, 2 * d);
    let n = b.rows();
    assert_eq!(b.x.len(), n * inp, "inputs of another batch");
    for (v, w) in [
        (&mut ws.g, h8),
        (&mut ws.hp, h2),
        (&mut ws.cp, h2),
        (&mut ws.c, h2),
        (&mut ws.tc, h2),
        (&mut ws.h, h2),
        (&mut ws.z1, d2),
        (&mut ws.z2, d2),
        (&mut ws.mu, a),
        (&mut ws.v, 1),
    ] {
        grow(v, n * w);
    }
    input_projection(lay, p, b, ws);
    forward_through_time(lay, p, b, ws);
    heads_forward(lay, p, n, ws);
}

/// The input projection of every step at once, `G = x·W_ihᵀ + b_ih + b_hh`, into `ws.g`.
fn input_projection(lay: &LstmOffsets, p: &[f32], b: &SeqBatch<'_>, ws: &mut LstmWorkspace) {
    let LstmDims {
        input: inp,
        hidden: hd,
        ..
    } = lay.dims;
    let h8 = 8 * hd;
    let n = b.rows();
    // the input projection of every step at once, then both biases
    let g = &mut ws.g[..n * h8];
    matmul(
        g,
        h8,
        Mat::rows(b.x, n, inp, inp),
        Mat::rows(&p[lay.w_ih..lay.w_ih + h8 * inp], inp, h8, h8),
        false,
    );
    let mut bias = vec![0.0f32; h8];
    for l in 0..2 {
        let (bi, bh) = (&p[lay.b_ih[l]..], &p[lay.b_hh[l]..]);
        for j in 0..4 * hd {
            bias[l * 4 * hd + j] = bi[j] + bh[j];
        }
    }
    add_bias(g, h8, &bias);
}

/// Step by step: each step's recurrent product `G_t += h_{t−1}·W_hhᵀ` of its live rows (their
/// state masked where an episode starts), then the cell; the states into `ws.h`, `ws.c`.
fn forward_through_time(lay: &LstmOffsets, p: &[f32], b: &SeqBatch<'_>, ws: &mut LstmWorkspace) {
    let hd = lay.dims.hidden;
    let (h2, h8) = (2 * hd, 8 * hd);
    let mut prev: Option<usize> = None;
    for (o, nt) in step_offsets(b.batch_sizes) {
        let rows = o * h2..(o + nt) * h2;
        let starts = &b.starts[o..o + nt];
        match prev {
            None => {
                masked_rows(&mut ws.hp[rows.clone()], &b.h0[..nt * h2], starts, h2);
                masked_rows(&mut ws.cp[rows.clone()], &b.c0[..nt * h2], starts, h2);
            }
            Some(po) => {
                let prev_rows = po * h2..(po + nt) * h2;
                masked_rows(
                    &mut ws.hp[rows.clone()],
                    &ws.h[prev_rows.clone()],
                    starts,
                    h2,
                );
                masked_rows(&mut ws.cp[rows.clone()], &ws.c[prev_rows], starts, h2);
            }
        }
        for l in 0..2 {
            matmul(
                &mut ws.g[o * h8 + l * 4 * hd..],
                h8,
                Mat::rows(&ws.hp[o * h2 + l * hd..], nt, hd, h2),
                Mat::rows(
                    &p[lay.w_hh[l]..lay.w_hh[l] + 4 * hd * hd],
                    hd,
                    4 * hd,
                    4 * hd,
                ),
                true,
            );
        }
        // NOTE: the cell kernel works per LSTM on rows of width 4H; both LSTMs of a row sit side
        // by side, so the `[nt, 8H]` block is `2·nt` rows of one LSTM.
        lstm_cell(
            &mut ws.g[o * h8..(o + nt) * h8],
            &ws.cp[rows.clone()],
            &mut ws.c[rows.clone()],
            &mut ws.tc[rows.clone()],
            &mut ws.h[rows],
            hd,
        );
        prev = Some(o);
    }
}

/// The actor and critic heads on the LSTMs' h: μ into `ws.mu`, V into `ws.v`.
fn heads_forward(lay: &LstmOffsets, p: &[f32], n: usize, ws: &mut LstmWorkspace) {
    let LstmDims {
        hidden: hd,
        head: d,
        action: a,
        ..
    } = lay.dims;
    let (h2, d2) = (2 * hd, 2 * d);
    // heads: pi on the actor's h, vf on the critic's; each layer's two nets sit side by side in
    // a `[n, 2D]` block, the first reading the LSTMs' h (width H), the second that block (D)
    for (layer, (w, b, k)) in [(lay.w1, lay.b1, hd), (lay.w2, lay.b2, d)]
        .into_iter()
        .enumerate()
    {
        let (x, ldx, z) = if layer == 0 {
            (&ws.h[..], h2, &mut ws.z1)
        } else {
            (&ws.z1[..], d2, &mut ws.z2)
        };
        for l in 0..2 {
            matmul(
                &mut z[l * d..],
                d2,
                Mat::rows(&x[l * k..], n, k, ldx),
                Mat::rows(&p[w[l]..w[l] + d * k], d, k, k).t(),
                false,
            );
        }
        let bias: Vec<f32> = [&p[b[0]..b[0] + d], &p[b[1]..b[1] + d]].concat();
        bias_tanh(&mut z[..n * d2], d2, &bias);
    }
    matmul(
        &mut ws.mu[..n * a],
        a,
        Mat::rows(&ws.z2, n, d, d2),
        Mat::rows(&p[lay.w_act..lay.b_act], a, d, d).t(),
        false,
    );
    add_bias(&mut ws.mu[..n * a], a, &p[lay.b_act..lay.w_v]);
    matmul(
        &mut ws.v[..n],
        1,
        Mat::rows(&ws.z2[d..], n, d, d2),
        Mat::rows(&p[lay.w_v..lay.b_v], 1, d, d).t(),
        false,
    );
    add_bias(&mut ws.v[..n], 1, &p[lay.b_v..lay.log_std]);
}
