//! PPO's loss, the vocabulary every learner shares: its coefficients and per-shard sums
//! (`coefs`), the targets and the loss's gradient at the network's outputs (`head_grad`), a
//! minibatch shard and the [`ShardGrad`] interface (`shard`), the adapter that makes a
//! hand-written pass a `ShardGrad` (`fused_grad`), and the loss as burn tensors for autodiff
//! (`autodiff`).

pub mod autodiff;
pub mod coefs;
pub mod fused_grad;
pub mod head_grad;
pub mod shard;

pub use coefs::{LossCoefs, ShardStats};
pub use head_grad::{Targets, head_loss_grad};
pub use shard::{Shard, ShardGrad};
