//! The numerical building blocks of learning, free of any network or loss: CPU kernels (gemm
//! products, the vectorised tanh), the diagonal Gaussian, SB3's orthogonal initialisation and
//! Adam over one flat parameter vector.

pub mod adam;
pub mod gaussian;
pub mod init;
pub mod kernels;

pub use adam::Adam;
