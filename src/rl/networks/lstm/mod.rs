//! The LSTM actor-critic of docs/reference-mode.md §11.5 (sb3-contrib `RecurrentActorCriticPolicy`, `MlpLstmPolicy`
//! defaults: `shared_lstm = False`, `enable_critic_lstm = True`) over one flat parameter vector,
//! with its forward pass over a batch of sequences and backpropagation through time written out
//! by hand on top of [`crate::rl::ops::kernels`].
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
//!
//! The files, in the order a training step reads them: `layout` (sizes and the flat vector),
//! `workspace` (packed inputs, activations), `cell` (one LSTM step and its backward),
//! `forward`, `loss`, `backward` (through time), `step` (one env step with the state carried),
//! and `module`, the burn module a checkpoint folder stores.

pub mod backward;
pub mod cell;
pub mod forward;
pub mod loss;
pub mod module;
pub mod offsets;
pub mod step;
#[cfg(test)]
mod tests;
pub mod workspace;

pub use forward::forward;
pub use loss::{SeqTargets, loss_grad};
pub use module::{LstmActor, LstmNet};
pub use offsets::{ARCH, LstmDims, LstmOffsets, PAPER};
pub use step::{LstmState, actor_step, step, step_rows};
pub use workspace::{LstmWorkspace, SeqBatch};
