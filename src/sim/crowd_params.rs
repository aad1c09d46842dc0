//! A pedestrian model with its parameters as a file holds it (`assets/crowds/*.toml`,
//! `throng.crowd/1`): the paper's SFM, ORCA with throng's pedestrian settings, or a set fitted to
//! recorded crowds (docs/realism.md), or the anticipatory model (`model = "ttc"`, a `[ttc]`
//! table: docs/realism.md §8). Every value is in scene units (the paper's half-scale world;
//! a recorded metre is 0.5 units at the default scale, time unscaled).
//!
//! ```toml
//! schema = "throng.crowd/1"
//! model = "sfm"
//! note = "fitted on univ, zara1, zara2"
//! [sfm]
//! desired_speed = { observed = 1.2 }   # or { fixed = 0.5 }
//! tau = 0.5
//! repulsion = 3.0
//! repulsion_range = 0.4
//! force_clip = 2.0
//! ```

use crate::sim::pedestrian_model::PedestrianModel;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The schema tag every crowd file carries.
pub const CROWD_SCHEMA: &str = "throng.crowd/1";

/// How a pedestrian's desired speed is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum SpeedRule {
    /// The same speed for everyone, scene units/s (the paper's v0 = 0.5).
    Fixed(f64),
    /// A factor times the pedestrian's own speed: its observed speed in a recording (the last
    /// two observed rows), its own desired speed (the scenario's v0) elsewhere.
    Observed(f64),
}

impl SpeedRule {
    /// The desired speed of a pedestrian whose own speed is `own`, scene units/s.
    pub fn speed(&self, own: f64) -> f64 {
        match *self {
            Self::Fixed(v0) => v0,
            Self::Observed(k) => k * own,
        }
    }
}

/// The SFM's free parameters (docs/reference-mode.md §3); the walls and the pair cutoff stay
/// the world's. A body radius would only rescale A (A·exp((2R − r)/B) = A·e^{2R/B}·exp(−r/B)), so
/// the paper's radius-free form is kept.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SfmCrowd {
    /// Desired speed rule.
    pub desired_speed: SpeedRule,
    /// τ, relaxation time, s.
    pub tau: f64,
    /// A, repulsion amplitude.
    pub repulsion: f64,
    /// B, repulsion length, scene units.
    pub repulsion_range: f64,
    /// Largest force norm.
    pub force_clip: f64,
    /// How the pedestrians respond to the robot, apart from each other (absent: the robot
    /// repels as any pedestrian does, with `repulsion` and `repulsion_range`). Not fitted:
    /// `throng calibrate`'s sets leave it out, and a file adds it by hand
    /// (`assets/crowds/ucy_sfm_paper_robot.toml`: the fitted crowd, the paper's response).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotResponse>,
}

/// The SFM repulsion a pedestrian feels from the robot, apart from its neighbours':
/// `A_r·exp(−r/B_r)` in place of `A·exp(−r/B)` for the robot's term, felt by the share
/// `yield_share` of the pedestrians who yield to it; the others feel the robot as one more
/// pedestrian (`A·exp(−r/B)`) (docs/realism.md §7).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotResponse {
    /// A_r, amplitude.
    pub repulsion: f64,
    /// B_r, length, scene units.
    pub range: f64,
    /// The share of pedestrians who yield to the robot, in [0, 1] (absent: 1, every one):
    /// which ones is [`yields`], without drawing from any random stream.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub yield_share: Option<f64>,
}

/// The golden ratio's fractional part, 1/φ = (√5 − 1)/2: the step of [`yields`]'s sequence.
pub const GOLDEN_STEP: f64 = 0.618_033_988_749_894_9;

/// Whether the pedestrian with agent index `i` (the robot is 0, pedestrians 1…N) is one of
/// the share `share` who yield to the robot (docs/realism.md §7):
/// ```text
/// yields(i) ⇔ frac(i · 0.6180339887…) < share
/// ```
/// The golden-ratio sequence spreads its points evenly over [0, 1) for every crowd size, so
/// the share of yielders among pedestrians 1…N is close to `share` (within 0.015 for N = 100,
/// 0.05 for N = 21) and the same pedestrians yield in every episode. `share` 1 takes every
/// pedestrian, 0 none. No random stream is drawn from, so the scenario's draws are unchanged.
pub fn yields(i: usize, share: f64) -> bool {
    (i as f64 * GOLDEN_STEP).fract() < share
}

impl RobotResponse {
    /// The paper's: the robot repels as the paper's pedestrians do (A = 3, B = 0.4), and
    /// every pedestrian responds so.
    pub fn paper() -> Self {
        Self {
            repulsion: 3.0,
            range: 0.4,
            yield_share: None,
        }
    }

    /// Whether the pedestrian with agent index `i` uses this response ([`yields`] with the
    /// set's `yield_share`, 1 where absent).
    pub fn applies_to(&self, i: usize) -> bool {
        self.yield_share.is_none_or(|s| yields(i, s))
    }

    /// Refuses a value outside `repulsion` [0, 50], `range` [0.01, 2], `yield_share` [0, 1].
    ///
    /// # Errors
    /// The value, named with its range.
    pub fn check(&self) -> Result<(), String> {
        if !(self.repulsion.is_finite() && (0.0..=50.0).contains(&self.repulsion)) {
            return Err(format!(
                "sfm.robot.repulsion = {} is outside [0, 50]",
                self.repulsion
            ));
        }
        if !(self.range.is_finite() && (0.01..=2.0).contains(&self.range)) {
            return Err(format!(
                "sfm.robot.range = {} is outside [0.01, 2]",
                self.range
            ));
        }
        if let Some(s) = self.yield_share
            && !(s.is_finite() && (0.0..=1.0).contains(&s))
        {
            return Err(format!(
                "sfm.robot.yield_share = {s} is outside [0, 1] (the share of pedestrians who yield to the robot)"
            ));
        }
        Ok(())
    }
}

/// ORCA's free parameters for pedestrians (docs/reference-mode.md §11.1 settings).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrcaCrowd {
    /// Desired (preferred) speed rule.
    pub desired_speed: SpeedRule,
    /// Time horizon τ for agents, s.
    pub time_horizon: f64,
    /// Neighbour search radius, scene units.
    pub neighbor_dist: f64,
    /// Agent radius, scene units.
    pub radius: f64,
    /// Largest speed, scene units/s.
    pub max_speed: f64,
    /// How the pedestrians avoid the robot, apart from each other (absent: as another
    /// pedestrian, ORCA's reciprocal rule). Not fitted: a file adds it by hand
    /// (`assets/crowds/ucy_orca_paper_robot.toml`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<OrcaRobotResponse>,
}

/// An ORCA pedestrian's avoidance of the robot (agent 0), apart from its neighbours'
/// (docs/realism.md §7): in its half-plane induced by the robot, the pedestrian takes the share
/// `responsibility` of the avoidance (`point = v + responsibility·u`; RVO2's reciprocal rule is
/// 1/2) and keeps `clearance` more than the combined radius. The robot's own ORCA policy is not
/// a pedestrian and never uses it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrcaRobotResponse {
    /// The share of the avoidance the pedestrian takes toward the robot, in [0, 1] (ORCA's
    /// reciprocal 0.5 by default).
    #[serde(default = "OrcaRobotResponse::reciprocal")]
    pub responsibility: f64,
    /// Extra distance added to the pedestrian–robot combined radius, scene units, in [0, 1]
    /// (0 by default).
    #[serde(default)]
    pub clearance: f64,
}

impl Default for OrcaRobotResponse {
    fn default() -> Self {
        Self {
            responsibility: Self::reciprocal(),
            clearance: 0.0,
        }
    }
}

impl OrcaRobotResponse {
    /// ORCA's reciprocal share, 1/2 (RVO2's `point = v + u/2`).
    pub fn reciprocal() -> f64 {
        0.5
    }

    /// Refuses a value outside `responsibility` [0, 1], `clearance` [0, 1].
    ///
    /// # Errors
    /// The value, named with its range.
    pub fn check(&self) -> Result<(), String> {
        if !(self.responsibility.is_finite() && (0.0..=1.0).contains(&self.responsibility)) {
            return Err(format!(
                "orca.robot.responsibility = {} is outside [0, 1] (the share of the avoidance a pedestrian takes; 0.5 is ORCA's)",
                self.responsibility
            ));
        }
        if !(self.clearance.is_finite() && (0.0..=1.0).contains(&self.clearance)) {
            return Err(format!(
                "orca.robot.clearance = {} is outside [0, 1] (scene units added to the pedestrian-robot distance)",
                self.clearance
            ));
        }
        Ok(())
    }
}

/// The anticipatory model's parameters (Karamouzas, Skinner & Guy 2014; docs/realism.md §8),
/// scene units: `assets/crowds/ttc_published.toml` holds the paper's constants.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TtcCrowd {
    /// Preferred speed rule.
    pub desired_speed: SpeedRule,
    /// k, energy scale, units² (the paper's 1.5 m²).
    pub k: f64,
    /// τ0, interaction time horizon, s (the paper's 3 s).
    pub tau0: f64,
    /// ξ, relaxation time of the driving force, s (the paper's 0.54 s).
    pub xi: f64,
    /// Largest time to collision that gives a force, s.
    pub max_ttc: f64,
    /// Neighbour horizon, units.
    pub neighbor_dist: f64,
    /// Body radius in the time to collision, units.
    pub radius: f64,
    /// Largest acceleration norm, units/s².
    pub max_accel: f64,
}

/// A pedestrian model and its parameters.
#[derive(Clone, Debug, PartialEq)]
pub enum CrowdParams {
    /// The social force model.
    Sfm(SfmCrowd),
    /// ORCA.
    Orca(OrcaCrowd),
    /// The anticipatory (time-to-collision) model.
    Ttc(TtcCrowd),
}

impl CrowdParams {
    /// Which model.
    pub fn model(&self) -> PedestrianModel {
        match self {
            Self::Sfm(_) => PedestrianModel::Sfm,
            Self::Orca(_) => PedestrianModel::Orca,
            Self::Ttc(_) => PedestrianModel::Ttc,
        }
    }

    /// The desired speed rule.
    pub fn speed_rule(&self) -> SpeedRule {
        match self {
            Self::Sfm(s) => s.desired_speed,
            Self::Orca(o) => o.desired_speed,
            Self::Ttc(t) => t.desired_speed,
        }
    }

    /// Every parameter by name and value (file order), for tables and checks.
    pub fn named_values(&self) -> Vec<(&'static str, f64)> {
        let speed = |r: SpeedRule| match r {
            SpeedRule::Fixed(v) => ("desired_speed.fixed", v),
            SpeedRule::Observed(k) => ("desired_speed.observed", k),
        };
        match self {
            Self::Sfm(s) => vec![
                speed(s.desired_speed),
                ("tau", s.tau),
                ("repulsion", s.repulsion),
                ("repulsion_range", s.repulsion_range),
                ("force_clip", s.force_clip),
            ],
            Self::Orca(o) => vec![
                speed(o.desired_speed),
                ("time_horizon", o.time_horizon),
                ("neighbor_dist", o.neighbor_dist),
                ("radius", o.radius),
                ("max_speed", o.max_speed),
            ],
            Self::Ttc(t) => vec![
                speed(t.desired_speed),
                ("k", t.k),
                ("tau0", t.tau0),
                ("xi", t.xi),
                ("max_ttc", t.max_ttc),
                ("neighbor_dist", t.neighbor_dist),
                ("radius", t.radius),
                ("max_accel", t.max_accel),
            ],
        }
    }

    /// Refuses a parameter that is not a finite number inside its bounds (an optimiser's NaN
    /// or runaway value, a typo'd file).
    ///
    /// # Errors
    /// The first parameter out of bounds, named with its bounds.
    pub fn check(&self) -> Result<(), String> {
        match self {
            Self::Sfm(SfmCrowd { robot: Some(r), .. }) => r.check()?,
            Self::Orca(OrcaCrowd { robot: Some(r), .. }) => r.check()?,
            _ => {}
        }
        for (name, v) in self.named_values() {
            let (lo, hi) = bounds(name);
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(format!(
                    "parameter {name} = {v} is outside [{lo}, {hi}] (or not a number)"
                ));
            }
        }
        Ok(())
    }

    /// The file text of these parameters, with `note` as its note line.
    pub fn to_toml(&self, note: &str) -> String {
        let file = RawCrowdFile {
            schema: CROWD_SCHEMA.to_string(),
            model: self.model(),
            note: Some(note.to_string()),
            sfm: match self {
                Self::Sfm(s) => Some(s.clone()),
                _ => None,
            },
            orca: match self {
                Self::Orca(o) => Some(o.clone()),
                _ => None,
            },
            ttc: match self {
                Self::Ttc(t) => Some(t.clone()),
                _ => None,
            },
        };
        // NOTE: plain numbers, enums and strings: serialising cannot fail.
        toml::to_string(&file).unwrap_or_default()
    }
}

/// Bounds every parameter must lie in (scene units): wide enough for any crowd a recording
/// suggests, narrow enough that a simulation stays finite.
pub fn bounds(name: &str) -> (f64, f64) {
    match name {
        "desired_speed.fixed" => (0.0, 3.0),
        "desired_speed.observed" => (0.0, 3.0),
        "tau" => (0.05, 5.0),
        "repulsion" => (0.0, 50.0),
        "repulsion_range" => (0.005, 3.0),
        "force_clip" => (0.1, 20.0),
        "time_horizon" => (0.05, 20.0),
        "neighbor_dist" => (0.1, 20.0),
        "radius" => (0.0, 1.0),
        "max_speed" => (0.05, 5.0),
        "k" => (0.0, 20.0),
        "tau0" => (0.1, 30.0),
        "xi" => (0.05, 5.0),
        "max_ttc" => (0.1, 60.0),
        "max_accel" => (0.1, 50.0),
        _ => (f64::NEG_INFINITY, f64::INFINITY),
    }
}

/// The file as serde reads it.
#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCrowdFile {
    schema: String,
    model: PedestrianModel,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    note: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sfm: Option<SfmCrowd>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    orca: Option<OrcaCrowd>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ttc: Option<TtcCrowd>,
}

/// A refused crowd file: one line naming the file and the problem.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", .path.display())]
pub struct CrowdFileError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong, and the fix.
    pub problem: String,
}

/// Reads crowd parameters from TOML text (`path` names it in errors).
///
/// # Errors
/// Broken TOML, an unknown key, a wrong schema tag, a missing or extra model table, a value out
/// of bounds.
pub fn parse_crowd_params(text: &str, path: &Path) -> Result<CrowdParams, CrowdFileError> {
    let err = |problem: String| CrowdFileError {
        path: path.to_path_buf(),
        problem,
    };
    let raw: RawCrowdFile = toml::from_str(text).map_err(|e| {
        let (line, message) = crate::sim::read_file::toml_error_line(text, &e);
        err(format!("line {line}: {message}"))
    })?;
    if raw.schema != CROWD_SCHEMA {
        return Err(err(format!(
            "schema is '{}', expected '{CROWD_SCHEMA}'",
            raw.schema.escape_debug()
        )));
    }
    let params = match (raw.model, raw.sfm, raw.orca, raw.ttc) {
        (PedestrianModel::Sfm, Some(s), None, None) => CrowdParams::Sfm(s),
        (PedestrianModel::Orca, None, Some(o), None) => CrowdParams::Orca(o),
        (PedestrianModel::Ttc, None, None, Some(t)) => CrowdParams::Ttc(t),
        (m, ..) => {
            let want = m.to_string();
            return Err(err(format!(
                "model = \"{want}\" needs exactly one [{want}] table and no other model's"
            )));
        }
    };
    params.check().map_err(err)?;
    Ok(params)
}

/// Reads a crowd file.
///
/// # Errors
/// The file cannot be read, or [`parse_crowd_params`] refuses it.
pub fn load_crowd_params(path: &Path) -> Result<CrowdParams, CrowdFileError> {
    let text = crate::sim::read_file::read_regular_to_string(path).map_err(|e| CrowdFileError {
        path: path.to_path_buf(),
        problem: format!("cannot read the crowd file: {e}"),
    })?;
    parse_crowd_params(&text, path)
}

/// A crowd parameter set read from its file, as `--crowd` names it: the path (for the
/// commands that make a run again) and the set.
#[derive(Clone, Debug, PartialEq)]
pub struct CrowdFile {
    /// The file, as given.
    pub path: PathBuf,
    /// Its parameters.
    pub params: std::sync::Arc<CrowdParams>,
}

/// Reads a crowd parameter file, keeping its path.
///
/// # Errors
/// As [`load_crowd_params`].
pub fn load_crowd_file(path: &Path) -> Result<CrowdFile, CrowdFileError> {
    Ok(CrowdFile {
        path: path.to_path_buf(),
        params: std::sync::Arc::new(load_crowd_params(path)?),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each case's text (changed from every `good` text) is refused in one line that names the
    /// file and contains its needle.
    fn refused_in_one_line(cases: &[(String, &str)], good: &[&str]) {
        for (text, needle) in cases {
            assert!(
                good.iter().all(|g| g != text),
                "{needle}: the case changes nothing"
            );
            let e = parse_crowd_params(text, Path::new("c.toml"))
                .unwrap_err()
                .to_string();
            assert!(e.contains(needle) && e.starts_with("c.toml: "), "{e}");
            assert!(!e.contains('\n'), "{e}");
        }
    }

    #[test]
    fn a_written_file_reads_back_the_same() {
        for p in [
            CrowdParams::Sfm(SfmCrowd::paper()),
            CrowdParams::Orca(OrcaCrowd {
                desired_speed: SpeedRule::Observed(1.1),
                ..OrcaCrowd::paper()
            }),
            CrowdParams::Ttc(TtcCrowd::paper()),
        ] {
            let text = p.to_toml("test");
            assert_eq!(parse_crowd_params(&text, Path::new("x.toml")).unwrap(), p);
        }
    }

    #[test]
    fn the_share_of_yielders_in_a_crowd_of_100_is_the_setting() {
        for k in 0..=100 {
            let share = k as f64 / 100.0;
            let n = (1..=100).filter(|&i| yields(i, share)).count();
            assert!((n as f64 / 100.0 - share).abs() <= 0.02, "{share}: {n}");
        }
        // 0 takes nobody, 1 everybody, the robot's index included
        assert!((0..1000).all(|i| yields(i, 1.0) && !yields(i, 0.0)));
        // a share of a set: absent is every pedestrian
        let r = RobotResponse::paper();
        assert!((1..100).all(|i| r.applies_to(i)));
    }

    #[test]
    fn robot_tables_read_back_and_bad_values_are_one_line() {
        let sfm = CrowdParams::Sfm(SfmCrowd {
            robot: Some(RobotResponse {
                yield_share: Some(0.5),
                ..RobotResponse::paper()
            }),
            ..SfmCrowd::paper()
        });
        let orca = CrowdParams::Orca(OrcaCrowd {
            robot: Some(OrcaRobotResponse {
                responsibility: 1.0,
                clearance: 0.1,
            }),
            ..OrcaCrowd::paper()
        });
        for p in [&sfm, &orca] {
            let text = p.to_toml("t");
            assert_eq!(&parse_crowd_params(&text, Path::new("x.toml")).unwrap(), p);
        }
        // an empty [orca.robot] is ORCA's reciprocal rule and no clearance
        let bare = orca.to_toml("t");
        let bare = bare
            .replace("responsibility = 1.0\n", "")
            .replace("clearance = 0.1\n", "");
        let CrowdParams::Orca(o) = parse_crowd_params(&bare, Path::new("x.toml")).unwrap() else {
            panic!("an ORCA set")
        };
        assert_eq!(o.robot, Some(OrcaRobotResponse::default()));
        let (s, o) = (sfm.to_toml("t"), orca.to_toml("t"));
        let cases = [
            (
                s.replace("yield_share = 0.5", "yield_share = -0.1"),
                "yield_share",
            ),
            (
                s.replace("yield_share = 0.5", "yield_share = 1.5"),
                "yield_share",
            ),
            (
                s.replace("yield_share = 0.5", "yield_share = nan"),
                "yield_share",
            ),
            (s.replace("yield_share = 0.5", "yield = 0.5"), "yield"),
            (
                o.replace("responsibility = 1.0", "responsibility = -1"),
                "responsibility",
            ),
            (
                o.replace("responsibility = 1.0", "responsibility = 1.01"),
                "responsibility",
            ),
            (
                o.replace("responsibility = 1.0", "responsibility = nan"),
                "responsibility",
            ),
            (
                o.replace("clearance = 0.1", "clearance = -0.1"),
                "clearance",
            ),
            (o.replace("clearance = 0.1", "clearance = inf"), "clearance"),
            (o.replace("clearance = 0.1", "clearence = 0.1"), "clearence"),
        ];
        refused_in_one_line(&cases, &[s.as_str(), o.as_str()]);
    }

    #[test]
    fn bad_ttc_values_are_one_line_each() {
        let good = CrowdParams::Ttc(TtcCrowd::paper()).to_toml("n");
        let cases = [
            (good.replace("tau0 = 3.0", "tau0 = 0.0"), "tau0"),
            (good.replace("k = 0.375", "k = -1.0"), "parameter k"),
            (good.replace("xi = 0.54", "xi = nan"), "xi"),
            (good.replace("max_ttc = 5.0", "max_ttc = 1e9"), "max_ttc"),
            (
                good.replace("max_accel = 5.0", "max_accel = 0.0"),
                "max_accel",
            ),
            (good.replace("radius = 0.15", "radius = 3.0"), "radius"),
            (good.replace("xi = 0.54", "ksi = 0.54"), "ksi"),
            (good.replace("model = \"ttc\"", "model = \"sfm\""), "[sfm]"),
            (good.replace("[ttc]", "[orca]"), "unknown field `k`"),
        ];
        refused_in_one_line(&cases, &[good.as_str()]);
    }

    #[test]
    fn bad_files_are_one_line_naming_the_problem() {
        let good = CrowdParams::Sfm(SfmCrowd::paper()).to_toml("n");
        let cases = [
            (good.replace("tau", "taux"), "taux"),
            (good.replace("throng.crowd/1", "throng.crowd/9"), "schema"),
            (good.replace("tau = 0.5", "tau = nan"), "tau"),
            (good.replace("tau = 0.5", "tau = 1e9"), "tau"),
            (
                good.replace("model = \"sfm\"", "model = \"orca\""),
                "[orca]",
            ),
        ];
        refused_in_one_line(&cases, &[good.as_str()]);
    }
}
