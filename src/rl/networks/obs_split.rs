//! The 115-d observation split the attention networks read (docs/reference-mode.md §8, §11.3, §11.4): ego
//! `e [B,7]`, neighbour slots `S [B,24,4]` and crowd scalars `c [B,12]`, and per-slot layers
//! applied as one `[B·24, d]` matmul.

use crate::obs::layout::{EGO_DIM, MAX_SLOTS, SCALAR_DIM, SCALARS, SLOT_DIM, SLOTS};
use burn::nn::Linear;
use burn::tensor::Tensor;

/// The three blocks of a batch of (normalised) observations `[B, 115]`.
pub struct ObsParts {
    /// Ego block `[B, 7]`: velocity, position, goal direction, goal distance.
    pub ego: Tensor<2>,
    /// Slots `[B, 24, 4]`: relative position and velocity of the k-th nearest NPC.
    pub slots: Tensor<3>,
    /// Crowd scalars `[B, 12]`.
    pub scalars: Tensor<2>,
}

/// Splits `obs [B, 115]` into its blocks.
pub fn split_obs(obs: Tensor<2>) -> ObsParts {
    let [b, _] = obs.dims();
    ObsParts {
        ego: obs.clone().slice([0..b, 0..EGO_DIM]),
        slots: obs
            .clone()
            .slice([0..b, SLOTS..SCALARS])
            .reshape([b, MAX_SLOTS, SLOT_DIM]),
        scalars: obs.slice([0..b, SCALARS..SCALARS + SCALAR_DIM]),
    }
}

/// `x [B, d]` repeated for every slot: `[B, 24, d]`.
pub fn per_slot(x: Tensor<2>) -> Tensor<3> {
    let [b, d] = x.dims();
    x.unsqueeze_dim::<3>(1).expand([b, MAX_SLOTS, d])
}

/// Applies `lin` to every slot at once: `[B, 24, i]` → `[B, 24, o]`.
pub fn per_slot_linear(lin: &Linear, x: Tensor<3>) -> Tensor<3> {
    let [b, k, i] = x.dims();
    let y = lin.forward(x.reshape([b * k, i]));
    let o = y.dims()[1];
    y.reshape([b, k, o])
}
