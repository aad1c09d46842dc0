//! What the fused SARL and DS-RNN ([`crate::rl::networks::sarl::fused`], [`crate::rl::networks::ds_rnn::fused`]) compute
//! alike once their extractor has concatenated its parts into `fin`: the fusion
//! `feat = relu(fusion.2(relu(fusion.0(fin))))`, SB3's policy and value heads on `feat`
//! ([`TanhHead`]) and the PPO loss at their outputs ([`head_loss_grad`]). Each learner builds
//! `fin` and takes `∂fin` back through its own layers; only the widths differ.

use crate::obs::ACTION_DIM as A;
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::head_grad::head_loss_grad;
use crate::rl::loss::shard::Shard;
use crate::rl::networks::fused_layers::linear::{Lin, bias, bias_relu, relu_backward};
use crate::rl::networks::fused_layers::tanh_head::{TanhHead, TanhHeadBuffers};
use crate::rl::networks::param_offsets::ParamOffsets;
use crate::rl::networks::sb3_layers::EXTRACTOR;

/// Where the fusion's and the heads' layers are in the flat vector.
#[derive(Clone, Debug)]
pub struct FusionHeads<const D: usize> {
    fusion1: Lin,
    fusion2: Lin,
    pi: TanhHead<D>,
    vf: TanhHead<D>,
    log_std: std::ops::Range<usize>,
}

/// The fusion's and the heads' activations and gradients of up to `cap` samples.
#[derive(Clone, Debug, Default)]
pub struct FusionHeadsBuffers<const D: usize> {
    cap: usize,
    f1: Vec<f32>,
    feat: Vec<f32>,
    pi: TanhHeadBuffers<D>,
    vf: TanhHeadBuffers<D>,
    /// μ of the last forward pass, `[B, 5]`.
    pub mu: Vec<f32>,
    /// V of the last forward pass, `[B]`.
    pub v: Vec<f32>,
    dmu: Vec<f32>,
    dv: Vec<f32>,
    dfeat: Vec<f32>,
    df1: Vec<f32>,
}

impl<const D: usize> FusionHeads<D> {
    /// The layers of `layout`: `features_extractor.fusion.0` (`fin` → `hidden`) and `.2`
    /// (→ `features`), then per head `D` tanh layers `width` wide (`mlp_extractor.policy_net.0`,
    /// `.2`, …, likewise `value_net`) and its output layer (`action_net`, `value_net`).
    pub fn of(
        layout: &ParamOffsets,
        fin: usize,
        hidden: usize,
        features: usize,
        width: usize,
    ) -> Self {
        let l = |name: &str, i, o| Lin::of(layout, name, i, o);
        let trunk = |net: &str| {
            std::array::from_fn(|j| {
                let i = if j == 0 { features } else { width };
                l(&format!("mlp_extractor.{net}.{}", 2 * j), i, width)
            })
        };
        Self {
            fusion1: l(&format!("{EXTRACTOR}fusion.0"), fin, hidden),
            fusion2: l(&format!("{EXTRACTOR}fusion.2"), hidden, features),
            pi: TanhHead {
                hidden: trunk("policy_net"),
                out: l("action_net", width, A),
            },
            vf: TanhHead {
                hidden: trunk("value_net"),
                out: l("value_net", width, 1),
            },
            log_std: layout.log_std(),
        }
    }

    fn reserve(&self, b: &mut FusionHeadsBuffers<D>, n: usize) {
        if n <= b.cap {
            return;
        }
        b.cap = n;
        let (h, f) = (self.fusion1.o, self.fusion2.o);
        for (buf, len) in [
            (&mut b.f1, n * h),
            (&mut b.feat, n * f),
            (&mut b.mu, n * A),
            (&mut b.v, n),
            (&mut b.dmu, n * A),
            (&mut b.dv, n),
            (&mut b.dfeat, n * f),
            (&mut b.df1, n * h),
        ] {
            buf.resize(len, 0.0);
        }
        let width = self.pi.hidden[0].o;
        b.pi.reserve(n, width);
        b.vf.reserve(n, width);
    }

    /// μ `[n, 5]` and V `[n]` (into `b.mu`, `b.v`) of the extractor's parts `fin`
    /// `[n, fusion.0's inputs]`.
    pub fn forward(&self, p: &[f32], fin: &[f32], n: usize, b: &mut FusionHeadsBuffers<D>) {
        self.reserve(b, n);
        let (fw, h, f) = (self.fusion1.i, self.fusion1.o, self.fusion2.o);
        self.fusion1.product(p, fin, n, fw, &mut b.f1, h);
        bias_relu(&mut b.f1[..n * h], h, bias(p, self.fusion1));
        self.fusion2.product(p, &b.f1, n, h, &mut b.feat, f);
        bias_relu(&mut b.feat[..n * f], f, bias(p, self.fusion2));
        self.pi.forward(p, &b.feat, n, f, &mut b.pi, &mut b.mu);
        self.vf.forward(p, &b.feat, n, f, &mut b.vf, &mut b.v);
    }

    /// The PPO loss of shard `s` at the outputs of the last [`Self::forward`] (of `fin`): the
    /// gradients of the heads', the fusion's and `log_std` into `grad`, ∂fin into `dfin`
    /// (overwritten); see [`crate::rl::loss::head_grad`] for the loss.
    #[expect(
        clippy::too_many_arguments,
        reason = "the input, its gradient, the loss's targets and the parameter gradient"
    )]
    pub fn loss_grad(
        &self,
        p: &[f32],
        fin: &[f32],
        s: &Shard<'_>,
        c: LossCoefs,
        b: &mut FusionHeadsBuffers<D>,
        dfin: &mut [f32],
        grad: &mut [f32],
    ) -> ShardStats {
        let n = s.returns.len();
        let (fw, h, f) = (self.fusion1.i, self.fusion1.o, self.fusion2.o);
        let (st, d_log_std) = head_loss_grad(
            &b.mu[..n * A],
            &b.v[..n],
            &p[self.log_std.clone()],
            &s.targets(),
            c,
            &mut b.dmu[..n * A],
            &mut b.dv[..n],
        );
        grad[self.log_std.clone()].copy_from_slice(&d_log_std);
        // heads: the value head adds to the policy head's ∂feat
        let (feat, dfeat) = (&b.feat, &mut b.dfeat);
        self.pi
            .backward(p, feat, n, f, &mut b.pi, &b.dmu, dfeat, false, grad);
        self.vf
            .backward(p, feat, n, f, &mut b.vf, &b.dv, dfeat, true, grad);
        // fusion
        relu_backward(&mut b.dfeat[..n * f], &b.feat, f, f);
        self.fusion2
            .backward_weights(&b.f1, n, h, &b.dfeat, f, grad);
        self.fusion2
            .backward_input(p, &b.dfeat, n, f, &mut b.df1, h, false);
        relu_backward(&mut b.df1[..n * h], &b.f1, h, h);
        self.fusion1.backward_weights(fin, n, fw, &b.df1, h, grad);
        self.fusion1
            .backward_input(p, &b.df1, n, h, dfin, fw, false);
        st
    }
}
