//! The LSTM's sizes and where each tensor lives in its flat parameter vector (W_ih and W_hh
//! stored transposed), with the PyTorch-layout readers and writers of its tensors.

use crate::rl::networks::architecture::Architecture;
use crate::rl::networks::state_dict::{NamedTensor, StateDict, StateDictError, take};
use crate::rl::ops::init::orthogonal;
use rand::RngExt;

/// Name of this architecture in checkpoint metadata.
pub const ARCH: &str = Architecture::Lstm.name();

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
    /// docs/reference-mode.md §11.5.
    pub const PAPER: Self = Self {
        input: crate::obs::OBS_DIM,
        hidden: 256,
        head: 64,
        action: crate::obs::ACTION_DIM,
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
pub struct LstmOffsets {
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

impl LstmOffsets {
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
        crate::rl::networks::sb3_layers::expect_consumed(sd, ARCH)?;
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
    /// (−1/√H, 1/√H) (docs/reference-mode.md §11.5).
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
pub const PAPER: LstmOffsets = LstmOffsets::new(LstmDims::PAPER);

impl LstmOffsets {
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
