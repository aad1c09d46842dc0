//! How the oracle robots (ORCA, SFM) drive a non-holonomic base (docs/kinematics.md §4): the
//! holonomic velocity they choose is tracked by heading alignment, then forward speed, as
//! CrowdNav's rotation-constrained (unicycle) robot turns, then moves along its new heading.

use crate::env::CrowdEnv;
use crate::sim::kinematics::{BaseVelocity, Kinematics, native_for_target, wrap_angle};
use glam::DVec2;

/// The (v, ω) that tracks a desired world velocity from heading θ:
/// ```text
/// e  = wrap(atan2(u_y, u_x) − θ)
/// ω* = clip(e/dt, −ω_max, ω_max)
/// v* = |u|·max(cos(e − ω*·dt), 0)
/// ```
/// it turns toward u as fast as its turn-rate bound allows (all of e in one step if it can),
/// and drives at the part of |u| along the heading it will have, nothing while that heading
/// is more than 90° off. `desired` is u (m/s, world frame), `heading` θ (rad), `w_max` the
/// base's turn-rate bound (rad/s), `dt` s. A differential drive gives up forward speed before
/// turn rate when both wheels cannot follow ([`fit_wheels`]).
pub fn tracking_velocity(desired: DVec2, heading: f64, w_max: f64, dt: f64) -> BaseVelocity {
    let speed = desired.length();
    if speed.is_nan() || speed <= 1e-9 {
        return BaseVelocity::default();
    }
    let e = wrap_angle(desired.y.atan2(desired.x) - heading);
    let w = (e / dt).clamp(-w_max, w_max);
    BaseVelocity {
        v: speed * (e - w * dt).cos().max(0.0),
        w,
    }
}

/// A (v, ω) whose wheel speeds `v ∓ ω·b/2` both fit within ±`s_max`: ω kept (within
/// `2·s_max/b`), v reduced to the room left, `s_max − |ω|·b/2`.
pub fn fit_wheels(t: BaseVelocity, wheel_base: f64, s_max: f64) -> BaseVelocity {
    let half = 0.5 * wheel_base;
    let w = t.w.clamp(-s_max / half, s_max / half);
    let room = s_max - w.abs() * half;
    BaseVelocity {
        v: t.v.clamp(-room, room),
        w,
    }
}

/// The policy action (`2n − 1`, f32) that makes `env`'s non-holonomic robot track `desired`
/// (m/s, world frame); `None` for the holonomic robot.
pub fn tracking_action(env: &CrowdEnv, desired: DVec2) -> Option<[f32; 5]> {
    let kin = env.config().kinematics;
    let base = env.robot_base()?;
    let dt = env
        .world()
        .resource::<crate::sim::resources::WorldParams>()
        .dt;
    let target = match kin {
        Kinematics::Holonomic => return None,
        Kinematics::Unicycle(u) => tracking_velocity(desired, base.heading as f64, u.w_max, dt),
        Kinematics::DiffDrive(d) => {
            let w_max = 2.0 * d.wheel_speed_max / d.wheel_base;
            fit_wheels(
                tracking_velocity(desired, base.heading as f64, w_max, dt),
                d.wheel_base,
                d.wheel_speed_max,
            )
        }
    };
    native_for_target(&kin, target).map(|n| n.map(|x| 2.0 * x - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    #[test]
    fn an_aligned_base_drives_at_the_desired_speed() {
        let t = tracking_velocity(DVec2::new(0.6, 0.0), 0.0, 4.0, 0.1);
        assert_eq!((t.v, t.w), (0.6, 0.0));
    }

    #[test]
    fn a_base_facing_away_turns_first_and_waits() {
        // 180° off with ω_max·dt = 0.4 rad: full turn rate, no forward speed
        let t = tracking_velocity(DVec2::new(-0.5, 0.0), 0.0, 4.0, 0.1);
        assert!((t.w.abs() - 4.0).abs() < 1e-12 && t.v == 0.0, "{t:?}");
        // 90° off, reachable in one step: it turns all of it and drives on
        let t = tracking_velocity(DVec2::new(0.0, 0.5), 0.0, 20.0, 0.1);
        assert!(
            (t.w - FRAC_PI_2 / 0.1).abs() < 1e-9 && (t.v - 0.5).abs() < 1e-9,
            "{t:?}"
        );
        // a small error beyond one step's turn: the forward part
        let t = tracking_velocity(DVec2::new(0.5f64.cos(), 0.5f64.sin()), 0.0, 1.0, 0.1);
        assert!((t.w - 1.0).abs() < 1e-12 && (t.v - 0.4f64.cos()).abs() < 1e-12);
        assert_eq!(
            tracking_velocity(DVec2::ZERO, PI, 4.0, 0.1),
            BaseVelocity::default()
        );
    }

    #[test]
    fn fitted_wheels_keep_the_turn_and_give_up_speed() {
        let f = fit_wheels(BaseVelocity { v: 1.0, w: 5.0 }, 0.2, 1.0);
        assert_eq!(f.w, 5.0);
        assert!((f.v - 0.5).abs() < 1e-12);
        let f = fit_wheels(BaseVelocity { v: 0.3, w: 50.0 }, 0.2, 1.0);
        assert!((f.w - 10.0).abs() < 1e-12 && f.v.abs() < 1e-12);
    }
}
