//! The building blocks of the fused learners ([`crate::rl::networks::sarl::fused`], [`crate::rl::networks::ds_rnn::fused`]):
//! a Linear layer inside the flat parameter vector (PyTorch layout) with its forward and
//! backward products, and relu with its backward.

use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::ops::kernels::{Mat, add_bias, column_sums, matmul, multiversion};

/// A Linear layer inside the flat vector: weight `[o, i]` (PyTorch layout) and bias `[o]`.
#[derive(Clone, Copy, Debug)]
pub struct Lin {
    w: usize,
    b: Option<usize>,
    /// Inputs.
    pub i: usize,
    /// Outputs.
    pub o: usize,
}

impl Lin {
    /// The layer `<prefix>.weight` `[o, i]` (and `<prefix>.bias`) of `layout`.
    pub fn of(layout: &ParamOffsets, prefix: &str, i: usize, o: usize) -> Self {
        let w = layout
            .range(&format!("{prefix}.weight"))
            .expect("invariant: the layout holds every layer");
        assert_eq!(w.len(), o * i, "{prefix}: shape");
        Self {
            w: w.start,
            b: layout.range(&format!("{prefix}.bias")).map(|r| r.start),
            i,
            o,
        }
    }

    /// The weight as a matrix view.
    pub fn weight<'a>(&self, p: &'a [f32]) -> Mat<'a> {
        Mat::rows(&p[self.w..self.w + self.o * self.i], self.o, self.i, self.i)
    }

    /// `y[n, o] = x[n, i]·Wᵀ` (row strides `ldx`, `ldy`); the bias is the caller's (fused
    /// with the activation).
    pub fn product(&self, p: &[f32], x: &[f32], n: usize, ldx: usize, y: &mut [f32], ldy: usize) {
        matmul(
            y,
            ldy,
            Mat::rows(x, n, self.i, ldx),
            self.weight(p).t(),
            false,
        );
    }

    /// `y[n, o] = x[n, i]·Wᵀ + b`.
    pub fn affine(&self, p: &[f32], x: &[f32], n: usize, ldx: usize, y: &mut [f32], ldy: usize) {
        self.product(p, x, n, ldx, y, ldy);
        if let Some(b) = self.b {
            add_bias(y, ldy, &p[b..b + self.o]);
        }
    }

    /// `∂W = ∂yᵀ·x`, `∂b = Σ_n ∂y` into `g`.
    pub fn backward_weights(
        &self,
        x: &[f32],
        n: usize,
        ldx: usize,
        dy: &[f32],
        ldd: usize,
        g: &mut [f32],
    ) {
        matmul(
            &mut g[self.w..self.w + self.o * self.i],
            self.i,
            Mat::rows(dy, n, self.o, ldd).t(),
            Mat::rows(x, n, self.i, ldx),
            false,
        );
        if let Some(b) = self.b {
            column_sums(&mut g[b..b + self.o], dy, ldd, n);
        }
    }

    /// `∂x = ∂y·W` (or `+=` with `accumulate`).
    #[expect(
        clippy::too_many_arguments,
        reason = "a strided gemm: two views and a flag"
    )]
    pub fn backward_input(
        &self,
        p: &[f32],
        dy: &[f32],
        n: usize,
        ldd: usize,
        dx: &mut [f32],
        ldx: usize,
        accumulate: bool,
    ) {
        matmul(
            dx,
            ldx,
            Mat::rows(dy, n, self.o, ldd),
            self.weight(p),
            accumulate,
        );
    }
}

multiversion! {
    /// `z ← relu(z + bias)` on the first `bias.len()` columns of each row (stride `ld`).
    pub fn bias_relu(z: &mut [f32], ld: usize, bias: &[f32]) {
        for row in z.chunks_mut(ld) {
            for (x, b) in row.iter_mut().zip(bias) {
                *x = (*x + *b).max(0.0);
            }
        }
    }
}

multiversion! {
    /// `d ← d·[h > 0]` on the first `cols` columns of each row (stride `ld`): back through relu.
    pub fn relu_backward(d: &mut [f32], h: &[f32], ld: usize, cols: usize) {
        for (dr, hr) in d.chunks_mut(ld).zip(h.chunks(ld)) {
            let c = cols.min(dr.len());
            for (g, y) in dr[..c].iter_mut().zip(hr) {
                *g = if *y > 0.0 { *g } else { 0.0 };
            }
        }
    }
}

/// `Σ a_i b_i`.
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// The bias of `l`.
///
/// # Panics
/// `l` has no bias (a bug in the caller).
pub fn bias(p: &[f32], l: Lin) -> &[f32] {
    let b = l.b.expect("invariant: this layer has a bias");
    &p[b..b + l.o]
}
