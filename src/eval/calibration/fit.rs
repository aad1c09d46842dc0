//! Fitting a pedestrian model to recorded crowds (docs/realism.md §4): CMA-ES ([`cma_es`],
//! seeded) over the model's free parameters, each mapped from the
//! whole real line into its search box by a logistic (so no candidate is ever out of bounds or
//! NaN), leave-one-scene-out: fit on four scenes, score on the fifth.
//!
//! Two objectives ([`Objective`]), each fixed before any held-out score was seen, the mean over
//! the fitting scenes of
//! ```text
//! ade_collision:  J_s(θ) = ADE_s(θ) + w · |C_s(θ) − C_s^rec|        (w = 2 m, C at 0.2 m)
//! interaction:    J_s(θ) = ADE_s(θ) + w_nn · W1(NN_s(θ), NN_s^rec) + w_e · KS(E_s(θ), E_s^rec)
//!                          + w_c · Σ_{d ∈ {0.2, 0.45, 0.6} m} |C_s(θ; d) − C_s^rec(d)|
//!                 (w_nn = 1, w_e = 1 m, w_c = 2 m)
//! ```
//! ADE and the collision shares on every `stride`-th window; the nearest-neighbour distance
//! (NN) and time-to-collision interaction energy (E, Karamouzas, Skinner & Guy 2014)
//! distributions from the whole crowd simulated (docs/realism.md §3, §4).

use super::cma_es;
use crate::eval::realism::error::RealismError;
use crate::eval::realism::prediction::{PredictionScore, Predictor, score_windows};
use crate::eval::realism::report::{CrowdComparison, compare_crowd};
use crate::eval::realism::scenes::Scene;
use crate::eval::realism::windows::Window;
use crate::sim::crowd_params::{CrowdParams, OrcaCrowd, SfmCrowd, SpeedRule, TtcCrowd};
use crate::sim::pedestrian_model::PedestrianModel;

/// Objective value of a candidate whose simulation did not give a finite score.
const PENALTY: f64 = 1e6;

/// What a fit minimises (docs/realism.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// ADE plus the gap in collision share at the collision distance (the first pass's).
    AdeCollision,
    /// ADE plus the distances of the nearest-neighbour and interaction-energy distributions
    /// and the collision-share gaps at 0.2, 0.45 and 0.6 m.
    Interaction,
}

impl Objective {
    /// The name `--objective` takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::AdeCollision => "ade_collision",
            Self::Interaction => "interaction",
        }
    }
}

impl std::str::FromStr for Objective {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "ade_collision" => Ok(Self::AdeCollision),
            "interaction" => Ok(Self::Interaction),
            _ => Err(format!(
                "unknown objective '{}'; pass --objective ade_collision or interaction",
                s.escape_debug()
            )),
        }
    }
}

/// w_nn of the interaction objective: metres of ADE per metre of nearest-neighbour W1.
pub const W_NEAREST: f64 = 1.0;
/// w_e: metres of ADE per unit of the interaction energy's KS distance.
pub const W_ENERGY: f64 = 1.0;
/// w_c: metres of ADE per unit of collision-share gap, at each of the three distances.
pub const W_COLLISION: f64 = 2.0;

/// One scene's objective term from its prediction score and (for [`Objective::Interaction`])
/// its whole-crowd comparison; `weight` is the old objective's w. A missing comparison under
/// the interaction objective costs [`PENALTY`].
pub fn scene_objective(
    objective: Objective,
    weight: f64,
    s: &PredictionScore,
    crowd: Option<&CrowdComparison>,
) -> f64 {
    match objective {
        Objective::AdeCollision => {
            s.ade + weight * (s.collision_share - s.recorded_collision_share).abs()
        }
        Objective::Interaction => {
            let Some(c) = crowd else { return PENALTY };
            let gaps: f64 = s.shares_at.iter().map(|(p, r)| (p - r).abs()).sum();
            s.ade + W_NEAREST * c.w1_nearest + W_ENERGY * c.ks_energy + W_COLLISION * gaps
        }
    }
}

/// The settings of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitSpec {
    /// The model whose parameters are fitted.
    pub model: PedestrianModel,
    /// CMA-ES seed.
    pub seed: u64,
    /// CMA-ES generations.
    pub generations: usize,
    /// Candidates per generation.
    pub population: usize,
    /// Every stride-th window of a scene enters the objective.
    pub stride: usize,
    /// Collision distance, m.
    pub collision_m: f64,
    /// w, metres of ADE per unit of collision-share gap.
    pub weight: f64,
    /// Scene units per metre.
    pub scale: f64,
    /// What the fit minimises.
    pub objective: Objective,
}

impl FitSpec {
    /// The settings the shipped fits use.
    pub fn standard(model: PedestrianModel, seed: u64, scale: f64) -> Self {
        Self {
            model,
            seed,
            generations: 15,
            population: 8,
            stride: 10,
            collision_m: 0.2,
            weight: 2.0,
            scale,
            objective: Objective::AdeCollision,
        }
    }
}

/// A fitted parameter set.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The best parameters found.
    pub params: CrowdParams,
    /// Their objective value.
    pub objective: f64,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Scenes fitted on.
    pub fitted_on: Vec<String>,
}

/// One free parameter: its name and search box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dimension {
    /// Parameter name (as [`CrowdParams::named_values`] names it).
    pub name: &'static str,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// The search box of a model's parameters (scene units). The desired speed follows the
/// observed speed, with the factor fitted. The second pass's box (docs/realism.md §4) reaches
/// the file bounds of [`crate::sim::crowd_params::bounds`] (B down to 0.005 units, A up to 50),
/// so that a fitted value on a bound says the model itself runs out, not the box.
pub fn dimensions(model: PedestrianModel) -> [Dimension; 5] {
    let d = |name, lo, hi| Dimension { name, lo, hi };
    match model {
        PedestrianModel::Sfm => [
            d("desired_speed.observed", 0.3, 3.0),
            d("tau", 0.05, 5.0),
            d("repulsion", 0.0, 50.0),
            d("repulsion_range", 0.005, 3.0),
            d("force_clip", 0.1, 20.0),
        ],
        PedestrianModel::Orca => [
            d("desired_speed.observed", 0.3, 3.0),
            d("time_horizon", 0.05, 20.0),
            d("neighbor_dist", 0.1, 20.0),
            d("radius", 0.0, 1.0),
            d("max_speed", 0.05, 5.0),
        ],
        PedestrianModel::Ttc => [
            d("desired_speed.observed", 0.3, 3.0),
            d("k", 0.001, 20.0),
            d("tau0", 0.1, 30.0),
            d("xi", 0.05, 5.0),
            d("radius", 0.0, 1.0),
        ],
    }
}

/// The share of its box's width within which a fitted value counts as on a bound.
pub const ON_BOUND_SHARE: f64 = 0.002;

/// The fitted parameters of `params` that lie within [`ON_BOUND_SHARE`] of their box's width
/// of a bound, as `name=lo` or `name=hi`.
pub fn on_bounds(params: &CrowdParams) -> Vec<String> {
    let values = params.named_values();
    dimensions(params.model())
        .iter()
        .filter_map(|d| {
            let v = values.iter().find(|(n, _)| *n == d.name)?.1;
            let margin = ON_BOUND_SHARE * (d.hi - d.lo);
            if v <= d.lo + margin {
                Some(format!("{}=lo", d.name))
            } else if v >= d.hi - margin {
                Some(format!("{}=hi", d.name))
            } else {
                None
            }
        })
        .collect()
}

/// Parameters from a point of the search space: each coordinate mapped into its box by
/// ```text
/// θ_i = lo_i + (hi_i − lo_i) / (1 + exp(−x_i))
/// ```
pub fn decode(model: PedestrianModel, x: &[f64]) -> CrowdParams {
    let dims = dimensions(model);
    let v: Vec<f64> = dims
        .iter()
        .zip(x)
        .map(|(d, &xi)| d.lo + (d.hi - d.lo) / (1.0 + (-xi).exp()))
        .collect();
    match model {
        PedestrianModel::Sfm => CrowdParams::Sfm(SfmCrowd {
            desired_speed: SpeedRule::Observed(v[0]),
            tau: v[1],
            repulsion: v[2],
            repulsion_range: v[3],
            force_clip: v[4],
            robot: None,
        }),
        PedestrianModel::Orca => CrowdParams::Orca(OrcaCrowd {
            desired_speed: SpeedRule::Observed(v[0]),
            time_horizon: v[1],
            neighbor_dist: v[2],
            radius: v[3],
            max_speed: v[4],
            robot: None,
        }),
        PedestrianModel::Ttc => CrowdParams::Ttc(TtcCrowd {
            desired_speed: SpeedRule::Observed(v[0]),
            k: v[1],
            tau0: v[2],
            xi: v[3],
            radius: v[4],
            ..TtcCrowd::paper()
        }),
    }
}

/// The set a search starts from, and an ablation sets a parameter back to: the paper's
/// parameters with the desired speed following the observed speed, at 1/0.8 for SFM and ORCA
/// (throng's dynamics settle a free walker at 0.8·v0, so it keeps its observed speed) and at 1
/// for TTC (its action undoes the damping: a free walker keeps v0 itself).
pub fn start_params(model: PedestrianModel) -> CrowdParams {
    match model {
        PedestrianModel::Sfm => CrowdParams::Sfm(SfmCrowd {
            desired_speed: SpeedRule::Observed(1.25),
            ..SfmCrowd::paper()
        }),
        PedestrianModel::Orca => CrowdParams::Orca(OrcaCrowd {
            desired_speed: SpeedRule::Observed(1.25),
            ..OrcaCrowd::paper()
        }),
        PedestrianModel::Ttc => CrowdParams::Ttc(TtcCrowd {
            desired_speed: SpeedRule::Observed(1.0),
            ..TtcCrowd::paper()
        }),
    }
}

/// `params` with the fitted parameter `name` (a [`dimensions`] name) set to `value`; other
/// names leave it unchanged.
pub fn with_value(params: &CrowdParams, name: &str, value: f64) -> CrowdParams {
    let mut p = params.clone();
    match &mut p {
        CrowdParams::Sfm(s) => match name {
            "desired_speed.observed" => s.desired_speed = SpeedRule::Observed(value),
            "tau" => s.tau = value,
            "repulsion" => s.repulsion = value,
            "repulsion_range" => s.repulsion_range = value,
            "force_clip" => s.force_clip = value,
            _ => {}
        },
        CrowdParams::Orca(o) => match name {
            "desired_speed.observed" => o.desired_speed = SpeedRule::Observed(value),
            "time_horizon" => o.time_horizon = value,
            "neighbor_dist" => o.neighbor_dist = value,
            "radius" => o.radius = value,
            "max_speed" => o.max_speed = value,
            _ => {}
        },
        CrowdParams::Ttc(t) => match name {
            "desired_speed.observed" => t.desired_speed = SpeedRule::Observed(value),
            "k" => t.k = value,
            "tau0" => t.tau0 = value,
            "xi" => t.xi = value,
            "radius" => t.radius = value,
            _ => {}
        },
    }
    p
}

/// The search-space point of [`start_params`] (the inverse of [`decode`], each value pulled
/// 1% inside its box).
pub fn start_point(model: PedestrianModel) -> Vec<f64> {
    let values = start_params(model).named_values();
    dimensions(model)
        .iter()
        .map(|d| {
            let v = values
                .iter()
                .find(|(n, _)| *n == d.name)
                .map_or(0.5 * (d.lo + d.hi), |x| x.1);
            let u = ((v - d.lo) / (d.hi - d.lo)).clamp(0.01, 0.99);
            (u / (1.0 - u)).ln()
        })
        .collect()
}

/// The objective on `scenes` (each with the windows it is scored on): the mean of
/// [`scene_objective`] over them. A candidate whose parameters fail their check, or whose score is not
/// finite, gets [`PENALTY`].
pub fn objective(scenes: &[(&Scene, Vec<Window>)], params: &CrowdParams, spec: &FitSpec) -> f64 {
    if params.check().is_err() || scenes.is_empty() {
        return PENALTY;
    }
    let predictor = Predictor::Model {
        params: params.clone(),
        scale: spec.scale,
    };
    let mut sum = 0.0;
    for (scene, windows) in scenes {
        let s = score_windows(&scene.recordings, windows, &predictor, spec.collision_m);
        let crowd = match spec.objective {
            Objective::AdeCollision => None,
            Objective::Interaction => compare_crowd(scene, &predictor),
        };
        sum += scene_objective(spec.objective, spec.weight, &s, crowd.as_ref());
    }
    let j = sum / scenes.len() as f64;
    if j.is_finite() { j } else { PENALTY }
}

/// Fits `spec.model` on `scenes` with CMA-ES from the paper's parameters.
///
/// # Errors
/// No scene, or a scene without a window.
pub fn fit(scenes: &[&Scene], spec: &FitSpec) -> Result<Fit, RealismError> {
    if scenes.is_empty() {
        return Err(RealismError::Input(
            "nothing to fit on: pass at least one scene besides the held-out one".into(),
        ));
    }
    let with_windows: Vec<(&Scene, Vec<Window>)> = scenes
        .iter()
        .map(|s| {
            (
                *s,
                crate::eval::realism::prediction::scene_windows(&s.recordings, spec.stride),
            )
        })
        .collect();
    if let Some((s, _)) = with_windows.iter().find(|(_, w)| w.is_empty()) {
        return Err(RealismError::Input(format!(
            "scene {} has no window of 20 consecutive rows to fit on",
            s.name
        )));
    }
    let model = spec.model;
    let outcome = cma_es::minimise(
        |x| objective(&with_windows, &decode(model, x), spec),
        &start_point(model),
        1.0,
        spec.population,
        spec.generations,
        spec.seed,
    );
    Ok(Fit {
        params: decode(model, &outcome.best.x),
        objective: outcome.best.value,
        evaluations: outcome.evaluations,
        fitted_on: scenes.iter().map(|s| s.name.clone()).collect(),
    })
}

/// Leave-one-scene-out: for each scene, `fit_on` sees every other scene and never it; the
/// held-out scene's name comes back with what `fit_on` returned.
pub fn leave_one_out<R>(
    scenes: &[Scene],
    mut fit_on: impl FnMut(&[&Scene]) -> R,
) -> Vec<(String, R)> {
    scenes
        .iter()
        .enumerate()
        .map(|(k, held_out)| {
            let training: Vec<&Scene> = scenes
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, s)| s)
                .collect();
            (held_out.name.clone(), fit_on(&training))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ttc_search_starts_from_the_published_constants_inside_its_bounds() {
        let start = decode(PedestrianModel::Ttc, &start_point(PedestrianModel::Ttc));
        let CrowdParams::Ttc(t) = &start else {
            panic!("a TTC set")
        };
        let paper = TtcCrowd::paper();
        for (got, want) in [(t.k, paper.k), (t.tau0, paper.tau0), (t.xi, paper.xi)] {
            assert!(
                (got - want).abs() <= 0.011 * want.max(0.1),
                "{got} vs {want}"
            );
        }
        assert_eq!(t.max_ttc, paper.max_ttc);
        assert!(start.check().is_ok());
        // every point of the box is a set the file check accepts
        for x in [-30.0, -1.0, 0.0, 1.0, 30.0] {
            assert!(decode(PedestrianModel::Ttc, &[x; 5]).check().is_ok(), "{x}");
        }
    }
}
