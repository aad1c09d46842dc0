//! State-dict plumbing shared by the SB3 networks (docs/reference-mode.md §13): Linear layers in and out of
//! PyTorch layout, the free `log_std`, the custom extractor's aliases, the heads' names, and
//! the frame of a whole network's export and import.
//!
//! SB3 with a custom features extractor and `share_features_extractor=True` stores the one
//! extractor three times: `features_extractor.*`, `pi_features_extractor.*` and
//! `vf_features_extractor.*` (the same tensors). Import checks that the aliases are equal and
//! keeps one copy; export writes all three so the authors' dict round-trips.

use crate::rl::networks::state_dict::{NamedTensor, StateDict, StateDictError, take};
use burn::module::Param;
use burn::nn::Linear;
use burn::tensor::{Device, Tensor, TensorData};

/// The extractor's canonical prefix.
pub const EXTRACTOR: &str = "features_extractor.";
/// Its aliases, equal tensors under other names.
pub const EXTRACTOR_ALIASES: [&str; 2] = ["pi_features_extractor.", "vf_features_extractor."];

/// Host copy of a tensor's values (row-major).
pub fn host<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap_or_default()
}

/// Takes `<prefix>.weight` `(o, i)` (and `<prefix>.bias` `(o,)` when `bias`) as a burn
/// [`Linear`], which holds the weight as `(i, o)`.
///
/// # Errors
/// A tensor is missing or has another shape.
pub fn take_linear(
    sd: &mut StateDict,
    prefix: &str,
    (i, o): (usize, usize),
    bias: bool,
    arch: &'static str,
    device: &Device,
) -> Result<Linear, StateDictError> {
    let w = take(sd, &format!("{prefix}.weight"), &[o, i], arch)?;
    let w = Tensor::<2>::from_data(TensorData::new(w.values, [o, i]), device).transpose();
    let bias = if bias {
        let b = take(sd, &format!("{prefix}.bias"), &[o], arch)?;
        Some(Param::from_tensor(Tensor::<1>::from_data(
            TensorData::new(b.values, [o]),
            device,
        )))
    } else {
        None
    };
    Ok(Linear {
        weight: Param::from_tensor(w),
        bias,
    })
}

/// Writes `lin` as `<prefix>.weight` `(o, i)` and, if it has one, `<prefix>.bias`.
pub fn put_linear(sd: &mut StateDict, prefix: &str, lin: &Linear) {
    let [i, o] = lin.weight.val().dims();
    let w = NamedTensor {
        shape: vec![o, i],
        values: host(lin.weight.val().transpose()),
    };
    sd.insert(format!("{prefix}.weight"), w);
    if let Some(b) = &lin.bias {
        let b = NamedTensor {
            shape: vec![o],
            values: host(b.val()),
        };
        sd.insert(format!("{prefix}.bias"), b);
    }
}

/// Takes a tensor of any rank as a burn parameter of rank `D` and shape `shape`.
///
/// # Errors
/// Missing, or another shape.
pub fn take_param<const D: usize>(
    sd: &mut StateDict,
    name: &str,
    shape: [usize; D],
    arch: &'static str,
    device: &Device,
) -> Result<Param<Tensor<D>>, StateDictError> {
    let t = take(sd, name, &shape, arch)?;
    Ok(Param::from_tensor(Tensor::<D>::from_data(
        TensorData::new(t.values, shape),
        device,
    )))
}

/// Writes a parameter under `name`.
pub fn put_param<const D: usize>(sd: &mut StateDict, name: &str, p: &Param<Tensor<D>>) {
    let t = p.val();
    let shape = t.dims().to_vec();
    sd.insert(
        name.to_string(),
        NamedTensor {
            shape,
            values: host(t),
        },
    );
}

/// Checks that every `features_extractor.*` tensor has equal `pi_`/`vf_` aliases and removes
/// the aliases, leaving one copy to load.
///
/// # Errors
/// An alias is missing or differs from the canonical tensor.
pub fn drop_extractor_aliases(
    sd: &mut StateDict,
    arch: &'static str,
) -> Result<(), StateDictError> {
    let names: Vec<String> = sd
        .keys()
        .filter_map(|k| k.strip_prefix(EXTRACTOR).map(str::to_string))
        .collect();
    for name in names {
        let canonical = &sd[&format!("{EXTRACTOR}{name}")];
        for alias in EXTRACTOR_ALIASES {
            let alias_name = format!("{alias}{name}");
            match sd.get(&alias_name) {
                Some(t) if t == canonical => {}
                Some(_) => {
                    return Err(StateDictError::AliasMismatch {
                        name: alias_name,
                        canonical: format!("{EXTRACTOR}{name}"),
                    });
                }
                None => {
                    return Err(StateDictError::Missing {
                        name: alias_name,
                        expected: canonical.shape.clone(),
                        arch,
                    });
                }
            }
        }
        for alias in EXTRACTOR_ALIASES {
            sd.remove(&format!("{alias}{name}"));
        }
    }
    Ok(())
}

/// Copies every `features_extractor.*` tensor under its `pi_`/`vf_` aliases (export).
pub fn put_extractor_aliases(sd: &mut StateDict) {
    let shared: Vec<(String, NamedTensor)> = sd
        .iter()
        .filter_map(|(k, t)| {
            k.strip_prefix(EXTRACTOR)
                .map(|n| (n.to_string(), t.clone()))
        })
        .collect();
    for (name, t) in shared {
        for alias in EXTRACTOR_ALIASES {
            sd.insert(format!("{alias}{name}"), t.clone());
        }
    }
}

/// SB3's names of the policy and value trunks' Linear layers (`net_arch` pi and vf): each is
/// followed by a tanh, hence indices 0 and 2.
const POLICY_NET: [&str; 2] = ["mlp_extractor.policy_net.0", "mlp_extractor.policy_net.2"];
const VALUE_NET: [&str; 2] = ["mlp_extractor.value_net.0", "mlp_extractor.value_net.2"];

/// SB3's policy and value heads with their names: the `D` (1 or 2) layers of the policy trunk,
/// `action_net`, the value trunk's, `value_net`.
pub fn head_linears<'a, const D: usize>(
    pi: [&'a Linear; D],
    action: &'a Linear,
    vf: [&'a Linear; D],
    value: &'a Linear,
) -> Vec<(&'static str, &'a Linear)> {
    const { assert!(D <= POLICY_NET.len(), "SB3 trunks of more than two layers") };
    let mut named: Vec<_> = POLICY_NET.into_iter().zip(pi).collect();
    named.push(("action_net", action));
    named.extend(VALUE_NET.into_iter().zip(vf));
    named.push(("value_net", value));
    named
}

/// Writes an SB3 actor-critic in PyTorch layout: the `extractor` layers under
/// `features_extractor.` and, with whatever `sd` holds there already (buffers), under its
/// aliases; then the `heads` layers and `log_std`. An MLP has no extractor.
pub fn put_actor_critic(
    sd: &mut StateDict,
    extractor: &[(&str, &Linear)],
    heads: &[(&str, &Linear)],
    log_std: &Param<Tensor<1>>,
) {
    for (name, lin) in extractor {
        put_linear(sd, &format!("{EXTRACTOR}{name}"), lin);
    }
    put_extractor_aliases(sd);
    for (name, lin) in heads {
        put_linear(sd, name, lin);
    }
    put_param(sd, "log_std", log_std);
}

/// Builds a network with a custom extractor from the authors' state dict (docs/reference-mode.md §13): checks
/// that the `pi_`/`vf_features_extractor` aliases equal `features_extractor` and drops them,
/// lets `build` take the tensors out, and fails on any it leaves.
///
/// # Errors
/// An alias is missing or differs, `build` fails, or tensors are left over.
pub fn take_with_extractor<T>(
    sd: &StateDict,
    arch: &'static str,
    build: impl FnOnce(&mut StateDict) -> Result<T, StateDictError>,
) -> Result<T, StateDictError> {
    let mut sd = sd.clone();
    drop_extractor_aliases(&mut sd, arch)?;
    let net = build(&mut sd)?;
    expect_consumed(sd, arch)?;
    Ok(net)
}

/// Fails with the names of tensors the module did not consume.
///
/// # Errors
/// `sd` is not empty.
pub fn expect_consumed(sd: StateDict, arch: &'static str) -> Result<(), StateDictError> {
    if sd.is_empty() {
        Ok(())
    } else {
        Err(StateDictError::Unexpected {
            names: sd.into_keys().collect(),
            arch,
        })
    }
}
