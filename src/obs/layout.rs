//! The 115 indices of the observation vector (docs/reference-mode.md §8, `FIXED_OBS_DIM`).

/// Ego features: velocity (2), position (2), goal direction (2), goal distance (1).
pub const EGO_DIM: usize = 7;
/// Features per neighbour slot: relative position (2), relative velocity (2).
pub const SLOT_DIM: usize = 4;
/// Neighbour slots K_max (`MAX_NPCS`).
pub const MAX_SLOTS: usize = 24;
/// Filled slots K_cap of the reference (`k_obs_cap`).
pub const DEFAULT_K_CAP: usize = 16;
/// Crowd scalars.
pub const SCALAR_DIM: usize = 12;
/// Total dimension: 7 + 24·4 + 12 = 115.
pub const OBS_DIM: usize = EGO_DIM + MAX_SLOTS * SLOT_DIM + SCALAR_DIM;
/// Action dimension (MPE's 5-d continuous action, docs/reference-mode.md §2): what every policy answers an
/// observation with.
pub const ACTION_DIM: usize = 5;

/// Robot velocity (x, y).
pub const VEL: usize = 0;
/// Robot position (x, y).
pub const POS: usize = 2;
/// Unit goal direction (x, y).
pub const GOAL_DIR: usize = 4;
/// Goal distance.
pub const GOAL_DIST: usize = 6;
/// First slot feature.
pub const SLOTS: usize = EGO_DIM;
/// First crowd scalar.
pub const SCALARS: usize = SLOTS + MAX_SLOTS * SLOT_DIM;
/// Pressure P.
pub const PRESSURE: usize = SCALARS;
/// Alignment A.
pub const ALIGNMENT: usize = SCALARS + 1;
/// Risk 1/(d_min + 0.1).
pub const RISK: usize = SCALARS + 2;
/// J1..J3, inverse distances of the three nearest.
pub const NEAREST: usize = SCALARS + 3;
/// Zone fractions L_0.3, L_0.5, L_1.0.
pub const ZONES: usize = SCALARS + 6;
/// Active fraction N/24.
pub const ACTIVE_FRACTION: usize = SCALARS + 9;
/// Mean relative velocity (x, y).
pub const MEAN_REL_VEL: usize = SCALARS + 10;

/// Index of feature `f` (0..4) of slot `k`.
pub const fn slot(k: usize, f: usize) -> usize {
    SLOTS + k * SLOT_DIM + f
}

/// Padding of an unused slot: (10, 10, 0, 0).
pub const SLOT_PADDING: [f32; SLOT_DIM] = [10.0, 10.0, 0.0, 0.0];

/// A raw (unnormalised) observation.
pub type Observation = [f32; OBS_DIM];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_adds_up_to_115() {
        assert_eq!(OBS_DIM, 115);
        assert_eq!(PRESSURE, 103);
        assert_eq!(MEAN_REL_VEL, 113);
        assert_eq!(slot(23, 3), 102);
    }
}
