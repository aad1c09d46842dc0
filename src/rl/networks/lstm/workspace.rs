//! A batch of packed sequences (the forward pass's inputs) and the workspace of activations
//! and gradients it runs in, allocated once and grown as needed.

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
    pub(super) fn rows(&self) -> usize {
        self.batch_sizes.iter().sum()
    }
}

/// Activations and gradients of one packed batch, allocated once and grown as needed.
#[derive(Clone, Debug, Default)]
pub struct LstmWorkspace {
    /// Gate pre-activations, then activations, then their gradients `[N, 8H]`.
    pub(super) g: Vec<f32>,
    /// Masked previous hidden / cell state of each row `[N, 2H]`.
    pub(super) hp: Vec<f32>,
    pub(super) cp: Vec<f32>,
    /// Cell state, its tanh, and the hidden state of each row `[N, 2H]`.
    pub c: Vec<f32>,
    pub(super) tc: Vec<f32>,
    /// Hidden state after each row's step `[N, 2H]` (actor | critic).
    pub h: Vec<f32>,
    /// Head activations `[N, 2D]` (pi | vf), layers 1 and 2.
    pub(super) z1: Vec<f32>,
    pub(super) z2: Vec<f32>,
    /// μ `[N, A]` and V `[N]` of the last forward pass.
    pub mu: Vec<f32>,
    /// V `[N]`.
    pub v: Vec<f32>,
    pub(super) dz1: Vec<f32>,
    pub(super) dz2: Vec<f32>,
    pub(super) dmu: Vec<f32>,
    pub(super) dv: Vec<f32>,
    pub(super) dh: Vec<f32>,
    pub(super) dhn: Vec<f32>,
    pub(super) dcn: Vec<f32>,
    /// W_hh of both LSTMs, row-major `[4H, H]` each (the backward's right operand).
    pub(super) whh: Vec<f32>,
}

pub(super) fn grow(v: &mut Vec<f32>, n: usize) {
    if v.len() < n {
        v.resize(n, 0.0);
    }
}

/// The offsets of each step's block of rows.
pub(super) fn step_offsets(batch_sizes: &[usize]) -> impl Iterator<Item = (usize, usize)> + '_ {
    batch_sizes.iter().scan(0usize, |o, &n| {
        let at = *o;
        *o += n;
        Some((at, n))
    })
}
