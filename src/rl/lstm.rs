//! The LSTM actor-critic of SPEC §11.5 (sb3-contrib `RecurrentActorCriticPolicy`, `MlpLstmPolicy`
//! defaults: `shared_lstm = False`, `enable_critic_lstm = True`) over one flat parameter vector,
//! with its forward pass over a batch of sequences and backpropagation through time written out
//! by hand on top of [`super::kernels`].
//!
//! ```text
//! x [N,IN] ─ W_ih [8H,IN] (rows 0..4H: lstm_actor, 4H..8H: lstm_critic) + b_ih + b_hh → G [N,8H]
//! per step t:  G_t += (1 − start_t)·h_{t−1} · W_hhᵀ        (one gemm per LSTM, only live rows)
//!              i, f, g, o = σ, σ, tanh, σ of G_t (PyTorch gate order)
//!              c_t = f ⊙ (1 − start_t)·c_{t−1} + i ⊙ g,   h_t = o ⊙ tanh(c_t)
//! h_actor ─ pi [D,D] tanh ─ action_net → μ [N,A];   h_critic ─ vf [D,D] tanh ─ value_net → V [N]
//! ```
//!
//! Sequences are *packed* as `torch.nn.utils.rnn.pack_sequence` does: sorted by length
//! (longest first), step-major, so the live rows of step `t` are the first `n_t` rows of its
//! block. Padding (sb3-contrib's `pad`) never reaches the network: a padded step comes after
//! every real step of its sequence, so it cannot change them, and its loss is masked out; the
//! packed layout computes exactly the unmasked terms.

use super::data_parallel::{LossCoefs, ShardStats};
use super::head_grad::{Targets, head_loss_grad};
use super::init::orthogonal;
use super::kernels::{
    Mat, add_bias, bias_tanh, column_sums, matmul, multiversion, tanh, tanh_backward,
};
use super::state_dict::{NamedTensor, StateDict, StateDictError, take};
use rand::RngExt;

/// Name of this architecture in checkpoint metadata.
pub const ARCH: &str = "sb3c_lstm_115_256_64x64_tanh";

/// Sizes of the network (the paper's: 115 → LSTM 256 → [64, 64] → 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LstmDims {
    /// Observation length.
    pub input: usize,
    /// `lstm_hidden_size`.
    pub hidden: usize,
    /// Width of both layers of the pi and vf heads.
    pub head: usize,
    /// Action length.
    pub action: usize,
}

impl LstmDims {
    /// SPEC §11.5.
    pub const PAPER: Self = Self {
        input: crate::obs::OBS_DIM,
        hidden: 256,
        head: 64,
        action: super::policy::ACTION_DIM,
    };

    /// The paper's sizes reading `input` observation values (115 + the rays of a lidar).
    pub const fn with_input(input: usize) -> Self {
        Self {
            input,
            ..Self::PAPER
        }
    }

    /// FLOPs of one sample's forward pass (multiply-adds count 2).
    pub fn forward_flops(&self) -> usize {
        let (i, h, d, a) = (self.input, self.hidden, self.head, self.action);
        2 * (2 * 4 * h * (i + h) + 2 * (h * d + d * d) + d * (a + 1))
    }

    /// FLOPs of one training sample: forward, then backward to every weight and through time
    /// (no gradient for the observation).
    pub fn train_flops(&self) -> usize {
        let (i, h, d, a) = (self.input, self.hidden, self.head, self.action);
        let backward =
            2 * (2 * 4 * h * (i + 2 * h) + 2 * (2 * h * d + 2 * d * d) + 2 * d * (a + 1));
        self.forward_flops() + backward
    }
}

/// Where each tensor lives in the flat parameter vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The sizes.
    pub dims: LstmDims,
    /// `[IN, 8H]`: `lstm_actor.weight_ih_l0ᵀ` beside `lstm_critic.weight_ih_l0ᵀ` (stored
    /// transposed: the products then read their right operand row-major, ≈ 3× faster in gemm).
    pub w_ih: usize,
    /// `[H, 4H]` each: `lstm_actor.weight_hh_l0ᵀ`, `lstm_critic.weight_hh_l0ᵀ` (transposed).
    pub w_hh: [usize; 2],
    /// `[4H]` each: `lstm_actor.bias_ih_l0`, `lstm_critic.bias_ih_l0`.
    pub b_ih: [usize; 2],
    /// `[4H]` each: `lstm_actor.bias_hh_l0`, `lstm_critic.bias_hh_l0`.
    pub b_hh: [usize; 2],
    /// `[D, H]` each: `mlp_extractor.{policy,value}_net.0.weight`.
    pub w1: [usize; 2],
    /// `[D]` each.
    pub b1: [usize; 2],
    /// `[D, D]` each: `mlp_extractor.{policy,value}_net.2.weight`.
    pub w2: [usize; 2],
    /// `[D]` each.
    pub b2: [usize; 2],
    /// `[A, D]`: `action_net.weight`.
    pub w_act: usize,
    /// `[A]`.
    pub b_act: usize,
    /// `[1, D]`: `value_net.weight`.
    pub w_v: usize,
    /// `[1]`.
    pub b_v: usize,
    /// `[A]`: `log_std`.
    pub log_std: usize,
    /// Parameters in all.
    pub n_params: usize,
}

impl Layout {
    /// The layout of `dims`.
    pub const fn new(dims: LstmDims) -> Self {
        let (i, h, d, a) = (dims.input, dims.hidden, dims.head, dims.action);
        let w_ih = 0;
        let w_hh0 = w_ih + 8 * h * i;
        let w_hh1 = w_hh0 + 4 * h * h;
        let b_ih0 = w_hh1 + 4 * h * h;
        let b_hh0 = b_ih0 + 4 * h;
        let b_ih1 = b_hh0 + 4 * h;
        let b_hh1 = b_ih1 + 4 * h;
        let w1_0 = b_hh1 + 4 * h;
        let b1_0 = w1_0 + d * h;
        let w2_0 = b1_0 + d;
        let b2_0 = w2_0 + d * d;
        let w1_1 = b2_0 + d;
        let b1_1 = w1_1 + d * h;
        let w2_1 = b1_1 + d;
        let b2_1 = w2_1 + d * d;
        let w_act = b2_1 + d;
        let b_act = w_act + a * d;
        let w_v = b_act + a;
        let b_v = w_v + d;
        let log_std = b_v + 1;
        Self {
            dims,
            w_ih,
            w_hh: [w_hh0, w_hh1],
            b_ih: [b_ih0, b_ih1],
            b_hh: [b_hh0, b_hh1],
            w1: [w1_0, w1_1],
            b1: [b1_0, b1_1],
            w2: [w2_0, w2_1],
            b2: [b2_0, b2_1],
            w_act,
            b_act,
            w_v,
            b_v,
            log_std,
            n_params: log_std + a,
        }
    }

    /// Every SB3 tensor: (name, PyTorch shape, offset, row stride when stored transposed:
    /// element `(r, k)` of a transposed `[R, K]` tensor sits at `offset + k·stride + r`).
    pub fn tensors(&self) -> Vec<(String, Vec<usize>, usize, Option<usize>)> {
        let LstmDims {
            input: i,
            hidden: h,
            head: d,
            action: a,
        } = self.dims;
        let mut out = Vec::new();
        for (l, lstm) in ["lstm_actor", "lstm_critic"].iter().enumerate() {
            let (ih, hh) = (self.w_ih + l * 4 * h, self.w_hh[l]);
            out.push((
                format!("{lstm}.weight_ih_l0"),
                vec![4 * h, i],
                ih,
                Some(8 * h),
            ));
            out.push((
                format!("{lstm}.weight_hh_l0"),
                vec![4 * h, h],
                hh,
                Some(4 * h),
            ));
            out.push((
                format!("{lstm}.bias_ih_l0"),
                vec![4 * h],
                self.b_ih[l],
                None,
            ));
            out.push((
                format!("{lstm}.bias_hh_l0"),
                vec![4 * h],
                self.b_hh[l],
                None,
            ));
        }
        for (l, net) in ["policy_net", "value_net"].iter().enumerate() {
            let p = format!("mlp_extractor.{net}");
            out.push((format!("{p}.0.weight"), vec![d, h], self.w1[l], None));
            out.push((format!("{p}.0.bias"), vec![d], self.b1[l], None));
            out.push((format!("{p}.2.weight"), vec![d, d], self.w2[l], None));
            out.push((format!("{p}.2.bias"), vec![d], self.b2[l], None));
        }
        out.push(("action_net.weight".into(), vec![a, d], self.w_act, None));
        out.push(("action_net.bias".into(), vec![a], self.b_act, None));
        out.push(("value_net.weight".into(), vec![1, d], self.w_v, None));
        out.push(("value_net.bias".into(), vec![1], self.b_v, None));
        out.push(("log_std".into(), vec![a], self.log_std, None));
        out
    }

    /// The flat parameters of an sb3-contrib `MlpLstmPolicy` state dict (PyTorch layout).
    ///
    /// # Errors
    /// A tensor is missing, has another shape or non-finite values, or the dict holds others.
    pub fn flat_from_state_dict(&self, sd: &StateDict) -> Result<Vec<f32>, StateDictError> {
        let mut sd = sd.clone();
        let mut flat = vec![0.0; self.n_params];
        for (name, shape, at, stride) in self.tensors() {
            let t = take(&mut sd, &name, &shape, ARCH)?;
            place(&mut flat, &t.values, &shape, at, stride);
        }
        super::sb3_layers::expect_consumed(sd, ARCH)?;
        Ok(flat)
    }

    /// The SB3 state dict of flat parameters.
    pub fn state_dict_from_flat(&self, flat: &[f32]) -> StateDict {
        assert_eq!(flat.len(), self.n_params, "not the flat LSTM policy");
        self.tensors()
            .into_iter()
            .map(|(name, shape, at, stride)| {
                let values = fetch(flat, &shape, at, stride);
                (name, NamedTensor { shape, values })
            })
            .collect()
    }

    /// sb3-contrib's initial parameters [PPO-1]: the heads orthogonal (gains √2 hidden, 0.01
    /// actor head, 1 value head, zero biases), log σ = `log_std_init`.
    ///
    /// REFERENCE: the LSTMs are built *after* `ActorCriticPolicy._build` applied `ortho_init`,
    /// so they keep PyTorch's default `nn.LSTM` init: every weight and bias uniform in
    /// (−1/√H, 1/√H) (SPEC §11.5).
    pub fn initial_params(&self, log_std_init: f32, rng: &mut impl rand::Rng) -> Vec<f32> {
        let LstmDims {
            hidden: h,
            head: d,
            action: a,
            ..
        } = self.dims;
        let mut p = vec![0.0f32; self.n_params];
        let bound = 1.0 / (h as f32).sqrt();
        for x in &mut p[self.w_ih..self.w1[0]] {
            *x = rng.random_range(-bound..bound);
        }
        let s2 = std::f64::consts::SQRT_2;
        for l in 0..2 {
            p[self.w1[l]..self.w1[l] + d * h].copy_from_slice(&orthogonal(d, h, s2, rng));
            p[self.w2[l]..self.w2[l] + d * d].copy_from_slice(&orthogonal(d, d, s2, rng));
        }
        p[self.w_act..self.b_act].copy_from_slice(&orthogonal(a, d, 0.01, rng));
        p[self.w_v..self.b_v].copy_from_slice(&orthogonal(1, d, 1.0, rng));
        p[self.log_std..].fill(log_std_init);
        p
    }
}

/// The paper's layout.
pub const PAPER: Layout = Layout::new(LstmDims::PAPER);

impl Layout {
    /// The paper's network reading `input` observation values.
    pub const fn for_input(input: usize) -> Self {
        Self::new(LstmDims::with_input(input))
    }

    /// The observation width of an sb3-contrib state dict: `lstm_actor.weight_ih_l0` is
    /// `[4H, IN]` (`None` without that tensor, or another shape).
    pub fn input_of(sd: &StateDict) -> Option<usize> {
        match sd.get("lstm_actor.weight_ih_l0")?.shape[..] {
            [rows, input] if rows == 4 * LstmDims::PAPER.hidden => Some(input),
            _ => None,
        }
    }
}

/// Writes a PyTorch tensor (row-major `values` of `shape`) to its place in the flat vector.
pub fn place(flat: &mut [f32], values: &[f32], shape: &[usize], at: usize, stride: Option<usize>) {
    match stride {
        None => flat[at..at + values.len()].copy_from_slice(values),
        Some(ld) => {
            let k = shape[1];
            for (r, row) in values.chunks_exact(k).enumerate() {
                for (c, v) in row.iter().enumerate() {
                    flat[at + c * ld + r] = *v;
                }
            }
        }
    }
}

/// Reads a PyTorch tensor of `shape` (row-major) from its place in the flat vector.
pub fn fetch(flat: &[f32], shape: &[usize], at: usize, stride: Option<usize>) -> Vec<f32> {
    let n: usize = shape.iter().product();
    match stride {
        None => flat[at..at + n].to_vec(),
        Some(ld) => {
            let k = shape[1];
            (0..n).map(|e| flat[at + (e % k) * ld + e / k]).collect()
        }
    }
}

/// A batch of packed sequences: the inputs of [`forward`].
#[derive(Clone, Copy, Debug)]
pub struct SeqBatch<'a> {
    /// Live sequences per step, non-increasing (`batch_sizes` of a PackedSequence).
    pub batch_sizes: &'a [usize],
    /// Inputs `[N, IN]`, packed (step-major, longest sequence first).
    pub x: &'a [f32],
    /// `episode_starts` per packed row `[N]`: the state is zeroed before that step.
    pub starts: &'a [bool],
    /// Hidden state before each sequence's first step `[S, 2H]` (actor | critic).
    pub h0: &'a [f32],
    /// Cell state before each sequence's first step `[S, 2H]` (actor | critic).
    pub c0: &'a [f32],
}

impl SeqBatch<'_> {
    fn rows(&self) -> usize {
        self.batch_sizes.iter().sum()
    }
}

/// Activations and gradients of one packed batch, allocated once and grown as needed.
#[derive(Clone, Debug, Default)]
pub struct LstmWorkspace {
    /// Gate pre-activations, then activations, then their gradients `[N, 8H]`.
    g: Vec<f32>,
    /// Masked previous hidden / cell state of each row `[N, 2H]`.
    hp: Vec<f32>,
    cp: Vec<f32>,
    /// Cell state, its tanh, and the hidden state of each row `[N, 2H]`.
    pub c: Vec<f32>,
    tc: Vec<f32>,
    /// Hidden state after each row's step `[N, 2H]` (actor | critic).
    pub h: Vec<f32>,
    /// Head activations `[N, 2D]` (pi | vf), layers 1 and 2.
    z1: Vec<f32>,
    z2: Vec<f32>,
    /// μ `[N, A]` and V `[N]` of the last forward pass.
    pub mu: Vec<f32>,
    /// V `[N]`.
    pub v: Vec<f32>,
    dz1: Vec<f32>,
    dz2: Vec<f32>,
    dmu: Vec<f32>,
    dv: Vec<f32>,
    dh: Vec<f32>,
    dhn: Vec<f32>,
    dcn: Vec<f32>,
    /// W_hh of both LSTMs, row-major `[4H, H]` each (the backward's right operand).
    whh: Vec<f32>,
}

fn grow(v: &mut Vec<f32>, n: usize) {
    if v.len() < n {
        v.resize(n, 0.0);
    }
}

/// The offsets of each step's block of rows.
fn step_offsets(batch_sizes: &[usize]) -> impl Iterator<Item = (usize, usize)> + '_ {
    batch_sizes.iter().scan(0usize, |o, &n| {
        let at = *o;
        *o += n;
        Some((at, n))
    })
}

multiversion! {
    /// One LSTM step for `rows` rows of both LSTMs (PyTorch's cell, gate order i, f, g, o):
    /// ```text
    /// i = σ(z_i), f = σ(z_f), g = tanh(z_g), o = σ(z_o)
    /// c = f ⊙ c_prev + i ⊙ g,   h = o ⊙ tanh(c)
    /// ```
    /// `g` holds the pre-activations `[rows, 8H]` and is overwritten with the activations;
    /// `cp` `[rows, 2H]` is the (masked) previous cell state; `c`, `tc`, `h` `[rows, 2H]` out.
    pub fn lstm_cell(g: &mut [f32], cp: &[f32], c: &mut [f32], tc: &mut [f32], h: &mut [f32], hid: usize) {
        for ((((gr, cpr), cr), tcr), hr) in g
            .chunks_exact_mut(4 * hid)
            .zip(cp.chunks_exact(hid))
            .zip(c.chunks_exact_mut(hid))
            .zip(tc.chunks_exact_mut(hid))
            .zip(h.chunks_exact_mut(hid))
        {
            let (gi, rest) = gr.split_at_mut(hid);
            let (gf, rest) = rest.split_at_mut(hid);
            let (gg, go) = rest.split_at_mut(hid);
            // NOTE: one simple pass per operation: these loops vectorise (one fused indexed
            // loop over the eight slices did not, 7× slower).
            gi.iter_mut().for_each(|x| *x = sigmoid(*x));
            gf.iter_mut().for_each(|x| *x = sigmoid(*x));
            gg.iter_mut().for_each(|x| *x = tanh(*x));
            go.iter_mut().for_each(|x| *x = sigmoid(*x));
            for (((cv, &cpv), &i), (&f, &gv)) in cr
                .iter_mut()
                .zip(cpr)
                .zip(gi.iter())
                .zip(gf.iter().zip(gg.iter()))
            {
                *cv = f * cpv + i * gv;
            }
            for ((tv, hv), (&cv, &o)) in tcr.iter_mut().zip(hr.iter_mut()).zip(cr.iter().zip(go.iter())) {
                let t = tanh(cv);
                *tv = t;
                *hv = o * t;
            }
        }
    }
}

multiversion! {
    /// Back through [`lstm_cell`] for `rows` rows: from ∂h (`dh`) and the cell gradient flowing
    /// back from the next step (`dc`, in), the gate pre-activation gradients (over the
    /// activations in `g`) and ∂c_prev = ∂c ⊙ f (into `dc`, out):
    /// ```text
    /// ∂c = ∂c_next + ∂h ⊙ o ⊙ (1 − tanh²c)
    /// ∂z_o = ∂h ⊙ tanh c ⊙ o(1 − o),  ∂z_i = ∂c ⊙ g ⊙ i(1 − i)
    /// ∂z_g = ∂c ⊙ i ⊙ (1 − g²),       ∂z_f = ∂c ⊙ c_prev ⊙ f(1 − f)
    /// ```
    pub fn lstm_cell_backward(g: &mut [f32], cp: &[f32], tc: &[f32], dh: &[f32], dc: &mut [f32], hid: usize) {
        for ((((gr, cpr), tcr), dhr), dcr) in g
            .chunks_exact_mut(4 * hid)
            .zip(cp.chunks_exact(hid))
            .zip(tc.chunks_exact(hid))
            .zip(dh.chunks_exact(hid))
            .zip(dc.chunks_exact_mut(hid))
        {
            let (gi, rest) = gr.split_at_mut(hid);
            let (gf, rest) = rest.split_at_mut(hid);
            let (gg, go) = rest.split_at_mut(hid);
            // ∂c = ∂c_next + ∂h ⊙ o ⊙ (1 − tanh²c), then the gates in place, then ∂c_prev
            for ((d, &dhv), (&o, &t)) in dcr.iter_mut().zip(dhr).zip(go.iter().zip(tcr)) {
                *d += dhv * o * (1.0 - t * t);
            }
            for ((o, &dhv), &t) in go.iter_mut().zip(dhr).zip(tcr) {
                *o = dhv * t * *o * (1.0 - *o);
            }
            for ((i, g), &d) in gi.iter_mut().zip(gg.iter_mut()).zip(dcr.iter()) {
                let (iv, gv) = (*i, *g);
                *i = d * gv * iv * (1.0 - iv);
                *g = d * iv * (1.0 - gv * gv);
            }
            for ((f, &cpv), d) in gf.iter_mut().zip(cpr).zip(dcr.iter_mut()) {
                let fv = *f;
                *f = *d * cpv * fv * (1.0 - fv);
                *d *= fv;
            }
        }
    }
}

/// The logistic function through the vectorised tanh: `σ(x) = ½ + ½·tanh(x/2)`.
#[inline(always)]
fn sigmoid(x: f32) -> f32 {
    0.5 + 0.5 * tanh(0.5 * x)
}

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
pub fn forward(lay: &Layout, p: &[f32], b: &SeqBatch<'_>, ws: &mut LstmWorkspace) {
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

/// The PPO targets of a packed batch, row for row; `weight` is 1 / (real samples in the
/// minibatch): the masked means of `RecurrentPPO.train`.
pub type SeqTargets<'a> = Targets<'a>;

/// The PPO loss of a packed batch [PPO-4…PPO-9] (`RecurrentPPO.train`: every mean over the
/// mask, i.e. over the real samples only) and its gradient with respect to every parameter
/// (into `grad`, `[n_params]`).
pub fn loss_grad(
    lay: &Layout,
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
fn backward(lay: &Layout, p: &[f32], b: &SeqBatch<'_>, ws: &mut LstmWorkspace, grad: &mut [f32]) {
    let LstmDims {
        input: inp,
        hidden: hd,
        head: d,
        action: a,
    } = lay.dims;
    let (h2, h8, d2) = (2 * hd, 8 * hd, 2 * d);
    let n = b.rows();
    let s = b.batch_sizes.first().copied().unwrap_or(0);
    for (v, w) in [(&mut ws.dz1, d2), (&mut ws.dz2, d2), (&mut ws.dh, h2)] {
        grow(v, n * w);
    }
    grow(&mut ws.dhn, s * h2);
    grow(&mut ws.dcn, s * h2);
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
    pub fn zeros(lay: &Layout, envs: usize) -> Self {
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
    lay: &Layout,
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
    lay: &Layout,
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
    lay: &Layout,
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    const TINY: Layout = Layout::new(LstmDims {
        input: 3,
        hidden: 2,
        head: 3,
        action: 2,
    });

    fn sig(x: f64) -> f64 {
        1.0 / (1.0 + (-x).exp())
    }

    /// The PyTorch cell in f64, one LSTM, one row.
    fn cell_by_hand(
        w_ih: &[f32],
        w_hh: &[f32],
        bias: &[f32],
        x: &[f32],
        h: &[f64],
        c: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let hd = h.len();
        let z: Vec<f64> = (0..4 * hd)
            .map(|r| {
                let xi: f64 = (0..x.len())
                    .map(|k| w_ih[r * x.len() + k] as f64 * x[k] as f64)
                    .sum();
                let hh: f64 = (0..hd).map(|k| w_hh[r * hd + k] as f64 * h[k]).sum();
                xi + hh + bias[r] as f64
            })
            .collect();
        let mut hn = vec![0.0; hd];
        let mut cn = vec![0.0; hd];
        for j in 0..hd {
            let (i, f, g, o) = (
                sig(z[j]),
                sig(z[hd + j]),
                z[2 * hd + j].tanh(),
                sig(z[3 * hd + j]),
            );
            cn[j] = f * c[j] + i * g;
            hn[j] = o * cn[j].tanh();
        }
        (hn, cn)
    }

    #[test]
    fn lstm_cell_matches_hand_computation_and_resets_at_an_episode_start() {
        // fixed weights: one sequence of 3 steps, episode start at step 2 (a reset inside it)
        let lay = TINY;
        let p: Vec<f32> = (0..lay.n_params)
            .map(|k| ((k * 37 % 23) as f32 - 11.0) / 13.0)
            .collect();
        let (i, hd) = (3, 2);
        let xs = [0.5f32, -1.0, 2.0, 1.5, 0.0, -0.5, -2.0, 1.0, 0.25];
        let starts = [false, false, true];
        let h0 = [0.3f32, -0.2, 0.1, 0.4];
        let c0 = [-0.5f32, 0.6, 0.2, -0.1];
        let mut ws = LstmWorkspace::default();
        let sizes = [1, 1, 1];
        forward(
            &lay,
            &p,
            &SeqBatch {
                batch_sizes: &sizes,
                x: &xs,
                starts: &starts,
                h0: &h0,
                c0: &c0,
            },
            &mut ws,
        );
        let sd = lay.state_dict_from_flat(&p);
        for (l, name) in ["lstm_actor", "lstm_critic"].iter().enumerate() {
            let w_ih = &sd[&format!("{name}.weight_ih_l0")].values;
            let w_hh = &sd[&format!("{name}.weight_hh_l0")].values;
            let bias: Vec<f32> = (0..4 * hd)
                .map(|r| p[lay.b_ih[l] + r] + p[lay.b_hh[l] + r])
                .collect();
            let mut h: Vec<f64> = h0[l * hd..(l + 1) * hd].iter().map(|v| *v as f64).collect();
            let mut c: Vec<f64> = c0[l * hd..(l + 1) * hd].iter().map(|v| *v as f64).collect();
            for t in 0..3 {
                if starts[t] {
                    h.fill(0.0);
                    c.fill(0.0);
                }
                (h, c) = cell_by_hand(w_ih, w_hh, &bias, &xs[t * i..(t + 1) * i], &h, &c);
                for j in 0..hd {
                    let got_h = ws.h[t * 2 * hd + l * hd + j] as f64;
                    let got_c = ws.c[t * 2 * hd + l * hd + j] as f64;
                    assert!(
                        (got_h - h[j]).abs() < 1e-6,
                        "lstm {l} t {t} h{j}: {got_h} vs {}",
                        h[j]
                    );
                    assert!(
                        (got_c - c[j]).abs() < 1e-6,
                        "lstm {l} t {t} c{j}: {got_c} vs {}",
                        c[j]
                    );
                }
            }
        }
        // the reset is real: without it step 2 differs
        let mut ws2 = LstmWorkspace::default();
        forward(
            &lay,
            &p,
            &SeqBatch {
                batch_sizes: &sizes,
                x: &xs,
                starts: &[false; 3],
                h0: &h0,
                c0: &c0,
            },
            &mut ws2,
        );
        assert_ne!(ws.h[8..12], ws2.h[8..12]);
        assert_eq!(ws.h[..8], ws2.h[..8]);
    }

    #[test]
    fn packed_sequences_equal_one_step_at_a_time() {
        // three sequences of lengths 3, 2, 1 (packed) against stepping each on its own
        let lay = TINY;
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
        let p = lay.initial_params(0.0, &mut rng);
        let lens = [3usize, 2, 1];
        let sizes = [3usize, 2, 1];
        let x: Vec<f32> = (0..6 * 3).map(|k| (k as f32 * 0.37).sin()).collect();
        let starts = [true, false, false, false, false, false];
        let h0: Vec<f32> = (0..12).map(|k| (k as f32 * 0.5).cos() * 0.3).collect();
        let c0: Vec<f32> = (0..12).map(|k| (k as f32 * 0.9).sin() * 0.3).collect();
        let mut ws = LstmWorkspace::default();
        let b = SeqBatch {
            batch_sizes: &sizes,
            x: &x,
            starts: &starts,
            h0: &h0,
            c0: &c0,
        };
        forward(&lay, &p, &b, &mut ws);
        let packed_mu = ws.mu[..6 * 2].to_vec();
        let offs = [0usize, 3, 5];
        for (s, &len) in lens.iter().enumerate() {
            let mut state = LstmState {
                h: h0[s * 4..(s + 1) * 4].to_vec(),
                c: c0[s * 4..(s + 1) * 4].to_vec(),
            };
            let mut w1 = LstmWorkspace::default();
            for (t, off) in offs.iter().enumerate().take(len) {
                let row = off + s;
                step(
                    &lay,
                    &p,
                    &x[row * 3..(row + 1) * 3],
                    &starts[row..row + 1],
                    &mut state,
                    &mut w1,
                );
                assert_eq!(
                    w1.mu[..2],
                    packed_mu[row * 2..(row + 1) * 2],
                    "seq {s} t {t}"
                );
            }
        }
    }

    #[test]
    fn the_actor_step_gives_the_full_steps_mu_bit_for_bit() {
        // the paper's sizes (gemm's blocking depends on them), weights away from the init,
        // 60 steps with an episode start at step 25
        let lay = PAPER;
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
        let mut p = lay.initial_params(-0.5, &mut rng);
        for v in &mut p {
            *v += rng.random_range(-0.05..0.05);
        }
        let inp = lay.dims.input;
        let hd = lay.dims.hidden;
        let (mut full, mut wf) = (LstmState::zeros(&lay, 1), LstmWorkspace::default());
        let (mut h, mut c, mut wa) = (vec![0.0; hd], vec![0.0; hd], LstmWorkspace::default());
        let mut seen = std::collections::HashSet::new();
        for t in 0..60 {
            let x: Vec<f32> = (0..inp).map(|_| rng.random_range(-3.0f32..3.0)).collect();
            let start = t == 25;
            if start {
                h.fill(0.0);
                c.fill(0.0);
            }
            step(&lay, &p, &x, &[start], &mut full, &mut wf);
            actor_step(&lay, &p, &x, &mut h, &mut c, &mut wa);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&wa.mu[..5]), bits(&wf.mu[..5]), "μ at step {t}");
            assert_eq!(bits(&h), bits(&full.h[..hd]), "h at step {t}");
            assert_eq!(bits(&c), bits(&full.c[..hd]), "c at step {t}");
            seen.insert(bits(&wa.mu[..5]));
        }
        assert_eq!(seen.len(), 60, "μ changes from step to step");
    }

    #[test]
    fn backpropagation_through_time_matches_finite_differences() {
        let lay = TINY;
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
        let mut p = lay.initial_params(-0.3, &mut rng);
        // larger heads so their gradients are not tiny
        for x in &mut p[lay.w1[0]..lay.log_std] {
            *x += rng.random_range(-0.5..0.5);
        }
        let sizes = [3usize, 2, 2, 1];
        let n: usize = sizes.iter().sum();
        let x: Vec<f32> = (0..n * 3).map(|_| rng.random_range(-1.5..1.5)).collect();
        let mut starts = vec![false; n];
        starts[0] = true;
        starts[6] = true; // a reset inside sequence 0 at step 2
        let h0: Vec<f32> = (0..12).map(|_| rng.random_range(-0.5..0.5)).collect();
        let c0: Vec<f32> = (0..12).map(|_| rng.random_range(-0.5..0.5)).collect();
        let b = SeqBatch {
            batch_sizes: &sizes,
            x: &x,
            starts: &starts,
            h0: &h0,
            c0: &c0,
        };
        let actions: Vec<f32> = (0..n * 2).map(|_| rng.random_range(-1.0..1.0)).collect();
        let adv: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let ret: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        // old log-probs equal to the current ones: ratio 1, inside the clip range, smooth
        let mut ws = LstmWorkspace::default();
        forward(&lay, &p, &b, &mut ws);
        let ls = &p[lay.log_std..];
        let old: Vec<f32> = (0..n)
            .map(|i| {
                super::super::gaussian::log_prob(
                    &actions[i * 2..i * 2 + 2],
                    &ws.mu[i * 2..i * 2 + 2],
                    ls,
                ) as f32
            })
            .collect();
        let t = SeqTargets {
            actions: &actions,
            old_log_probs: &old,
            advantages: &adv,
            returns: &ret,
            weight: 1.0 / n as f32,
            entropy: true,
        };
        let c = LossCoefs {
            clip_range: 10.0,
            vf_coef: 0.5,
            ent_coef: 0.01,
        };
        let mut grad = vec![0.0; lay.n_params];
        loss_grad(&lay, &p, &b, &t, c, &mut ws, &mut grad);
        // the loss in f64 from the forward pass, as a function of the parameters
        let loss = |q: &[f32]| -> f64 {
            let mut w = LstmWorkspace::default();
            forward(&lay, q, &b, &mut w);
            let ls = &q[lay.log_std..];
            let mut l = 0.0;
            for i in 0..n {
                let lp = super::super::gaussian::log_prob(
                    &actions[i * 2..i * 2 + 2],
                    &w.mu[i * 2..i * 2 + 2],
                    ls,
                );
                let r = (lp - old[i] as f64).exp();
                l -= adv[i] as f64 * r / n as f64;
                l += 0.5 * (w.v[i] as f64 - ret[i] as f64).powi(2) / n as f64;
            }
            l - 0.01 * super::super::gaussian::entropy(ls)
        };
        let mut worst = 0.0f64;
        let mut checked = 0;
        for k in 0..lay.n_params {
            let eps = 1e-2f32;
            let mut q = p.clone();
            q[k] = p[k] + eps;
            let up = loss(&q);
            q[k] = p[k] - eps;
            let down = loss(&q);
            let fd = (up - down) / (2.0 * eps as f64);
            let err = (fd - grad[k] as f64).abs() / (fd.abs() + grad[k].abs() as f64 + 1e-3);
            worst = worst.max(err);
            checked += usize::from(fd.abs() > 1e-4);
        }
        assert!(
            checked > lay.n_params / 2,
            "only {checked} non-zero gradients"
        );
        assert!(worst < 0.03, "worst relative error {worst}");
        // the recurrent weights get gradient through time, and the reset cut it
        assert!(
            grad[lay.w_hh[0]..lay.w_hh[0] + 16]
                .iter()
                .any(|g| g.abs() > 1e-5)
        );
    }

    #[test]
    fn state_dict_round_trips_with_sb3_contrib_names() {
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(5);
        let p = PAPER.initial_params(0.0, &mut rng);
        let sd = PAPER.state_dict_from_flat(&p);
        assert_eq!(sd["lstm_actor.weight_ih_l0"].shape, vec![1024, 115]);
        assert_eq!(sd["lstm_critic.weight_hh_l0"].shape, vec![1024, 256]);
        assert_eq!(sd["mlp_extractor.policy_net.0.weight"].shape, vec![64, 256]);
        assert!(
            sd["lstm_critic.bias_hh_l0"]
                .values
                .iter()
                .all(|v| v.abs() < 1.0 / 16.0)
        );
        assert_eq!(sd.len(), 21);
        assert_eq!(PAPER.flat_from_state_dict(&sd).unwrap(), p);
        let mut extra = sd.clone();
        extra.insert("critic.weight".into(), sd["log_std"].clone());
        assert!(PAPER.flat_from_state_dict(&extra).is_err());
    }
}
