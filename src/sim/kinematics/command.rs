//! From the 5-d action to the base's (v, ω) (docs/kinematics.md §1): the commanded target,
//! then the acceleration limits.

use super::bases::Kinematics;

/// Forward speed and turn rate of a base (body frame).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BaseVelocity {
    /// Forward speed v, m/s (along the heading).
    pub v: f64,
    /// Turn rate ω, rad/s (counter-clockwise).
    pub w: f64,
}

/// One rate-limited step toward a target:
/// ```text
/// x' = x + clip(x* − x, −Δ, Δ)
/// ```
/// `prev` is x, `target` x*, `max_step` Δ (the acceleration bound × dt).
pub fn limit_rate(prev: f64, target: f64, max_step: f64) -> f64 {
    prev + (target - prev).clamp(-max_step, max_step)
}

/// The action's two channels, MPE's force axes in [−1, 1]:
/// ```text
/// c₁ = n₂ − n₁,   c₂ = n₄ − n₃
/// ```
/// from the native action n (docs/reference-mode.md §2). A non-finite channel (a NaN action)
/// is 0: the base is commanded to stop instead of carrying the NaN into its state.
fn channels(n: &[f32; 5]) -> (f64, f64) {
    let c = |a: f32, b: f32| {
        let x = (b - a) as f64;
        if x.is_finite() {
            x.clamp(-1.0, 1.0)
        } else {
            0.0
        }
    };
    (c(n[1], n[2]), c(n[3], n[4]))
}

/// The (v, ω) a native action commands, before the acceleration limits; `None` for the
/// holonomic robot (its action is a force). Unicycle: `v* = v_max·clip(c₁, lo, 1)` with
/// `lo = −1` if it may reverse, else 0, and `ω* = w_max·c₂`. Differential drive: wheel
/// speeds `(l*, r*) = s_max·(c₁, c₂)`, so `v* = (l* + r*)/2`, `ω* = (r* − l*)/b`.
pub fn base_target(kin: &Kinematics, n: &[f32; 5]) -> Option<BaseVelocity> {
    let (c1, c2) = channels(n);
    match kin {
        Kinematics::Holonomic => None,
        Kinematics::Unicycle(u) => {
            let lo = if u.reverse { -1.0 } else { 0.0 };
            Some(BaseVelocity {
                v: u.v_max * c1.clamp(lo, 1.0),
                w: u.w_max * c2,
            })
        }
        Kinematics::DiffDrive(d) => {
            let (l, r) = (d.wheel_speed_max * c1, d.wheel_speed_max * c2);
            Some(BaseVelocity {
                v: 0.5 * (l + r),
                w: (r - l) / d.wheel_base,
            })
        }
    }
}

/// The (v, ω) the base reaches this step from `prev` toward `target` under its limits
/// (`dt` in s); `prev` itself for the holonomic robot. Unicycle: each of v, ω moves by at most
/// `a_max·dt`, `alpha_max·dt`, then stays within its bounds. Differential drive: each wheel's
/// speed `v ∓ ω·b/2` moves by at most `wheel_accel_max·dt` and stays within ±`wheel_speed_max`.
pub fn limit_base(
    kin: &Kinematics,
    prev: BaseVelocity,
    target: BaseVelocity,
    dt: f64,
) -> BaseVelocity {
    match kin {
        Kinematics::Holonomic => prev,
        Kinematics::Unicycle(u) => {
            let lo = if u.reverse { -u.v_max } else { 0.0 };
            BaseVelocity {
                v: limit_rate(prev.v, target.v, u.a_max * dt).clamp(lo, u.v_max),
                w: limit_rate(prev.w, target.w, u.alpha_max * dt).clamp(-u.w_max, u.w_max),
            }
        }
        Kinematics::DiffDrive(d) => {
            let half = 0.5 * d.wheel_base;
            let wheel = |prev: f64, target: f64| {
                limit_rate(prev, target, d.wheel_accel_max * dt)
                    .clamp(-d.wheel_speed_max, d.wheel_speed_max)
            };
            let l = wheel(prev.v - prev.w * half, target.v - target.w * half);
            let r = wheel(prev.v + prev.w * half, target.v + target.w * half);
            BaseVelocity {
                v: 0.5 * (l + r),
                w: (r - l) / d.wheel_base,
            }
        }
    }
}

/// The native action that commands `target` ([`base_target`]'s inverse), each channel
/// clipped into [−1, 1] (`None` for the holonomic robot):
/// ```text
/// unicycle:   c₁ = v*/v_max,  c₂ = ω*/w_max
/// diff drive: c₁ = (v* − ω*·b/2)/s_max,  c₂ = (v* + ω*·b/2)/s_max
/// n = [0, max(−c₁, 0), max(c₁, 0), max(−c₂, 0), max(c₂, 0)]
/// ```
pub fn native_for_target(kin: &Kinematics, target: BaseVelocity) -> Option<[f32; 5]> {
    let (c1, c2) = match kin {
        Kinematics::Holonomic => return None,
        Kinematics::Unicycle(u) => (target.v / u.v_max, target.w / u.w_max),
        Kinematics::DiffDrive(d) => {
            let half = 0.5 * d.wheel_base;
            (
                (target.v - target.w * half) / d.wheel_speed_max,
                (target.v + target.w * half) / d.wheel_speed_max,
            )
        }
    };
    let split = |c: f64| {
        let c = if c.is_finite() {
            c.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        ((-c).max(0.0) as f32, c.max(0.0) as f32)
    };
    let (left, right) = split(c1);
    let (down, up) = split(c2);
    Some([0.0, left, right, down, up])
}

/// [`base_target`] then [`limit_base`]: `(commanded, achieved)`, `None` for the holonomic robot.
pub fn base_command(
    kin: &Kinematics,
    n: &[f32; 5],
    prev: BaseVelocity,
    dt: f64,
) -> Option<(BaseVelocity, BaseVelocity)> {
    let target = base_target(kin, n)?;
    Some((target, limit_base(kin, prev, target, dt)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::kinematics::{DiffDriveLimits, KinematicsKind, UnicycleLimits};

    fn native(c1: f32, c2: f32) -> [f32; 5] {
        // n₂ − n₁ = c₁, n₄ − n₃ = c₂ with every entry in [0, 1]
        [
            0.0,
            (-c1).max(0.0),
            c1.max(0.0),
            (-c2).max(0.0),
            c2.max(0.0),
        ]
    }

    #[test]
    fn the_unicycle_maps_the_two_channels_to_v_and_w() {
        let k = KinematicsKind::Unicycle.with_defaults();
        let t = base_target(&k, &native(0.5, -0.25)).unwrap();
        assert_eq!((t.v, t.w), (0.5, -1.0));
        // no reverse: a backward command stops
        assert_eq!(base_target(&k, &native(-1.0, 0.0)).unwrap().v, 0.0);
        let rev = Kinematics::Unicycle(UnicycleLimits {
            reverse: true,
            ..Default::default()
        });
        assert_eq!(base_target(&rev, &native(-1.0, 0.0)).unwrap().v, -1.0);
        assert_eq!(base_target(&Kinematics::Holonomic, &native(1.0, 1.0)), None);
        // NaN commands a stop
        let nan = [0.0, f32::NAN, 0.0, 0.0, f32::NAN];
        assert_eq!(base_target(&k, &nan).unwrap(), BaseVelocity::default());
    }

    #[test]
    fn acceleration_limits_cap_each_step() {
        let k = Kinematics::Unicycle(UnicycleLimits {
            a_max: 2.0,
            alpha_max: 10.0,
            ..Default::default()
        });
        let (cmd, got) =
            base_command(&k, &native(1.0, -1.0), BaseVelocity::default(), 0.1).unwrap();
        assert_eq!((cmd.v, cmd.w), (1.0, -4.0));
        assert!(
            (got.v - 0.2).abs() < 1e-15 && (got.w + 1.0).abs() < 1e-15,
            "{got:?}"
        );
    }

    #[test]
    fn native_for_target_inverts_base_target_inside_the_limits() {
        for kind in [KinematicsKind::Unicycle, KinematicsKind::DiffDrive] {
            let k = kind.with_defaults();
            for (v, w) in [(0.5, 1.0), (0.0, -2.0), (0.25, 0.0), (0.1, 0.5)] {
                let t = BaseVelocity { v, w };
                let back = base_target(&k, &native_for_target(&k, t).unwrap()).unwrap();
                assert!(
                    (back.v - v).abs() < 1e-6 && (back.w - w).abs() < 1e-5,
                    "{kind}: {back:?}"
                );
            }
        }
        assert_eq!(
            native_for_target(&Kinematics::Holonomic, BaseVelocity::default()),
            None
        );
    }

    #[test]
    fn the_diff_drive_turns_on_the_spot_with_opposite_wheels() {
        let k = Kinematics::DiffDrive(DiffDriveLimits {
            wheel_base: 0.2,
            wheel_speed_max: 1.0,
            wheel_accel_max: 100.0,
        });
        let t = base_target(&k, &native(-0.5, 0.5)).unwrap();
        assert_eq!(t.v, 0.0);
        assert!((t.w - 5.0).abs() < 1e-12);
        let got = limit_base(&k, BaseVelocity::default(), t, 0.1);
        assert!((got.w - 5.0).abs() < 1e-12 && got.v == 0.0);
    }
}
