//! Why a realism run could not go on: one line naming the problem and the fix.

use crate::eval::error::EvalError;
use crate::sim::crowd_params::CrowdFileError;
use crate::sim::recorded_crowds::RecordingError;

/// A refused or failed realism run.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum RealismError {
    /// A flag or a data set breaks the protocol (the message says which and the fix).
    #[error("{0}")]
    Input(String),
    /// A recording was refused.
    #[error(transparent)]
    Recording(#[from] RecordingError),
    /// A crowd parameter file was refused.
    #[error(transparent)]
    Crowd(#[from] CrowdFileError),
    /// An output could not be written.
    #[error(transparent)]
    Output(#[from] EvalError),
}
