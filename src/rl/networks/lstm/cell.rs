//! One LSTM cell step over the rows of both LSTMs (PyTorch's cell, gate order i, f, g, o) and
//! its backward, the kernels the forward and backward passes run once per time step.

use crate::rl::ops::kernels::{multiversion, tanh};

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
