//! Why an environment could not be built; each message names the problem and the fix.

use crate::sim::builtin_scenarios::Scenario;

/// A rejected environment configuration.
#[non_exhaustive]
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EnvError {
    /// More pedestrian slots than the observation supports.
    #[error("{n} pedestrians exceed the observation's {max} slots; use at most {max}")]
    TooManyPedestrians {
        /// Requested slots.
        n: usize,
        /// The limit (24).
        max: usize,
    },
    /// A scenario that needs pedestrians was given none.
    #[error(
        "scenario '{scenario}' needs at least one pedestrian; use N ≥ 1 (only 'random' runs empty)"
    )]
    EmptyCrowd {
        /// The scenario.
        scenario: Scenario,
    },
    /// The density range is empty or exceeds the slots.
    #[error("density range {min}..={max} does not fit {slots} slots; use 1 ≤ min ≤ max ≤ slots")]
    BadDensityRange {
        /// Smallest active count.
        min: usize,
        /// Largest active count.
        max: usize,
        /// Pedestrian slots.
        slots: usize,
    },
    /// The K-cap exceeds the observation slots.
    #[error("k_cap = {k_cap} exceeds the {max} observation slots; use at most {max}")]
    KCapTooLarge {
        /// Requested cap.
        k_cap: usize,
        /// The limit (24).
        max: usize,
    },
    /// A protocol's speed cap on a robot base with its own speed limit.
    #[error(
        "protocol {protocol} caps the holonomic robot's speed, but this robot is a {base} base with its own limits (docs/kinematics.md); use the holonomic base, or a profile with speed_cap = \"none\""
    )]
    SpeedCapWithBase {
        /// The profile's name.
        protocol: String,
        /// The base.
        base: String,
    },
    /// A task list given for a scenario that is not a recorded crowd's replay.
    #[error(
        "a task list gives a recorded crowd's episodes, but scenario {scenario} is not a replay; pass a replay scenario such as assets/scenarios/real_crowds/zara01.toml"
    )]
    TasksWithoutReplay {
        /// The scenario's name.
        scenario: String,
    },
    /// The episode length is zero.
    #[error("max_steps must be at least 1")]
    ZeroEpisodeLength,
    /// A scenario mix that cannot be parsed.
    #[error(
        "bad scenario mix '{mix}': {reason}; write e.g. 'random:0.5,circle:0.5' or 'file:assets/scenarios/doorway.toml:0.5,random:0.5'"
    )]
    BadScenarioMix {
        /// The mix as given.
        mix: String,
        /// What is wrong.
        reason: String,
    },
    /// A crowd parameter set given for a scenario file, which names its own.
    #[error(
        "a crowd parameter set applies to the built-in scenarios, but {file} is a scenario file; name the set in the file as [crowd] params instead"
    )]
    CrowdWithFile {
        /// The file's name.
        file: String,
    },
    /// A crowd parameter set of another model than the env's pedestrians.
    #[error(
        "the crowd parameter set is for {params} pedestrians but the env's pedestrians are {pedestrians}; use a set of their model"
    )]
    CrowdModel {
        /// The set's model.
        params: crate::sim::pedestrian_model::PedestrianModel,
        /// The env's model.
        pedestrians: crate::sim::pedestrian_model::PedestrianModel,
    },
    /// A crowd parameter out of its bounds.
    #[error("crowd parameters: {reason}")]
    BadCrowd {
        /// Which parameter, with its bounds.
        reason: String,
    },
    /// A robot base's limit is not a positive number.
    #[error("robot kinematics: {reason}")]
    BadKinematics {
        /// What is wrong, naming the value.
        reason: String,
    },
    /// A robot count outside 1..=8.
    #[error("{robots} robots requested; use 1 ≤ --robots ≤ {max}")]
    RobotCount {
        /// Requested robots.
        robots: usize,
        /// The limit (8).
        max: usize,
    },
    /// Several robots in a configuration that supports only one.
    #[error(
        "{robots} robots need {what}; use --robots 1 for this configuration, or change it (docs/multi-robot.md)"
    )]
    RobotsUnsupported {
        /// Requested robots.
        robots: usize,
        /// What several robots need.
        what: &'static str,
    },
    /// A step's actions do not name each robot still in the episode exactly once.
    #[error(
        "{problem} robot_{robot}; give one action for each robot still in the episode (robot_0 … robot_{last})"
    )]
    BadRobotAction {
        /// The robot named.
        robot: usize,
        /// What is wrong: "no action for", "an action for the finished", "an action for the unknown", "two actions for".
        problem: &'static str,
        /// The last robot index.
        last: usize,
    },
    /// A scenario file's `[[robots]]` rules that cannot place K robots.
    #[error(
        "{file}: the {what} of robot {robot} finds no free place for {robots} robots (the file's robot, its pedestrians and the other robots placed first); give robot {robot} a larger region in [[robots]], or use fewer robots"
    )]
    RobotsDoNotFit {
        /// The file's name.
        file: String,
        /// Requested robots.
        robots: usize,
        /// The robot that found no place.
        robot: usize,
        /// `start` or `goal`.
        what: &'static str,
    },
    /// A step after every robot has finished.
    #[error("every robot has finished this episode; call reset before stepping again")]
    EpisodeOver,
}
