//! The reactive hand-over of a replay (`reactive = { model, radius }`): a recorded pedestrian
//! near the robot leaves its track and is steered by SFM or ORCA toward where its track goes,
//! so that it sees, avoids and gets pushed by the robot; it rejoins its track once the robot
//! is away and it is back on it.
//!
//! The rule, per slot, after every step (and at the episode's start):
//! - **hand-over**: a pedestrian on its track whose recorded position is within `radius` of
//!   the robot becomes reactive, from its recorded state;
//! - **steering**: a reactive pedestrian's goal is its recorded position [`LOOKAHEAD_S`] ahead
//!   ([`lookahead_goal`]) and its desired speed the pace that reaches it in that time
//!   ([`catch_up_speed`]), so on its track it walks at its recorded pace and behind it catches up;
//! - **rejoin**: it goes back on its track when both its own and its recorded position are
//!   farther than `radius` from the robot and it is within [`REJOIN_TOLERANCE`] body radii of
//!   its recorded position (the jump back is at most that);
//! - a track that ends frees its slot, reactive or not (the pedestrian leaves the scene when
//!   the recorded one does).

use super::spec::{ReactiveSpec, ReplaySpec};
use glam::Vec2;

/// How far ahead on its track a reactive pedestrian steers, s.
pub const LOOKAHEAD_S: f64 = 1.0;

/// A reactive pedestrian rejoins its track within this many body radii of it.
pub const REJOIN_TOLERANCE: f32 = 0.5;

/// The fastest a reactive pedestrian walks to catch up, m/s (before scaling): the walkers'
/// 90th-percentile speed of the UCY scenes is 1.1–2.0 m/s (`docs/scenario-files.md`, Clocks).
pub const MAX_CATCH_UP_SPEED_M_S: f64 = 2.0;

/// Whether a slot's pedestrian walks its track or is steered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SlotMode {
    /// Its position is the recording's.
    #[default]
    OnTrack,
    /// The reactive model steers it.
    Reactive,
}

/// The slot's mode after this step, from the robot's position `robot`, the pedestrian's own
/// position `own` and its recorded one `recorded` (see the module's rule).
pub fn next_mode(
    mode: SlotMode,
    spec: &ReactiveSpec,
    body_radius: f32,
    robot: Vec2,
    own: Vec2,
    recorded: Vec2,
) -> SlotMode {
    match mode {
        SlotMode::OnTrack if recorded.distance(robot) <= spec.radius => SlotMode::Reactive,
        SlotMode::Reactive
            if recorded.distance(robot) > spec.radius
                && own.distance(robot) > spec.radius
                && own.distance(recorded) <= REJOIN_TOLERANCE * body_radius =>
        {
            SlotMode::OnTrack
        }
        m => m,
    }
}

/// A reactive pedestrian's goal: track `k`'s recorded position [`LOOKAHEAD_S`] after `t`
/// (its last point near its end), scene units.
pub fn lookahead_goal(spec: &ReplaySpec, k: usize, t: f64) -> Vec2 {
    let track = &spec.recording.tracks[k];
    let ahead = (t + LOOKAHEAD_S).min(track.last());
    spec.scene_position(k, ahead)
        .unwrap_or_else(|| spec.to_scene(track.points[track.points.len() - 1]))
}

/// A reactive pedestrian's desired speed, the pace that reaches its goal `g` from `p` in the
/// look-ahead time, capped:
/// ```text
/// v0 = min(|g − p| / T_ahead, s · v_max)
/// ```
pub fn catch_up_speed(p: Vec2, g: Vec2, scale: f64) -> f64 {
    (p.distance(g) as f64 / LOOKAHEAD_S).min(MAX_CATCH_UP_SPEED_M_S * scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::pedestrian_model::PedestrianModel;

    const SPEC: ReactiveSpec = ReactiveSpec {
        model: PedestrianModel::Sfm,
        radius: 0.5,
    };

    #[test]
    fn hands_over_inside_the_radius_only() {
        let robot = Vec2::ZERO;
        let near = Vec2::new(0.5, 0.0);
        let far = Vec2::new(0.51, 0.0);
        let m = |r| next_mode(SlotMode::OnTrack, &SPEC, 0.15, robot, r, r);
        assert_eq!(m(near), SlotMode::Reactive);
        assert_eq!(m(far), SlotMode::OnTrack);
    }

    #[test]
    fn rejoins_only_away_from_the_robot_and_back_on_track() {
        let robot = Vec2::ZERO;
        let m = |own, rec| next_mode(SlotMode::Reactive, &SPEC, 0.2, robot, own, rec);
        // back on its track, robot away: rejoins
        assert_eq!(
            m(Vec2::new(1.0, 0.05), Vec2::new(1.0, 0.0)),
            SlotMode::OnTrack
        );
        // off its track by more than half a radius: stays reactive
        assert_eq!(
            m(Vec2::new(1.0, 0.11), Vec2::new(1.0, 0.0)),
            SlotMode::Reactive
        );
        // its recorded position is still near the robot: stays reactive
        assert_eq!(
            m(Vec2::new(0.45, 0.0), Vec2::new(0.45, 0.0)),
            SlotMode::Reactive
        );
    }

    #[test]
    fn catch_up_speed_is_the_pace_then_the_cap() {
        let p = Vec2::ZERO;
        assert!((catch_up_speed(p, Vec2::new(0.6, 0.0), 0.5) - 0.6).abs() < 1e-6);
        assert_eq!(catch_up_speed(p, Vec2::new(3.0, 0.0), 0.5), 1.0);
    }
}
