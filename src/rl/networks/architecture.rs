//! Which network a run trains and a checkpoint holds, by name: the MLP (docs/reference-mode.md §10.1), SARL
//! (§11.3), DS-RNN (§11.4) and LSTM-RL (§11.5). Each network's own `ARCH` constant is its
//! [`Architecture::name`], the string `checkpoint.toml` carries.

/// Which network; in a run configuration `[ppo] network = "mlp" | "sarl" | "ds_rnn"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Architecture {
    /// SB3 `MlpPolicy`: separate 64×64 tanh trunks.
    Mlp,
    /// SARL: gated pairwise attention, shared extractor.
    Sarl,
    /// DS-RNN: 4-head ego-to-slot attention, shared extractor.
    DsRnn,
    /// LSTM-RL: sb3-contrib `MlpLstmPolicy`, separate actor and critic LSTMs.
    Lstm,
}

/// SB3's policy class for all three (the extractor tells them apart).
pub const SB3_ACTOR_CRITIC: &str = "stable_baselines3.common.policies.ActorCriticPolicy";
/// sb3-contrib's recurrent policy class (`MlpLstmPolicy`).
pub const SB3_RECURRENT: &str = "sb3_contrib.common.recurrent.policies.RecurrentActorCriticPolicy";

impl Architecture {
    /// Every architecture.
    pub const ALL: [Self; 4] = [Self::Mlp, Self::Sarl, Self::DsRnn, Self::Lstm];

    /// Whether the network reads an observation of any width (115 + lidar rays): the MLP's
    /// first layer and the LSTMs' input weights widen; SARL and DS-RNN parse the 115 as slots.
    pub fn reads_any_width(self) -> bool {
        matches!(self, Self::Mlp | Self::Lstm)
    }

    /// The name written to `checkpoint.toml` (the MLP's is the one existing checkpoints carry).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Mlp => "sb3_mlp_115_64x64_tanh",
            Self::Sarl => "sb3_sarl_115_64",
            Self::DsRnn => "sb3_ds_rnn_115_128",
            Self::Lstm => "sb3c_lstm_115_256_64x64_tanh",
        }
    }

    /// The architecture a `checkpoint.toml` names.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|a| a.name() == name)
    }

    /// The architecture of an SB3 zip, from its `data`: the pickled policy class and
    /// `policy_kwargs.features_extractor_class` (the class's `module.Name`; `None` for SB3's
    /// default Flatten). The authors pickled SARL's extractor from `__main__`, so only the
    /// class name decides.
    ///
    /// # Errors
    /// A policy or extractor class throng has no network for (the message names it).
    pub fn from_sb3_classes(
        policy_class: &str,
        features_extractor: Option<&str>,
    ) -> Result<Self, String> {
        if policy_class == SB3_RECURRENT {
            return Ok(Self::Lstm);
        }
        if policy_class != SB3_ACTOR_CRITIC {
            return Err(format!(
                "policy class '{policy_class}' is not supported (only {SB3_ACTOR_CRITIC} with the MLP, SARL or DS-RNN extractor)"
            ));
        }
        let Some(extractor) = features_extractor else {
            return Ok(Self::Mlp);
        };
        match extractor.rsplit('.').next().unwrap_or(extractor) {
            "FlattenExtractor" => Ok(Self::Mlp),
            "SARLFeatureExtractor" => Ok(Self::Sarl),
            "DSRNNFeaturesExtractor" => Ok(Self::DsRnn),
            _ => Err(format!(
                "features extractor class '{extractor}' is not supported (only SARLFeatureExtractor, DSRNNFeaturesExtractor or SB3's default)"
            )),
        }
    }
}

impl std::fmt::Display for Architecture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
