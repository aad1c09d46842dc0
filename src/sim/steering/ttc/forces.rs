//! The equations of Karamouzas, Skinner & Guy, Phys. Rev. Lett. 113, 238701 (2014) ("the
//! paper"), each a small function, in scene units (docs/realism.md §8 gives the conversion).

use bevy_ecs::prelude::*;
use glam::DVec2;

/// The paper's power-law exponent m (E ∝ τ^−m, m = 2).
pub const EXPONENT: f64 = 2.0;

/// Below this |v_ij|², two agents move together and have no time to collision (the reference
/// implementation's ε).
const REL_SPEED_SQ_EPS: f64 = 1e-7;

/// The model's settings, scene units (a recorded metre is 0.5 units; time unscaled). The
/// defaults are the paper's constants converted so (docs/realism.md §8).
#[derive(Resource, Clone, Debug, PartialEq)]
pub struct TtcParams {
    /// Preferred speed |v_pref|, units/s, where a pedestrian has no desired speed of its own.
    pub desired_speed: f64,
    /// k, the energy scale, units² (the paper's 1.5 m² → 0.375 units²).
    pub k: f64,
    /// τ0, the interaction time horizon of the exponential cut-off, s (the paper's 3 s).
    pub tau0: f64,
    /// ξ, the relaxation time of the driving force, s (the paper's 0.54 s).
    pub xi: f64,
    /// Largest time to collision that gives a force, s (beyond it none).
    pub max_ttc: f64,
    /// Neighbour horizon: agents farther than this give no force, units (10 m → 5 units).
    pub neighbor_dist: f64,
    /// Body radius of every agent in the time to collision, units (0.15, throng's body).
    pub radius: f64,
    /// Largest acceleration norm, units/s² (the reference's clamp; 10 m/s² → 5 units/s²).
    pub max_accel: f64,
}

impl Default for TtcParams {
    fn default() -> Self {
        Self {
            desired_speed: 0.5,
            k: 1.5 * 0.5 * 0.5,
            tau0: 3.0,
            xi: 0.54,
            max_ttc: 5.0,
            neighbor_dist: 5.0,
            radius: 0.15,
            max_accel: 5.0,
        }
    }
}

/// One agent as the model sees it, f64.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TtcAgent {
    /// Position x, units.
    pub pos: DVec2,
    /// Velocity v, units/s.
    pub vel: DVec2,
}

/// Time to collision of two discs whose radii sum to `r`, `w = x_j − x_i` apart, with relative
/// velocity `v = v_i − v_j`, extrapolating both linearly (the paper, Eq. 1's τ): the smallest
/// τ > 0 with
/// ```text
/// |w − v·τ| = r   ⇔   a·τ² − 2b·τ + c = 0,   a = v·v, b = w·v, c = w·w − r²
/// τ = (b − √(b² − a·c)) / a
/// ```
/// `None` when they are not on a collision course (no real root, both roots past, or no
/// relative motion). Overlapping discs use their overlap `r − |w|` as the radius, as the
/// reference implementation does.
pub fn time_to_collision(w: DVec2, v: DVec2, r: f64) -> Option<f64> {
    ttc_terms(w, v, r).map(|t| t.tau)
}

/// The quantities of [`time_to_collision`]'s quadratic that its gradient reuses.
struct TtcTerms {
    tau: f64,
    a: f64,
    b: f64,
    sqrt_d: f64,
}

fn ttc_terms(w: DVec2, v: DVec2, r: f64) -> Option<TtcTerms> {
    let dist_sq = w.length_squared();
    let r = if dist_sq < r * r {
        r - dist_sq.sqrt()
    } else {
        r
    };
    let a = v.length_squared();
    let b = w.dot(v);
    let c = dist_sq - r * r;
    let d = b * b - a * c;
    if !(d > 0.0 && a > REL_SPEED_SQ_EPS) {
        return None;
    }
    let sqrt_d = d.sqrt();
    let tau = (b - sqrt_d) / a;
    (tau > 0.0).then_some(TtcTerms { tau, a, b, sqrt_d })
}

/// The paper's interaction energy (Eq. 2):
/// ```text
/// E(τ) = k/τ^m · exp(−τ/τ0),   m = 2
/// ```
pub fn interaction_energy(tau: f64, p: &TtcParams) -> f64 {
    p.k / tau.powf(EXPONENT) * (-tau / p.tau0).exp()
}

/// The avoidance force on agent `i` from agent `j`, the negative gradient of [`interaction_energy`]
/// with respect to `x_i` (the paper's F_ij = −∇_{x_ij} E(τ), the supplement's closed form):
/// ```text
/// F_ij = −k·exp(−τ/τ0) · (v − (b·v − a·w)/√(b² − a·c)) / (a·τ^m) · (m/τ + 1/τ0)
/// ```
/// with `w, v, a, b, c` of [`time_to_collision`]. Zero (`None`) beyond the cut-off: no
/// collision course, or τ > `max_ttc`.
pub fn avoidance_force(w: DVec2, v: DVec2, p: &TtcParams) -> Option<DVec2> {
    avoidance_force_at(w, v, 2.0 * p.radius, p)
}

/// [`avoidance_force`] for a contact distance `r` of its own: `2·radius` between two agents,
/// `radius` between an agent and an obstacle's closest surface point.
fn avoidance_force_at(w: DVec2, v: DVec2, r: f64, p: &TtcParams) -> Option<DVec2> {
    let t = ttc_terms(w, v, r)?;
    if t.tau > p.max_ttc {
        return None;
    }
    let grad = v - (t.b * v - t.a * w) / t.sqrt_d;
    let mag = -p.k * (-t.tau / p.tau0).exp() / (t.a * t.tau.powf(EXPONENT))
        * (EXPONENT / t.tau + 1.0 / p.tau0);
    Some(mag * grad)
}

/// The avoidance force on an agent at `x` moving with `v` from a static obstacle whose closest
/// surface point is `q`: the surface point taken as a motionless neighbour of radius 0, so that
/// the contact distance is the agent's own radius,
/// ```text
/// F_o = F(w = q − x, v = v_i, r = radius)    (the energy gradient of avoidance_force)
/// ```
/// the closest-point treatment of obstacles common in time-to-collision crowds (the paper
/// models pedestrians only). Zero (`None`) beyond the same cut-offs: not approaching the point,
/// or τ > `max_ttc`.
pub fn obstacle_avoidance_force(x: DVec2, v: DVec2, q: DVec2, p: &TtcParams) -> Option<DVec2> {
    avoidance_force_at(q - x, v, p.radius, p)
}

/// The paper's driving force toward the goal (Eq. 3's first term):
/// ```text
/// F_i^drive = (v_pref − v_i)/ξ
/// ```
pub fn driving_force(v_pref: DVec2, v: DVec2, p: &TtcParams) -> DVec2 {
    (v_pref - v) / p.xi
}

/// Agent `i`'s acceleration (unit mass, the paper's Eq. 3): the driving force plus
/// [`avoidance_force`] of every other agent within the neighbour horizon, clamped by norm to
/// `max_accel` as the reference implementation clamps it:
/// ```text
/// a_i = clamp(F_i^drive + Σ_{j≠i, |x_j − x_i| < d_h} F_ij,  max_accel)
/// ```
/// A neighbour beyond the cut-off adds nothing, so the result is bit for bit that without it.
pub fn ttc_acceleration(i: usize, agents: &[TtcAgent], v_pref: DVec2, p: &TtcParams) -> DVec2 {
    ttc_acceleration_among(i, agents, &[], v_pref, p)
}

/// [`ttc_acceleration`] with static obstacles: `surface` holds the closest surface point of
/// every obstacle near agent `i`, each adding its [`obstacle_avoidance_force`] (points beyond
/// the neighbour horizon add nothing) before the clamp.
pub fn ttc_acceleration_among(
    i: usize,
    agents: &[TtcAgent],
    surface: &[DVec2],
    v_pref: DVec2,
    p: &TtcParams,
) -> DVec2 {
    let me = agents[i];
    let mut f = driving_force(v_pref, me.vel, p);
    let horizon_sq = p.neighbor_dist * p.neighbor_dist;
    for (j, other) in agents.iter().enumerate() {
        let w = other.pos - me.pos;
        if j == i || w.length_squared() >= horizon_sq {
            continue;
        }
        if let Some(fij) = avoidance_force(w, me.vel - other.vel, p) {
            f += fij;
        }
    }
    for &q in surface {
        if (q - me.pos).length_squared() >= horizon_sq {
            continue;
        }
        if let Some(fo) = obstacle_avoidance_force(me.pos, me.vel, q, p) {
            f += fo;
        }
    }
    let norm = f.length();
    if norm > p.max_accel {
        f * (p.max_accel / norm)
    } else {
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn head_on_discs_meet_when_their_gap_closes() {
        // 2 apart, closing at 1 unit/s, radii summing to 0.3: contact after 1.7 s
        let t = time_to_collision(DVec2::new(2.0, 0.0), DVec2::new(1.0, 0.0), 0.3).unwrap();
        assert!((t - 1.7).abs() < 1e-12, "{t}");
        // moving apart, side by side, or passing wide: no collision course
        assert!(time_to_collision(DVec2::new(2.0, 0.0), DVec2::new(-1.0, 0.0), 0.3).is_none());
        assert!(time_to_collision(DVec2::new(2.0, 0.0), DVec2::ZERO, 0.3).is_none());
        assert!(time_to_collision(DVec2::new(2.0, 0.5), DVec2::new(1.0, 0.0), 0.3).is_none());
    }

    #[test]
    fn the_force_is_minus_the_energy_gradient() {
        let p = TtcParams::default();
        let (w, v) = (DVec2::new(1.5, 0.1), DVec2::new(0.8, 0.05));
        let f = avoidance_force(w, v, &p).unwrap();
        // numerically: F = −∇_{x_i} E = +∇_w E (w = x_j − x_i)
        let e = |w: DVec2| interaction_energy(time_to_collision(w, v, 2.0 * p.radius).unwrap(), &p);
        let h = 1e-6;
        let num = DVec2::new(
            (e(w + DVec2::X * h) - e(w - DVec2::X * h)) / (2.0 * h),
            (e(w + DVec2::Y * h) - e(w - DVec2::Y * h)) / (2.0 * h),
        );
        assert!(
            (f - num).length() < 1e-5 * num.length().max(1.0),
            "{f} vs {num}"
        );
        // it pushes i away from j's side (j is at +y) and brakes it
        assert!(f.y < 0.0 && f.x < 0.0, "{f}");
    }

    #[test]
    fn an_obstacle_ahead_pushes_back_and_one_alongside_or_behind_does_not() {
        let p = TtcParams::default();
        let (x, v) = (DVec2::ZERO, DVec2::new(0.5, 0.0));
        // a wall point 1 unit ahead: contact at (1 − 0.15)/0.5 = 1.7 s, force against the motion
        let f = obstacle_avoidance_force(x, v, DVec2::new(1.0, 0.0), &p).unwrap();
        assert!(f.x < 0.0 && f.y.abs() < 1e-12, "{f}");
        // the same as a motionless neighbour of radius 0 (contact distance one radius)
        let q = TtcParams {
            radius: p.radius / 2.0,
            ..p.clone()
        };
        assert_eq!(Some(f), avoidance_force(DVec2::new(1.0, 0.0), v, &q));
        // alongside (0.5 to the side, walking parallel), behind, or too far ahead: nothing
        assert!(obstacle_avoidance_force(x, v, DVec2::new(0.0, 0.5), &p).is_none());
        assert!(obstacle_avoidance_force(x, v, DVec2::new(-1.0, 0.0), &p).is_none());
        assert!(obstacle_avoidance_force(x, v, DVec2::new(3.0, 0.0), &p).is_none());
        let agents = [TtcAgent { pos: x, vel: v }];
        let alone = ttc_acceleration(0, &agents, v, &p);
        assert_eq!(
            ttc_acceleration_among(0, &agents, &[DVec2::new(3.0, 0.0)], v, &p),
            alone
        );
        let near = ttc_acceleration_among(0, &agents, &[DVec2::new(1.0, 0.0)], v, &p);
        assert!(near.x < alone.x, "{near} vs {alone}");
    }

    #[test]
    fn beyond_max_ttc_there_is_no_force() {
        let p = TtcParams::default();
        // contact after 9.7 s > 5 s
        assert!(avoidance_force(DVec2::new(10.0, 0.0), DVec2::new(1.0, 0.0), &p).is_none());
        assert!(avoidance_force(DVec2::new(3.0, 0.0), DVec2::new(1.0, 0.0), &p).is_some());
    }
}
