//! Which burn device runs the networks: Flex (the default) or NdArray.

use burn::tensor::Device;

/// Which burn device runs the networks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DeviceKind {
    /// burn's pure-Rust Flex CPU backend.
    #[default]
    Flex,
    /// burn-ndarray (deprecated upstream; kept for comparison).
    Ndarray,
}

impl DeviceKind {
    /// The burn device.
    pub fn device(self) -> Device {
        match self {
            DeviceKind::Flex => Device::flex(),
            #[expect(
                deprecated,
                reason = "NdArray stays selectable for benchmarks against Flex"
            )]
            DeviceKind::Ndarray => Device::ndarray(),
        }
    }
}

impl std::str::FromStr for DeviceKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "flex" => Ok(Self::Flex),
            "ndarray" => Ok(Self::Ndarray),
            other => Err(format!("unknown device '{other}'; use flex or ndarray")),
        }
    }
}
