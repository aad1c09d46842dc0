//! Every Rerun name a recording uses: timelines, entity paths and the application id.
//!
//! The entity paths are the data model. Each group is one subtree, so a user can hide or show it
//! with one click in the viewer's blueprint panel:
//! ```text
//! world/                      y-up flip (static transform); everything below is in metres
//!   arena                     static boxes: spawn box ±1.1, soft SFM wall ±1.5, hard clamp ±2
//!   goal                      the robot's goal (static)
//!   robot/{body, trail/{00..}, velocity, action_force, orca_velocity, heading}
//!   robot/zones               d_I, d_P and r_s: three circles around the robot
//!   robots/{k}/{body, goal, zones, trail}   several robots (docs/multi-robot.md), one colour each
//!   pedestrians/{bodies, trails/{00..}, velocity, sfm_force, goals}   one instance per pedestrian
//! obs/slots                   robot → the K-cap encoded neighbours, labelled k0…k15
//! reward/env                  r_env and its terms   (one series each: see REWARD_ENV_SERIES)
//! reward/phi                  Φ(s_t) and its terms  (REWARD_PHI_SERIES)
//! reward/r_pss                r_pss
//! reward/density              η and n_t(r_s)
//! metrics/robot               speed, min distance, distance to goal
//! metrics/contact             collisions C_t, freezing (0/1)
//! metrics/base                a non-holonomic base's achieved and commanded (v, ω)
//! events                      text log: contacts, freezing, goal, timeout, metadata
//! episode/summary             markdown: metadata, outcome, replay command (static)
//! ```
//! Trails are growing line strips cut into blocks of 50 steps (`trail/00`, `trail/01`, …);
//! hiding `trail` hides them all. Two timelines: `step` (sequence; 0 is the state after reset) and `sim_time` (duration,
//! `step · dt`).

/// Parent of every robot of a several-robot recording (docs/multi-robot.md): robot k's subtree
/// is [`team_robot`]`(k, leaf)` with leaves `body`, `goal`, `zones` and `trail`.
pub const TEAM_ROBOTS: &str = "world/robots";

/// Robot `k`'s entity `leaf` in a several-robot recording: `world/robots/{k}/{leaf}`.
pub fn team_robot(k: usize, leaf: &str) -> String {
    format!("{TEAM_ROBOTS}/{k}/{leaf}")
}

/// Application id of every throng recording.
pub const APP_ID: &str = "throng";

/// Sequence timeline: the step index, 0 = the state after reset.
pub const STEP: &str = "step";
/// Duration timeline: simulated seconds, `step · dt`.
pub const SIM_TIME: &str = "sim_time";

/// Root of the 2-D scene; carries the static y-up flip.
pub const WORLD: &str = "world";
/// The arena's boxes (static): the random scenario's spawn and goal box ±1.1 m, the soft SFM
/// wall ±1.5 m, the hard clamp of active agents ±2 m.
pub const ARENA: &str = "world/arena";
/// Static obstacles of a scenario file (static line strips, closed outlines for solids).
pub const OBSTACLES: &str = "world/obstacles";
/// The robot's goal.
pub const GOAL: &str = "world/goal";

/// The robot's body (radius 0.15 m), coloured by proxemic state.
pub const ROBOT_BODY: &str = "world/robot/body";
/// The robot's path so far: growing line strips in blocks, [`trail_block`]`(ROBOT_TRAIL, b)`.
pub const ROBOT_TRAIL: &str = "world/robot/trail";
/// The robot's velocity (arrow = v · 1 s).
pub const ROBOT_VELOCITY: &str = "world/robot/velocity";
/// The action force chosen in this state, 2.5·(a2 − a1, a4 − a3) N (arrow = F · 0.2 s²/kg).
pub const ROBOT_ACTION_FORCE: &str = "world/robot/action_force";
/// The ORCA policy's chosen velocity v_orca in this state (arrow = v · 1 s).
pub const ROBOT_ORCA_VELOCITY: &str = "world/robot/orca_velocity";
/// A non-holonomic robot's heading (arrow of 0.3 m along it).
pub const ROBOT_HEADING: &str = "world/robot/heading";
/// The robot's proxemic zones: three circles, intimate d_I = 0.3 m, personal d_P = 0.5 m and
/// the density radius r_s = 2·d_P = 1.0 m (n_t counts pedestrians inside it), in that order.
pub const ROBOT_ZONES: &str = "world/robot/zones";

/// The reward's personal-space cost around the robot: grid points within r_s of the robot
/// where the cost is positive, coloured from yellow (low) to red (high).
pub const ROBOT_COST_FIELD: &str = "world/robot/cost_field";

/// Parent of everything about pedestrians.
pub const PEDESTRIANS: &str = "world/pedestrians";
/// Pedestrian bodies (radius 0.15 m), labelled `p{slot}`, coloured by proxemic state.
pub const PED_BODIES: &str = "world/pedestrians/bodies";
/// Pedestrian paths so far: growing line strips in blocks, [`trail_block`]`(PED_TRAILS, b)`.
pub const PED_TRAILS: &str = "world/pedestrians/trails";
/// A recorded crowd's paths ahead: where each recorded pedestrian was going to walk (replays).
pub const PED_RECORDED_AHEAD: &str = "world/pedestrians/recorded_ahead";
/// Pedestrian velocities (arrow = v · 1 s).
pub const PED_VELOCITY: &str = "world/pedestrians/velocity";
/// Social force on each pedestrian in this state (what steers its next step; arrow = F · 0.25).
pub const PED_SFM_FORCE: &str = "world/pedestrians/sfm_force";
/// Pedestrian goals (static).
pub const PED_GOALS: &str = "world/pedestrians/goals";

/// Root of the observation overlay; carries the same y-up flip as [`WORLD`].
pub const OBS: &str = "obs";
/// Lines from the robot to the neighbours in the observation slots, labelled `k{slot}`.
pub const OBS_SLOTS: &str = "obs/slots";
/// The lidar rays of a scenario file with `[observation] lidar`: one segment per ray from the
/// robot to its reading, red where it hit something, grey at full range.
pub const OBS_LIDAR: &str = "obs/lidar";

/// Root of the reward time series.
pub const REWARD: &str = "reward";
/// Root of the robot metrics time series.
pub const METRICS: &str = "metrics";
/// Text log of episode events.
pub const EVENTS: &str = "events";
/// Markdown summary of the episode (static).
pub const EPISODE_SUMMARY: &str = "episode/summary";
/// Property name (under the recording's properties) of the episode metadata.
pub const EPISODE_PROPERTY: &str = "episode";

/// r_env and its terms, one series per instance.
pub const REWARD_ENV: &str = "reward/env";
/// The series of [`REWARD_ENV`], in instance order.
pub const REWARD_ENV_SERIES: [&str; 6] = [
    "time",
    "distance",
    "goal",
    "collision",
    "intrusion",
    "r_env",
];
/// Φ(s_t) and its terms (social terms with the sign they enter Φ), one series per instance.
pub const REWARD_PHI: &str = "reward/phi";
/// The series of [`REWARD_PHI`], in instance order.
pub const REWARD_PHI_SERIES: [&str; 4] = ["progress", "-intimate", "-personal", "phi"];
/// r_pss (before β3).
pub const REWARD_PSS: &str = "reward/r_pss";
/// η(n_t) and n_t(r_s).
pub const REWARD_DENSITY: &str = "reward/density";
/// The series of [`REWARD_DENSITY`], in instance order.
pub const REWARD_DENSITY_SERIES: [&str; 2] = ["eta", "n_near"];
/// Robot speed (m/s), minimum centre distance (m), distance to the goal (m).
pub const METRICS_ROBOT: &str = "metrics/robot";
/// The series of [`METRICS_ROBOT`], in instance order.
pub const METRICS_ROBOT_SERIES: [&str; 3] = ["speed", "min_dist", "dist_to_goal"];
/// Pedestrians in contact C_t and freezing (1 while frozen).
pub const METRICS_CONTACT: &str = "metrics/contact";
/// The series of [`METRICS_CONTACT`], in instance order.
pub const METRICS_CONTACT_SERIES: [&str; 2] = ["collisions", "freezing"];

/// The robot's minimum positive time-to-collision over pedestrians, s (NaN when none).
pub const METRICS_TTC: &str = "metrics/ttc";
/// A non-holonomic base's achieved (v, ω) and what the action commanded before the
/// acceleration limits (m/s, rad/s).
pub const METRICS_BASE: &str = "metrics/base";
/// The series of [`METRICS_BASE`], in instance order.
pub const METRICS_BASE_SERIES: [&str; 4] = ["v", "w", "v_cmd", "w_cmd"];

/// `{trail}/{b:02}`: block `b` of a trail (steps `b·B ..= (b+1)·B`).
pub fn trail_block(trail: &str, b: usize) -> String {
    format!("{trail}/{b:02}")
}

/// File name of one episode's recording: `{label}_n{N}_s{seed}_e{ep}.rrd`, the label's last path
/// component with characters other than letters, digits, `-` and `_` replaced by `_`.
pub fn episode_file_name(policy: &str, density: usize, seed: u64, episode: usize) -> String {
    let last = std::path::Path::new(policy.trim_end_matches('/'))
        .file_stem()
        .map_or_else(|| policy.to_string(), |s| s.to_string_lossy().into_owned());
    format!(
        "{}_n{density}_s{seed}_e{episode}.rrd",
        crate::eval::output_files::plain_name(&last)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_follow_the_convention() {
        assert_eq!(episode_file_name("orca", 21, 42, 7), "orca_n21_s42_e7.rrd");
        assert_eq!(trail_block(ROBOT_TRAIL, 3), "world/robot/trail/03");
        assert!(ROBOT_ZONES.starts_with(WORLD) && ROBOT_COST_FIELD.starts_with(WORLD));
        assert!(METRICS_TTC.starts_with(METRICS));
        assert!(PED_BODIES.starts_with(PEDESTRIANS) && PEDESTRIANS.starts_with(WORLD));
    }
}
