//! A `--policy` value resolved to an agent: an oracle (`orca`, `sfm`), a throng checkpoint
//! folder, a folder of per-seed checkpoints (`seed_<s>/`, each run on its own layout seed), or an
//! SB3 `best_model.zip` (its VecNormalize pickle found beside it).

use super::checkpoint_policy::CheckpointSpec;
use super::seed_set::{SeedSetSpec, seed_folders};
use crate::eval::baselines::{Baseline, BaselineSpec};
use crate::eval::policy::PolicySpec;
use crate::rl::checkpoint::is_checkpoint_dir;
use crate::rl::checkpoint::sb3::read::vecnorm_beside;
use crate::rl::{Checkpoint, DeviceKind, import_sb3};
use anyhow::{Context, bail};
use std::collections::BTreeMap;
use std::path::Path;

/// The shipped policy folder, relative to the working directory.
pub const DEFAULT_POLICY: &str = "assets/policies/pss_social/seed_42";

/// The default `--policy`: the shipped policy, found in the working directory or, failing that,
/// in the source tree this binary was built from.
pub fn default_policy() -> String {
    let local = Path::new(DEFAULT_POLICY);
    if is_checkpoint_dir(local) {
        return DEFAULT_POLICY.to_string();
    }
    let built = Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_POLICY);
    if is_checkpoint_dir(&built) {
        built.display().to_string()
    } else {
        DEFAULT_POLICY.to_string()
    }
}

/// Loads what `--policy <value>` names.
///
/// # Errors
/// An unknown name, a path that is neither a checkpoint folder nor an SB3 zip, or an unreadable
/// or unsupported checkpoint.
pub fn resolve_policy(
    value: &str,
    name: Option<&str>,
    device: DeviceKind,
) -> anyhow::Result<Box<dyn PolicySpec>> {
    if let Some(kind) = Baseline::parse(value) {
        let mut spec = BaselineSpec::new(kind);
        if let Some(n) = name {
            spec.name = n.to_string();
        }
        return Ok(Box::new(spec));
    }
    let path = Path::new(value);
    if is_checkpoint_dir(path) {
        let ckpt =
            Checkpoint::load(path, &device.device()).with_context(|| format!("loading {value}"))?;
        return Ok(Box::new(CheckpointSpec::new(ckpt, name, device)));
    }
    if path.is_file() && path.extension().is_some_and(|e| e == "zip") {
        let vecnorm = vecnorm_beside(path).map_err(anyhow::Error::msg)?;
        let ckpt = import_sb3(path, &vecnorm, None, &device.device())?;
        return Ok(Box::new(CheckpointSpec::new(ckpt, name, device)));
    }
    if path.is_dir() {
        let seeds = seed_folders(path);
        if !seeds.is_empty() {
            let mut models = BTreeMap::new();
            for (seed, dir) in seeds {
                let ckpt = Checkpoint::load(&dir, &device.device())
                    .with_context(|| format!("loading {}", dir.display()))?;
                models.insert(seed, CheckpointSpec::new(ckpt, name, device));
            }
            let set =
                SeedSetSpec::new(models, name).map_err(|e| anyhow::anyhow!("{value}: {e}"))?;
            return Ok(Box::new(set));
        }
    }
    if path.exists() {
        bail!(
            "'{value}' is neither a throng checkpoint folder (no checkpoint.toml), a folder of seed_<s>/ checkpoints, nor an SB3 .zip"
        );
    }
    if let Some(run) = value.strip_suffix("/best")
        && Path::new(run).join("final").is_dir()
    {
        bail!(
            "--policy {value}: the run has no best checkpoint (yet: the best rule wants 20 training episodes and a strictly better safe success); evaluate {run}/final, or train longer"
        );
    }
    if value.contains('/') || value.contains('\\') || value.ends_with(".zip") {
        bail!(
            "--policy {value}: no such file or folder; pass an existing checkpoint folder, a folder of seed_<s>/ checkpoints, an SB3 .zip, orca, sfm or mpc"
        );
    }
    bail!(
        "unknown policy '{value}'; use orca, sfm, a checkpoint folder or an SB3 best_model.zip (or mpc, or a folder of seed_<s>/ checkpoints)"
    );
}
