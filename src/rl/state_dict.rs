//! Named f32 tensors in PyTorch layout (row-major, Linear weights `(out, in)`): the common
//! currency between checkpoint readers and the modules that consume them.

use std::collections::BTreeMap;

/// One tensor: shape and row-major values.
#[derive(Clone, Debug, PartialEq)]
pub struct NamedTensor {
    /// Shape, PyTorch order.
    pub shape: Vec<usize>,
    /// Row-major values.
    pub values: Vec<f32>,
}

/// A state dict: parameter name → tensor, as `torch.nn.Module.state_dict()` names them.
pub type StateDict = BTreeMap<String, NamedTensor>;

/// Why a state dict does not fit a module.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateDictError {
    /// A tensor the module needs is absent.
    #[error(
        "tensor '{name}' is missing (expected shape {expected:?}); this is not a supported {arch} checkpoint"
    )]
    Missing {
        /// Tensor name.
        name: String,
        /// Expected shape.
        expected: Vec<usize>,
        /// Architecture looked for.
        arch: &'static str,
    },
    /// A tensor has another shape than the module's.
    #[error(
        "tensor '{name}' has shape {found:?}, expected {expected:?}; only the {arch} architecture is supported"
    )]
    Shape {
        /// Tensor name.
        name: String,
        /// Its shape.
        found: Vec<usize>,
        /// The module's shape.
        expected: Vec<usize>,
        /// Architecture.
        arch: &'static str,
    },
    /// Tensors the module does not know (another architecture).
    #[error("unexpected tensors {names:?}: this checkpoint is not the {arch} architecture")]
    Unexpected {
        /// Their names.
        names: Vec<String>,
        /// Architecture.
        arch: &'static str,
    },
    /// A shared extractor's alias (`pi_features_extractor.*`, `vf_features_extractor.*`)
    /// differs from its canonical `features_extractor.*` tensor.
    #[error(
        "tensor '{name}' differs from '{canonical}'; the checkpoint's extractor is not shared, which this architecture requires"
    )]
    AliasMismatch {
        /// The alias.
        name: String,
        /// The canonical tensor.
        canonical: String,
    },
}

/// Takes `name` with shape `expected` out of `sd`.
///
/// # Errors
/// Missing, or another shape.
pub fn take(
    sd: &mut StateDict,
    name: &str,
    expected: &[usize],
    arch: &'static str,
) -> Result<NamedTensor, StateDictError> {
    let t = sd.remove(name).ok_or_else(|| StateDictError::Missing {
        name: name.to_string(),
        expected: expected.to_vec(),
        arch,
    })?;
    if t.shape != expected {
        return Err(StateDictError::Shape {
            name: name.to_string(),
            found: t.shape,
            expected: expected.to_vec(),
            arch,
        });
    }
    Ok(t)
}
