//! The `--policy` / `--name` values of `eval`, `record` and `inspect`: resolved to specs before
//! any work, and the key a replay command repeats.

use crate::agents::resolve_policy;
use crate::eval::{Baseline, PolicySpec};
use crate::rl::DeviceKind;
use anyhow::bail;

/// Resolves `--policy` values to specs; every problem is reported before any work starts.
pub fn policy_specs(
    policies: &[String],
    names: &[String],
    device: DeviceKind,
) -> anyhow::Result<Vec<Box<dyn PolicySpec>>> {
    if names.len() > policies.len() {
        bail!(
            "{} --name values for {} --policy values; give at most one name per policy",
            names.len(),
            policies.len()
        );
    }
    let specs = policies
        .iter()
        .enumerate()
        .map(|(i, p)| resolve_policy(p, names.get(i).map(String::as_str), device))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut seen = std::collections::HashSet::new();
    for s in &specs {
        if !seen.insert(s.name().to_string()) {
            bail!(
                "two policies are named '{}'; give one of them another --name",
                s.name()
            );
        }
    }
    Ok(specs)
}

/// The `--policy` value as replay commands repeat it: a baseline's canonical key (`orca`,
/// `sfm`), otherwise the value as given (a checkpoint path, validated when it was loaded).
pub fn policy_key(policy: &str) -> anyhow::Result<String> {
    Ok(Baseline::parse(policy).map_or_else(|| policy.to_string(), |b| b.key().to_string()))
}
