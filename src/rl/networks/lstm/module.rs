//! The LSTM-RL network (docs/reference-mode.md §11.5) as a checkpoint holds it: its tensors in a burn module (so a
//! throng checkpoint folder stores it like the other networks, under sb3-contrib's names) and
//! the flat vector of [`crate::rl::networks::lstm`] that computes with them. [`LstmActor`] carries the
//! recurrent state through an evaluation episode, as `evaluate_recurrent_agent` keeps
//! `lstm_states` and passes `episode_start`.

use crate::obs::ACTION_DIM;
use crate::rl::networks::lstm::offsets;
use crate::rl::networks::lstm::offsets::{ARCH, LstmOffsets, PAPER};
use crate::rl::networks::lstm::step::{LstmState, actor_step, step};
use crate::rl::networks::lstm::workspace::LstmWorkspace;
use crate::rl::networks::sb3_layers::{
    expect_consumed, put_linear, put_param, take_linear, take_param,
};
use crate::rl::networks::state_dict::{StateDict, StateDictError};
use burn::module::{Module, ModuleMapper, Param};
use burn::nn::Linear;
use burn::store::{ApplyResult, ModuleSnapshot, ModuleStore};
use burn::tensor::{Device, Tensor, TensorData};
use rand::SeedableRng;

/// One `nn.LSTM` layer's tensors in PyTorch layout (gates i, f, g, o stacked on rows).
#[derive(Module, Debug)]
pub struct LstmLayerTensors {
    /// `weight_ih_l0` `[4H, IN]`.
    pub weight_ih_l0: Param<Tensor<2>>,
    /// `weight_hh_l0` `[4H, H]`.
    pub weight_hh_l0: Param<Tensor<2>>,
    /// `bias_ih_l0` `[4H]`.
    pub bias_ih_l0: Param<Tensor<1>>,
    /// `bias_hh_l0` `[4H]`.
    pub bias_hh_l0: Param<Tensor<1>>,
}

/// Every tensor of `RecurrentActorCriticPolicy` (MlpLstmPolicy defaults).
#[derive(Module, Debug)]
pub struct LstmTensors {
    /// `lstm_actor`.
    pub lstm_actor: LstmLayerTensors,
    /// `lstm_critic`.
    pub lstm_critic: LstmLayerTensors,
    /// `mlp_extractor.policy_net.0`.
    pub pi1: Linear,
    /// `mlp_extractor.policy_net.2`.
    pub pi2: Linear,
    /// `action_net`.
    pub action: Linear,
    /// `mlp_extractor.value_net.0`.
    pub vf1: Linear,
    /// `mlp_extractor.value_net.2`.
    pub vf2: Linear,
    /// `value_net`.
    pub value: Linear,
    /// `log_std`.
    pub log_std: Param<Tensor<1>>,
}

const LINEARS: [&str; 6] = [
    "mlp_extractor.policy_net.0",
    "mlp_extractor.policy_net.2",
    "action_net",
    "mlp_extractor.value_net.0",
    "mlp_extractor.value_net.2",
    "value_net",
];

impl LstmTensors {
    fn from_sb3_state_dict(
        sd: &StateDict,
        lay: &LstmOffsets,
        device: &Device,
    ) -> Result<Self, StateDictError> {
        let mut sd = sd.clone();
        let d = lay.dims;
        let (i, h, hd, a) = (d.input, d.hidden, d.head, d.action);
        let mut layer = |name: &str| -> Result<LstmLayerTensors, StateDictError> {
            Ok(LstmLayerTensors {
                weight_ih_l0: take_param(
                    &mut sd,
                    &format!("{name}.weight_ih_l0"),
                    [4 * h, i],
                    ARCH,
                    device,
                )?,
                weight_hh_l0: take_param(
                    &mut sd,
                    &format!("{name}.weight_hh_l0"),
                    [4 * h, h],
                    ARCH,
                    device,
                )?,
                bias_ih_l0: take_param(
                    &mut sd,
                    &format!("{name}.bias_ih_l0"),
                    [4 * h],
                    ARCH,
                    device,
                )?,
                bias_hh_l0: take_param(
                    &mut sd,
                    &format!("{name}.bias_hh_l0"),
                    [4 * h],
                    ARCH,
                    device,
                )?,
            })
        };
        let (lstm_actor, lstm_critic) = (layer("lstm_actor")?, layer("lstm_critic")?);
        let shapes = [(h, hd), (hd, hd), (hd, a), (h, hd), (hd, hd), (hd, 1)];
        let mut lins = Vec::with_capacity(6);
        for (name, io) in LINEARS.iter().zip(shapes) {
            lins.push(take_linear(&mut sd, name, io, true, ARCH, device)?);
        }
        let log_std = take_param(&mut sd, "log_std", [a], ARCH, device)?;
        expect_consumed(sd, ARCH)?;
        let [pi1, pi2, action, vf1, vf2, value]: [Linear; 6] = lins
            .try_into()
            .unwrap_or_else(|_| unreachable!("six linears were taken"));
        Ok(Self {
            lstm_actor,
            lstm_critic,
            pi1,
            pi2,
            action,
            vf1,
            vf2,
            value,
            log_std,
        })
    }

    fn to_sb3_state_dict(&self) -> StateDict {
        let mut sd = StateDict::new();
        for (name, l) in [
            ("lstm_actor", &self.lstm_actor),
            ("lstm_critic", &self.lstm_critic),
        ] {
            put_param(&mut sd, &format!("{name}.weight_ih_l0"), &l.weight_ih_l0);
            put_param(&mut sd, &format!("{name}.weight_hh_l0"), &l.weight_hh_l0);
            put_param(&mut sd, &format!("{name}.bias_ih_l0"), &l.bias_ih_l0);
            put_param(&mut sd, &format!("{name}.bias_hh_l0"), &l.bias_hh_l0);
        }
        let lins = [
            &self.pi1,
            &self.pi2,
            &self.action,
            &self.vf1,
            &self.vf2,
            &self.value,
        ];
        for (name, lin) in LINEARS.iter().zip(lins) {
            put_linear(&mut sd, name, lin);
        }
        put_param(&mut sd, "log_std", &self.log_std);
        sd
    }
}

/// The LSTM-RL network: its tensors and the flat parameters computed from them.
#[derive(Clone, Debug)]
pub struct LstmNet {
    tensors: LstmTensors,
    flat: Vec<f32>,
    /// The flat vector's layout: the paper's sizes at the observation's width.
    layout: LstmOffsets,
}

impl LstmNet {
    /// The paper's network with sb3-contrib's initialisation from a fixed seed (a shape to load
    /// into).
    pub fn new(device: &Device) -> Self {
        Self::with_input(PAPER.dims.input, device)
    }

    /// [`Self::new`] reading `input` observation values (115 + the rays of a lidar): only the
    /// LSTMs' input weights `weight_ih_l0` widen.
    pub fn with_input(input: usize, device: &Device) -> Self {
        let lay = LstmOffsets::for_input(input);
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(0);
        Self::from_flat(lay, lay.initial_params(0.0, &mut rng), device)
    }

    /// The network of flat parameters in layout `lay`.
    ///
    /// # Panics
    /// When `flat` has another length (a caller bug).
    pub fn from_flat(lay: LstmOffsets, flat: Vec<f32>, device: &Device) -> Self {
        let sd = lay.state_dict_from_flat(&flat);
        let tensors = LstmTensors::from_sb3_state_dict(&sd, &lay, device)
            .expect("invariant: the flat layout has every tensor");
        Self {
            tensors,
            flat,
            layout: lay,
        }
    }

    /// The flat vector's layout.
    pub fn offsets(&self) -> &LstmOffsets {
        &self.layout
    }

    /// The flat parameters.
    pub fn flat(&self) -> &[f32] {
        &self.flat
    }

    /// The tensors as a burn module.
    pub fn tensors(&self) -> &LstmTensors {
        &self.tensors
    }

    /// Maps every tensor (burn's [`ModuleMapper`]) and recomputes the flat parameters.
    pub fn map<M: ModuleMapper>(self, mapper: &mut M) -> Self {
        let mut net = Self {
            tensors: self.tensors.map(mapper),
            flat: self.flat,
            layout: self.layout,
        };
        net.refresh_flat();
        net
    }

    /// The flat parameters recomputed from the tensors.
    fn refresh_flat(&mut self) {
        let sd = self.tensors.to_sb3_state_dict();
        for (name, shape, at, stride) in self.layout.tensors() {
            if let Some(t) = sd.get(&name) {
                offsets::place(&mut self.flat, &t.values, &shape, at, stride);
            }
        }
    }

    /// The sb3-contrib state dict.
    pub fn to_sb3_state_dict(&self) -> StateDict {
        self.layout.state_dict_from_flat(&self.flat)
    }

    /// Builds the network from an sb3-contrib state dict, at the input width of its
    /// `lstm_actor.weight_ih_l0`.
    ///
    /// # Errors
    /// A tensor is missing, has another shape, or the dict holds others.
    pub fn from_sb3_state_dict(sd: &StateDict, device: &Device) -> Result<Self, StateDictError> {
        let lay = LstmOffsets::input_of(sd).map_or(PAPER, LstmOffsets::for_input);
        let flat = lay.flat_from_state_dict(sd)?;
        Ok(Self::from_flat(lay, flat, device))
    }

    /// μ `[B, 5]` and V `[B, 1]` of normalised observations, each row the first step of an
    /// episode (zero state): the stateless view the [`crate::rl::networks::network::Network`] interface offers.
    pub fn forward(&self, obs_n: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let device = obs_n.device();
        let [b, _] = obs_n.dims();
        let x: Vec<f32> = obs_n.into_data().try_to_vec::<f32>().unwrap_or_default();
        let mut state = LstmState::zeros(&self.layout, b);
        let mut ws = LstmWorkspace::default();
        step(
            &self.layout,
            &self.flat,
            &x,
            &vec![true; b],
            &mut state,
            &mut ws,
        );
        (
            Tensor::from_data(
                TensorData::new(ws.mu[..b * ACTION_DIM].to_vec(), [b, ACTION_DIM]),
                &device,
            ),
            Tensor::from_data(TensorData::new(ws.v[..b].to_vec(), [b, 1]), &device),
        )
    }

    /// Writes the tensors into a burn store.
    ///
    /// # Errors
    /// The store fails.
    pub fn save_into<P: ModuleStore>(&self, store: &mut P) -> Result<(), P::Error> {
        self.tensors.save_into(store)
    }

    /// Loads the tensors from a burn store and recomputes the flat parameters.
    ///
    /// # Errors
    /// The store fails or does not fit.
    pub fn load_from<P: ModuleStore>(&mut self, store: &mut P) -> Result<ApplyResult, P::Error> {
        let r = self.tensors.load_from(store)?;
        // NOTE: the store keeps every tensor's shape, so each fills its slot; non-finite values
        // are caught by the checkpoint's own check.
        self.refresh_flat();
        Ok(r)
    }
}

/// The recurrent state of one evaluation episode: the actor LSTM's (evaluation needs no V, so
/// the critic's is not kept).
#[derive(Clone, Debug)]
pub struct LstmActor {
    h: Vec<f32>,
    c: Vec<f32>,
    ws: LstmWorkspace,
}

impl Default for LstmActor {
    fn default() -> Self {
        let hidden = PAPER.dims.hidden;
        Self {
            h: vec![0.0; hidden],
            c: vec![0.0; hidden],
            ws: LstmWorkspace::default(),
        }
    }
}

impl LstmActor {
    /// Zero state: the next step starts an episode.
    pub fn reset(&mut self) {
        self.h.fill(0.0);
        self.c.fill(0.0);
    }

    /// The deterministic action `clip(μ, −1, 1)` for one normalised observation; the state
    /// advances.
    pub fn act(&mut self, net: &LstmNet, obs_n: &[f32]) -> [f32; ACTION_DIM] {
        actor_step(
            &net.layout,
            &net.flat,
            obs_n,
            &mut self.h,
            &mut self.c,
            &mut self.ws,
        );
        std::array::from_fn(|k| self.ws.mu[k].clamp(-1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::store::BurnpackStore;

    /// A network of `input` values from seed 9, saved to a burn store and loaded into a fresh
    /// network of the same width: the flat parameters come back.
    fn round_trip_through_the_store(input: usize) -> LstmNet {
        let dev = Device::flex();
        let lay = LstmOffsets::for_input(input);
        let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(9);
        let net = LstmNet::from_flat(lay, lay.initial_params(-0.5, &mut rng), &dev);
        let dir =
            std::env::temp_dir().join(format!("throng-lstm-store-{input}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("model.bpk");
        net.save_into(&mut BurnpackStore::from_file(&path).overwrite(true))
            .unwrap();
        // a store loads into its own width only (the checkpoint builds it from `obs_dim`)
        if input != PAPER.dims.input {
            let mut paper = LstmNet::new(&dev);
            let err = paper.load_from(&mut BurnpackStore::from_file(&path));
            assert!(err.is_err());
        }
        let mut back = LstmNet::with_input(input, &dev);
        assert!(back.flat() != net.flat());
        back.load_from(&mut BurnpackStore::from_file(&path))
            .unwrap();
        assert_eq!(back.offsets(), net.offsets());
        assert!(back.flat() == net.flat());
        std::fs::remove_dir_all(&dir).ok();
        net
    }

    #[test]
    fn the_store_round_trips_the_flat_parameters() {
        round_trip_through_the_store(PAPER.dims.input);
    }

    #[test]
    fn a_lidar_width_round_trips_through_the_store_and_the_state_dict() {
        let net = round_trip_through_the_store(147);
        assert_eq!(net.flat().len(), PAPER.n_params + 2 * 4 * 256 * 32);
        let sd = net.to_sb3_state_dict();
        assert_eq!(sd["lstm_actor.weight_ih_l0"].shape, [1024, 147]);
        let again = LstmNet::from_sb3_state_dict(&sd, &Device::flex()).unwrap();
        assert_eq!(again.offsets().dims.input, 147);
        assert!(again.flat() == net.flat());
    }

    #[test]
    fn an_sb3_contrib_recurrent_policy_imports_as_the_lstm_network() {
        use crate::rl::networks::architecture::{Architecture, SB3_RECURRENT};
        use crate::rl::networks::network::Network;
        let arch = Architecture::from_sb3_classes(SB3_RECURRENT, None).unwrap();
        assert_eq!(arch, Architecture::Lstm);
        let dev = Device::flex();
        let net = LstmNet::new(&dev);
        let sd = net.to_sb3_state_dict();
        let back = Network::from_sb3_state_dict(arch, &sd, &dev).unwrap();
        assert_eq!(back.to_sb3_state_dict(), sd);
        // an MLP's tensors are refused by name
        let mlp = Network::new(Architecture::Mlp, &dev).to_sb3_state_dict();
        let err = Network::from_sb3_state_dict(arch, &mlp, &dev)
            .unwrap_err()
            .to_string();
        assert!(err.contains("lstm_actor.weight_ih_l0"), "{err}");
    }

    #[test]
    fn the_actor_keeps_its_state_until_reset() {
        let dev = Device::flex();
        let net = LstmNet::new(&dev);
        let obs: Vec<f32> = (0..PAPER.dims.input)
            .map(|k| (k as f32 * 0.1).sin())
            .collect();
        let mut a = LstmActor::default();
        let first = a.act(&net, &obs);
        let second = a.act(&net, &obs);
        assert_ne!(first, second, "the state carried over");
        a.reset();
        assert_eq!(a.act(&net, &obs), first);
        // the stateless forward is the first step of an episode
        let (mu, _) = net.forward(Tensor::from_data(
            TensorData::new(obs.clone(), [1, obs.len()]),
            &dev,
        ));
        let mu: Vec<f32> = mu.into_data().try_to_vec::<f32>().unwrap();
        let clipped: Vec<f32> = mu.iter().map(|m| m.clamp(-1.0, 1.0)).collect();
        assert_eq!(clipped, first.to_vec());
    }
}
