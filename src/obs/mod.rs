//! The density-invariant observation (SPEC §8): ego features, distance-sorted K-nearest slots
//! with the K-cap, and bounded crowd summaries, 115 floats in the world frame.

pub mod crowd_summaries;
pub mod ego;
pub mod knn_slots;
pub mod layout;
pub mod normalize;

pub use knn_slots::KnnSlots;
pub use layout::{OBS_DIM, Observation};
pub use normalize::ObsNormalizer;

use crate::sim::resources::CrowdSnapshot;
use bevy_ecs::prelude::*;
use glam::{DVec2, Vec2};
use layout::MAX_SLOTS;

/// Observation switches; the defaults are the reference's (K-cap 16, sorted).
#[derive(Resource, Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObsConfig {
    /// Which neighbours fill the slots (the K-cap and sort ablations, SPEC §8).
    pub slots: KnnSlots,
}

impl Default for ObsConfig {
    fn default() -> Self {
        Self {
            slots: KnnSlots {
                k_cap: layout::DEFAULT_K_CAP,
                sort_by_distance: true,
            },
        }
    }
}

/// The latest observation of a world, written by [`build_observation`].
#[derive(Resource, Clone, Copy, Debug, PartialEq)]
pub struct CurrentObservation(pub Observation);

impl Default for CurrentObservation {
    fn default() -> Self {
        Self([0.0; OBS_DIM])
    }
}

/// The observation of a post-step snapshot (SPEC §8). Inactive slots are never observed.
pub fn observe(snap: &CrowdSnapshot, cfg: &ObsConfig) -> Observation {
    let mut out = [0.0f32; OBS_DIM];
    let p = snap.robot_pos;
    let v = snap.robot_vel;
    ego::fill_ego(&mut out, p, v, snap.goal);

    let mut rel_pos = [Vec2::ZERO; MAX_SLOTS];
    let mut rel_vel = [Vec2::ZERO; MAX_SLOTS];
    let mut away = [DVec2::ZERO; MAX_SLOTS];
    let mut rel_vel64 = [DVec2::ZERO; MAX_SLOTS];
    let mut dist = [0.0f64; MAX_SLOTS];
    let mut n = 0;
    for j in 0..snap.ped_pos.len() {
        if !snap.ped_active[j] || n == MAX_SLOTS {
            continue;
        }
        let (q, vq) = (snap.ped_pos[j], snap.ped_vel[j]);
        rel_pos[n] = q - p;
        rel_vel[n] = vq - v;
        // REFERENCE: the crowd scalars are computed in f64 (SPEC §1.4).
        away[n] = p.as_dvec2() - q.as_dvec2();
        rel_vel64[n] = vq.as_dvec2() - v.as_dvec2();
        dist[n] = away[n].length();
        n += 1;
    }
    knn_slots::fill_knn_slots(&mut out, &rel_pos[..n], &rel_vel[..n], cfg.slots);
    crowd_summaries::fill_crowd_summaries(
        &mut out,
        &away[..n],
        &rel_vel64[..n],
        &dist[..n],
        v.as_dvec2(),
    );
    nan_to_num(&mut out);
    out
}

/// REFERENCE: `nan_to_num(obs, nan=10, posinf=10, neginf=−10)` (SPEC §8).
pub fn nan_to_num(obs: &mut [f32]) {
    for x in obs.iter_mut() {
        if x.is_nan() || *x == f32::INFINITY {
            *x = 10.0;
        } else if *x == f32::NEG_INFINITY {
            *x = -10.0;
        }
    }
}

/// Builds the observation of the world's post-step snapshot.
pub fn build_observation(
    snap: Res<CrowdSnapshot>,
    cfg: Res<ObsConfig>,
    mut obs: ResMut<CurrentObservation>,
) {
    obs.0 = observe(&snap, &cfg);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inactive_pedestrians_are_never_observed() {
        let snap = CrowdSnapshot {
            robot_pos: Vec2::ZERO,
            robot_vel: Vec2::ZERO,
            goal: Vec2::new(1.0, 0.0),
            ped_pos: vec![Vec2::new(0.5, 0.0), Vec2::new(0.4, 0.0)],
            ped_vel: vec![Vec2::ZERO; 2],
            ped_active: vec![true, false],
        };
        let obs = observe(&snap, &ObsConfig::default());
        assert_eq!(obs[layout::slot(0, 0)], 0.5);
        assert_eq!(obs[layout::slot(1, 0)], 10.0);
        assert_eq!(obs[layout::ACTIVE_FRACTION], 1.0 / 24.0);
        assert_eq!(obs[layout::GOAL_DIST], 1.0);
    }
}
