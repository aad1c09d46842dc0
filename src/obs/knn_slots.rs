//! Distance-sorted K-nearest neighbour slots with the K-cap (docs/reference-mode.md §8, indices 7–102).

use super::layout::{MAX_SLOTS, SLOT_DIM, SLOT_PADDING, slot};
use crate::sim::math::norm_f32;
use glam::Vec2;

/// Clip of the relative position, m.
pub const REL_POS_CLIP: f32 = 10.0;
/// Clip of the relative velocity, m/s.
pub const REL_VEL_CLIP: f32 = 5.0;

/// Which neighbours fill the slots.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct KnnSlots {
    /// K_cap: slots filled (≤ 24); the rest keep the padding.
    pub k_cap: usize,
    /// Sort by unclipped centre distance (stable); otherwise NPC index order.
    pub sort_by_distance: bool,
}

/// Fills the 24 slots from the active neighbours (`rel_pos = q − p`, `rel_vel = v_q − v`, f32, in
/// NPC index order):
/// ```text
/// slot k = (clip(Δp, ±10), clip(Δv, ±5)) of the k-th nearest,  k < min(N, K_cap);  else (10, 10, 0, 0)
/// ```
/// The sort key is the unclipped distance; ties keep index order, like Python's stable sort.
pub fn fill_knn_slots(out: &mut [f32], rel_pos: &[Vec2], rel_vel: &[Vec2], cfg: KnnSlots) {
    let n = rel_pos.len().min(MAX_SLOTS);
    let mut order: [(f32, usize); MAX_SLOTS] = [(0.0, 0); MAX_SLOTS];
    for (j, entry) in order.iter_mut().enumerate().take(n) {
        *entry = (norm_f32(rel_pos[j]), j);
    }
    let order = &mut order[..n];
    if cfg.sort_by_distance {
        // NOTE: sort_by is stable; NaN distances compare equal, keeping index order.
        order.sort_by(|a, b| a.0.partial_cmp(&b.0).unwrap_or(std::cmp::Ordering::Equal));
    }
    let filled = n.min(cfg.k_cap).min(MAX_SLOTS);
    for k in 0..MAX_SLOTS {
        let feats = if k < filled {
            let j = order[k].1;
            let dp = rel_pos[j].clamp(Vec2::splat(-REL_POS_CLIP), Vec2::splat(REL_POS_CLIP));
            let dv = rel_vel[j].clamp(Vec2::splat(-REL_VEL_CLIP), Vec2::splat(REL_VEL_CLIP));
            [dp.x, dp.y, dv.x, dv.y]
        } else {
            SLOT_PADDING
        };
        out[slot(k, 0)..slot(k, 0) + SLOT_DIM].copy_from_slice(&feats);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::obs::layout::OBS_DIM;

    #[test]
    fn slots_are_sorted_capped_and_padded() {
        let rel: Vec<Vec2> = (0..20).map(|i| Vec2::new(20.0 - i as f32, 0.0)).collect();
        let vel = vec![Vec2::new(9.0, 0.0); 20];
        let mut out = [0.0; OBS_DIM];
        fill_knn_slots(
            &mut out,
            &rel,
            &vel,
            KnnSlots {
                k_cap: 16,
                sort_by_distance: true,
            },
        );
        assert_eq!(out[slot(0, 0)], 1.0); // nearest is the last neighbour
        assert_eq!(out[slot(0, 2)], 5.0); // velocity clipped
        assert_eq!(out[slot(15, 0)], 10.0); // 16th nearest is at 16, clipped to 10
        assert_eq!(&out[slot(16, 0)..slot(17, 0)], &SLOT_PADDING);
    }

    #[test]
    fn ties_keep_index_order_and_nosort_keeps_spawn_order() {
        let rel = vec![
            Vec2::new(1.0, 0.0),
            Vec2::new(0.0, 1.0),
            Vec2::new(0.5, 0.0),
        ];
        let vel = vec![Vec2::ZERO; 3];
        let mut out = [0.0; OBS_DIM];
        fill_knn_slots(
            &mut out,
            &rel,
            &vel,
            KnnSlots {
                k_cap: 16,
                sort_by_distance: true,
            },
        );
        assert_eq!([out[slot(1, 0)], out[slot(2, 1)]], [1.0, 1.0]);
        fill_knn_slots(
            &mut out,
            &rel,
            &vel,
            KnnSlots {
                k_cap: 2,
                sort_by_distance: false,
            },
        );
        assert_eq!(
            [out[slot(0, 0)], out[slot(1, 1)], out[slot(2, 0)]],
            [1.0, 1.0, 10.0]
        );
    }
}
