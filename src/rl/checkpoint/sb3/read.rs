//! Reading the authors' Stable-Baselines3 checkpoints in Rust (docs/reference-mode.md §13): the SB3 zip (`data`
//! JSON, `policy.pth` torch zip-pickle) and the `VecNormalize` pickle. No Python, no torch.
//!
//! The readers return a plain [`StateDict`] and an [`ObsNormalizer`]; modules consume the state
//! dict, so other architectures (SARL, DS-RNN) only need their own module.

use crate::obs::ObsNormalizer;
use crate::rl::checkpoint::error::{CheckpointError, io_err, one_line};
use crate::rl::checkpoint::limits::read_limited;
use crate::rl::checkpoint::pickle::{PickleValue, parse_pickle};
use crate::rl::networks::state_dict::{NamedTensor, StateDict};
use burn::store::pytorch_reader::{self, PytorchReader};
use std::io::Read;
use std::path::{Path, PathBuf};

/// What the SB3 zip says about the run.
#[derive(Clone, Debug, PartialEq)]
pub struct Sb3Meta {
    /// `module.Class` of the policy (`stable_baselines3.common.policies.ActorCriticPolicy`).
    pub policy_class: String,
    /// Training seed (also the evaluation layout seed, docs/reference-mode.md §12.1).
    pub seed: Option<u64>,
    /// Steps trained when saved.
    pub num_timesteps: Option<u64>,
    /// SB3 version string.
    pub sb3_version: String,
    /// `module.Class` of `policy_kwargs.features_extractor_class` (SARL, DS-RNN), `None` for
    /// SB3's default.
    pub features_extractor_class: Option<String>,
}

fn member<R: Read + std::io::Seek>(
    archive: &mut zip::ZipArchive<R>,
    path: &Path,
    name: &'static str,
) -> Result<Vec<u8>, CheckpointError> {
    let f = archive
        .by_name(name)
        .map_err(|_| CheckpointError::MissingMember {
            path: path.to_path_buf(),
            member: name,
        })?;
    let declared = f.size();
    read_limited(f, path, &format!("member '{name}'"), declared)
}

/// Reads the state dict and metadata of an SB3 zip.
///
/// # Errors
/// Not a zip, missing or oversized members, non-f32 tensors, unreadable pickles.
pub fn read_sb3_zip(path: &Path) -> Result<(StateDict, Sb3Meta), CheckpointError> {
    let file = std::fs::File::open(path).map_err(io_err(path))?;
    read_sb3_archive(path, file)
}

/// [`read_sb3_zip`] of a zip held in memory; `path` only names it in errors.
///
/// # Errors
/// As [`read_sb3_zip`].
pub fn read_sb3_zip_bytes(
    path: &Path,
    zip: &[u8],
) -> Result<(StateDict, Sb3Meta), CheckpointError> {
    read_sb3_archive(path, std::io::Cursor::new(zip))
}

fn read_sb3_archive<R: Read + std::io::Seek>(
    path: &Path,
    reader: R,
) -> Result<(StateDict, Sb3Meta), CheckpointError> {
    let mut archive = zip::ZipArchive::new(reader).map_err(|cause| CheckpointError::Zip {
        path: path.to_path_buf(),
        cause,
    })?;
    let data = member(&mut archive, path, "data")?;
    let pth = member(&mut archive, path, "policy.pth")?;
    let version = member(&mut archive, path, "_stable_baselines3_version")
        .map(|v| String::from_utf8_lossy(&v).trim().to_string())
        .unwrap_or_default();
    let meta = parse_data_json(path, &data, version)?;
    Ok((read_policy_pth(path, &pth)?, meta))
}

/// The metadata in an SB3 zip's `data` member (JSON); `path` names the zip in errors.
///
/// # Errors
/// Not JSON, or no serialized `policy_class` that unpickles to a class.
pub fn parse_data_json(
    path: &Path,
    data: &[u8],
    sb3_version: String,
) -> Result<Sb3Meta, CheckpointError> {
    let bad = |reason: String| CheckpointError::Data {
        path: path.to_path_buf(),
        reason,
    };
    let json: serde_json::Value = serde_json::from_slice(data).map_err(|e| bad(e.to_string()))?;
    let serialized = json["policy_class"][":serialized:"]
        .as_str()
        .ok_or_else(|| bad("no serialized policy_class".into()))?;
    let pickled =
        base64_decode(serialized).ok_or_else(|| bad("policy_class is not base64".into()))?;
    let class = parse_pickle(&pickled).map_err(|e| bad(e.to_string()))?;
    let policy_class = match class {
        PickleValue::Global(m, n) => format!("{m}.{n}"),
        other => {
            return Err(bad(format!(
                "policy_class is {}, not a class",
                other.kind()
            )));
        }
    };
    Ok(Sb3Meta {
        features_extractor_class: features_extractor_class(&json),
        policy_class,
        seed: json["seed"].as_u64(),
        num_timesteps: json["num_timesteps"].as_u64(),
        sb3_version,
    })
}

/// The extractor class SB3 wrote beside the pickled `policy_kwargs` as its repr,
/// `"<class 'module.Name'>"`, as `module.Name`. The repr is enough to pick the network and
/// avoids unpickling the class (SARL's embeds its code).
fn features_extractor_class(json: &serde_json::Value) -> Option<String> {
    let repr = json["policy_kwargs"]["features_extractor_class"].as_str()?;
    let name = repr
        .strip_prefix("<class '")
        .and_then(|r| r.strip_suffix("'>"))
        .unwrap_or(repr);
    Some(name.to_string())
}

/// Standard base64 (RFC 4648, with padding), as SB3 writes `:serialized:` fields.
fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let val = |c: u8| -> Option<u32> {
        Some(match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        } as u32)
    };
    let bytes: Vec<u8> = s.bytes().filter(|c| !c.is_ascii_whitespace()).collect();
    let mut out = Vec::with_capacity(bytes.len() * 3 / 4);
    for chunk in bytes.chunks(4) {
        let pad = chunk.iter().rev().take_while(|c| **c == b'=').count();
        let mut n = 0u32;
        for (i, c) in chunk.iter().enumerate() {
            n |= if *c == b'=' { 0 } else { val(*c)? } << (18 - 6 * i);
        }
        let take = chunk.len().saturating_sub(1).saturating_sub(pad);
        out.extend_from_slice(&n.to_be_bytes()[1..1 + take]);
    }
    Some(out)
}

/// Reads `policy.pth` (a torch zip-pickle, in memory) with burn's PyTorch reader; `path` names
/// the SB3 zip in errors.
///
/// # Errors
/// Not a torch file, non-f32 tensors, or tensors that declare more data than the file holds.
pub fn read_policy_pth(path: &Path, pth: &[u8]) -> Result<StateDict, CheckpointError> {
    // NOTE: the reader needs a file: torch keeps tensor data outside the pickle.
    let tmp = std::env::temp_dir().join(format!(
        "throng-policy-{}-{}.pth",
        std::process::id(),
        unique()
    ));
    std::fs::write(&tmp, pth).map_err(io_err(&tmp))?;
    let result = PytorchReader::new(&tmp);
    let _ = std::fs::remove_file(&tmp);
    let reader = result.map_err(|e| CheckpointError::Torch {
        path: path.to_path_buf(),
        reason: one_line(&e.to_string()),
    })?;
    let torch = |reason: String| CheckpointError::Torch {
        path: path.to_path_buf(),
        reason,
    };
    // NOTE: a view with zero strides can declare far more values than its storage holds, and
    // the reader would materialise all of them. A tensor holds at most the file's bytes, and the
    // tensors together at most ALIASES times them: SB3 feature extractors shared by the actor
    // and the critic appear three times over one storage (SARL, DS-RNN).
    const ALIASES: usize = 4;
    let mut declared = 0usize;
    for (name, t) in reader.tensors() {
        if t.dtype() != pytorch_reader::DType::F32 {
            return Err(CheckpointError::Dtype {
                name: name.clone(),
                dtype: format!("{:?}", t.dtype()),
            });
        }
        declared = t
            .shape()
            .iter()
            .try_fold(4usize, |n, d| n.checked_mul(*d))
            .filter(|n| *n <= pth.len())
            .and_then(|n| declared.checked_add(n))
            .filter(|n| *n <= ALIASES * pth.len())
            .ok_or_else(|| {
                torch(format!(
                    "tensor '{}' and the tensors before it declare more data than {ALIASES} × the file's {} bytes",
                    one_line(name),
                    pth.len()
                ))
            })?;
    }
    let mut sd = StateDict::new();
    for (name, t) in reader.tensors() {
        let bytes = t.read().map_err(|e| torch(one_line(&e.to_string())))?;
        let values = bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        sd.insert(
            name.clone(),
            NamedTensor {
                shape: t.shape().to_vec(),
                values,
            },
        );
    }
    Ok(sd)
}

fn unique() -> u64 {
    use std::sync::atomic::{AtomicU64, Ordering};
    static N: AtomicU64 = AtomicU64::new(0);
    N.fetch_add(1, Ordering::Relaxed)
}

/// Reads the observation statistics of a pickled SB3 `VecNormalize` (docs/reference-mode.md §9, §13).
///
/// # Errors
/// Unreadable or oversized pickle, no `obs_rms` with 115-long `mean` and `var`, or statistics
/// that cannot normalise (not finite, negative variance).
pub fn read_vecnormalize(path: &Path) -> Result<ObsNormalizer, CheckpointError> {
    let file = std::fs::File::open(path).map_err(io_err(path))?;
    let declared = file.metadata().map_err(io_err(path))?.len();
    let data = read_limited(file, path, "the pickle", declared)?;
    parse_vecnormalize(path, &data)
}

/// [`read_vecnormalize`] of a pickle held in memory; `path` only names it in errors.
///
/// # Errors
/// As [`read_vecnormalize`].
pub fn parse_vecnormalize(path: &Path, data: &[u8]) -> Result<ObsNormalizer, CheckpointError> {
    let root = parse_pickle(data).map_err(|cause| CheckpointError::Pickle {
        path: path.to_path_buf(),
        cause,
    })?;
    let bad = |reason: &str| CheckpointError::VecNormalize {
        path: path.to_path_buf(),
        reason: reason.to_string(),
    };
    let state = root.state().ok_or_else(|| bad("not a pickled object"))?;
    let rms = state
        .get("obs_rms")
        .and_then(PickleValue::state)
        .ok_or_else(|| bad("no obs_rms"))?;
    let array = |key: &str| -> Result<Vec<f64>, CheckpointError> {
        let (shape, values) = rms
            .get(key)
            .and_then(PickleValue::as_ndarray_f64)
            .ok_or_else(|| bad(&format!("obs_rms.{key} is not a float array")))?;
        if shape != [crate::obs::OBS_DIM] {
            return Err(bad(&format!(
                "obs_rms.{key} has shape {shape:?}, expected [115]"
            )));
        }
        Ok(values)
    };
    let normalizer = ObsNormalizer {
        mean: array("mean")?,
        var: array("var")?,
        count: rms
            .get("count")
            .and_then(PickleValue::as_f64)
            .ok_or_else(|| bad("no obs_rms.count"))?,
        epsilon: state
            .get("epsilon")
            .and_then(PickleValue::as_f64)
            .unwrap_or(1e-8),
        clip: state
            .get("clip_obs")
            .and_then(PickleValue::as_f64)
            .unwrap_or(10.0),
    };
    normalizer
        .check(crate::obs::OBS_DIM)
        .map_err(|reason| bad(&reason))?;
    Ok(normalizer)
}

/// The VecNormalize pickle saved with a model zip, beside it: `best_model.zip` →
/// `best_vecnorm.pkl`, `final_model.zip` → `vecnorm.pkl` (docs/reference-mode.md §13), `<x>_model.zip` →
/// `<x>_vecnorm.pkl`, else `<stem>_vecnorm.pkl`. No fallback: another pickle holds another
/// model's statistics and would quietly change every observation.
///
/// # Errors
/// The paired pickle is absent; the message names it.
pub fn vecnorm_beside(model: &Path) -> Result<PathBuf, String> {
    let dir = model.parent().unwrap_or(Path::new("."));
    let stem = model
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let name = match stem.strip_suffix("_model") {
        Some("final") => "vecnorm.pkl".to_string(),
        Some(prefix) => format!("{prefix}_vecnorm.pkl"),
        None => format!("{stem}_vecnorm.pkl"),
    };
    let p = dir.join(&name);
    if p.is_file() {
        return Ok(p);
    }
    Err(format!(
        "no {name} beside {} (the VecNormalize statistics saved with that model; another pickle \
         belongs to another model); import it with 'throng import-sb3 <zip> <pkl>'",
        model.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vecnormalize_pickle_is_the_one_saved_with_the_model() {
        let dir = std::env::temp_dir().join(format!("throng-vecnorm-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("vecnorm.pkl"), b"").unwrap();
        // best_model.zip never falls back to the final model's vecnorm.pkl
        let err = vecnorm_beside(&dir.join("best_model.zip")).unwrap_err();
        assert!(err.starts_with("no best_vecnorm.pkl beside"), "{err}");
        assert_eq!(
            vecnorm_beside(&dir.join("final_model.zip")).unwrap(),
            dir.join("vecnorm.pkl")
        );
        std::fs::write(dir.join("best_vecnorm.pkl"), b"").unwrap();
        assert_eq!(
            vecnorm_beside(&dir.join("best_model.zip")).unwrap(),
            dir.join("best_vecnorm.pkl")
        );
        assert!(vecnorm_beside(&dir.join("policy.zip")).is_err());
    }

    #[test]
    fn base64_round_trips_rfc_vectors() {
        assert_eq!(base64_decode("Zm9vYmFy").unwrap(), b"foobar");
        assert_eq!(base64_decode("Zm9vYg==").unwrap(), b"foob");
        assert_eq!(base64_decode("Zm9vYmE=").unwrap(), b"fooba");
        assert!(base64_decode("Zm9v!").is_none());
    }
}
