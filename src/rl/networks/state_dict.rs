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
    /// A tensor's data does not fill its shape (a truncated or damaged file).
    #[error(
        "tensor '{name}' holds {found} values but its shape {shape:?} needs {expected}; the checkpoint is damaged"
    )]
    Truncated {
        /// Tensor name.
        name: String,
        /// Values present.
        found: usize,
        /// Its shape.
        shape: Vec<usize>,
        /// Values the shape needs.
        expected: usize,
    },
    /// A tensor holds NaN or an infinity, which would make every action NaN.
    #[error("tensor '{name}' holds {value} at index {index}; the checkpoint is damaged")]
    NotFinite {
        /// Tensor name.
        name: String,
        /// The first such index.
        index: usize,
        /// The value.
        value: f32,
    },
    /// Tensors the module does not know (another architecture).
    #[error("unexpected tensors {}: this checkpoint is not the {arch} architecture", few(.names))]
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

/// The first names (a file may hold thousands), each cut short, for a one-line message.
fn few(names: &[String]) -> String {
    let shown: Vec<String> = names
        .iter()
        .take(3)
        .map(|n| match n.char_indices().nth(40) {
            Some((i, _)) => format!("'{}…'", &n[..i]),
            None => format!("'{n}'"),
        })
        .collect();
    match names.len() {
        n if n > 3 => format!("{} and {} more", shown.join(", "), n - 3),
        _ => shown.join(", "),
    }
}

/// Takes `name` with shape `expected` out of `sd`, with exactly that many finite values.
///
/// # Errors
/// Missing, another shape, too few or too many values, or a value that is not finite.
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
    let numel: usize = expected.iter().product();
    if t.values.len() != numel {
        return Err(StateDictError::Truncated {
            name: name.to_string(),
            found: t.values.len(),
            shape: t.shape,
            expected: numel,
        });
    }
    if let Some((index, value)) = t.values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(StateDictError::NotFinite {
            name: name.to_string(),
            index,
            value: *value,
        });
    }
    Ok(t)
}
