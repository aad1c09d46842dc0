//! SB3's policy and value heads as the fused learners ([`crate::rl::networks::sarl::fused`],
//! [`crate::rl::networks::ds_rnn::fused`]) compute them: `D` tanh layers of one width
//! (`mlp_extractor.{policy,value}_net`), then a linear output layer (`action_net`,
//! `value_net`). One forward and one backward serve every head; [`crate::rl::networks::fused_layers::fusion_heads`] wires
//! the two heads to the features and the loss.

use crate::rl::networks::fused_layers::linear::{Lin, bias};
use crate::rl::ops::kernels::{bias_tanh, tanh_backward};

/// Where one head's layers are in the flat vector.
#[derive(Clone, Copy, Debug)]
pub struct TanhHead<const D: usize> {
    /// The tanh layers, input first; all have the width of the first.
    pub hidden: [Lin; D],
    /// The linear output layer.
    pub out: Lin,
}

/// One head's activations and their gradients, `[B, width]` per tanh layer.
#[derive(Clone, Debug)]
pub struct TanhHeadBuffers<const D: usize> {
    h: [Vec<f32>; D],
    dh: [Vec<f32>; D],
}

impl<const D: usize> Default for TanhHeadBuffers<D> {
    fn default() -> Self {
        Self {
            h: std::array::from_fn(|_| Vec::new()),
            dh: std::array::from_fn(|_| Vec::new()),
        }
    }
}

impl<const D: usize> TanhHeadBuffers<D> {
    /// Sizes the buffers for `n` samples of a head `width` wide.
    pub fn reserve(&mut self, n: usize, width: usize) {
        self.h
            .iter_mut()
            .chain(&mut self.dh)
            .for_each(|buf| buf.resize(n * width, 0.0));
    }
}

impl<const D: usize> TanhHead<D> {
    /// The width of the tanh layers.
    fn width(&self) -> usize {
        self.hidden[0].o
    }

    /// `y[n, out.o] = out(tanh(… tanh(hidden[0](x))))`, `x` of row stride `ldx`; keeps the
    /// activations in `b` for [`Self::backward`].
    pub fn forward(
        &self,
        p: &[f32],
        x: &[f32],
        n: usize,
        ldx: usize,
        b: &mut TanhHeadBuffers<D>,
        y: &mut [f32],
    ) {
        let w = self.width();
        for j in 0..D {
            let (done, rest) = b.h.split_at_mut(j);
            let (input, ld) = match done.last() {
                Some(prev) => (prev.as_slice(), w),
                None => (x, ldx),
            };
            let l = self.hidden[j];
            l.product(p, input, n, ld, &mut rest[0], w);
            bias_tanh(&mut rest[0][..n * w], w, bias(p, l));
        }
        self.out.affine(p, &b.h[D - 1], n, w, y, self.out.o);
    }

    /// Back through the head from `dy` `[n, out.o]`: the weight gradients into `grad`, ∂x
    /// into `dx` (row stride `ldx`; `+=` with `accumulate`, for the second head reading the
    /// same features). `x` and `b` are those of the last [`Self::forward`].
    #[expect(
        clippy::too_many_arguments,
        reason = "the head's input, its gradient and their shared shape"
    )]
    pub fn backward(
        &self,
        p: &[f32],
        x: &[f32],
        n: usize,
        ldx: usize,
        b: &mut TanhHeadBuffers<D>,
        dy: &[f32],
        dx: &mut [f32],
        accumulate: bool,
        grad: &mut [f32],
    ) {
        let w = self.width();
        let o = self.out.o;
        self.out.backward_weights(&b.h[D - 1], n, w, dy, o, grad);
        self.out
            .backward_input(p, dy, n, o, &mut b.dh[D - 1], w, false);
        for j in (0..D).rev() {
            tanh_backward(&mut b.dh[j][..n * w], &b.h[j][..n * w], w, w);
            let l = self.hidden[j];
            let (input, ld) = if j == 0 {
                (x, ldx)
            } else {
                (&b.h[j - 1][..], w)
            };
            l.backward_weights(input, n, ld, &b.dh[j], w, grad);
            if j == 0 {
                l.backward_input(p, &b.dh[0], n, w, dx, ldx, accumulate);
            } else {
                let (lower, upper) = b.dh.split_at_mut(j);
                l.backward_input(p, &upper[0], n, w, &mut lower[j - 1], w, false);
            }
        }
    }
}
