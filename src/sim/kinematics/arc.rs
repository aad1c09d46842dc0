//! Exact pose integration of a velocity-controlled base over one step (docs/kinematics.md §2).

use glam::DVec2;

/// `sin(x)/x`, 1 at 0 (its Taylor series below 1e-4, where the quotient loses digits).
fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        1.0 - x * x / 6.0
    } else {
        x.sin() / x
    }
}

/// An angle in `[−π, π)`.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (a + PI).rem_euclid(TAU) - PI
}

/// The pose after `dt` at constant forward speed v and turn rate ω, exactly (not Euler):
/// ```text
/// θ' = θ + ω·dt
/// p' = p + (v/ω)·(sin θ' − sin θ, cos θ − cos θ')        (ω ≠ 0)
///    = p + v·dt·sinc(ω·dt/2)·(cos(θ + ω·dt/2), sin(θ + ω·dt/2))
/// ```
/// the second form (the chord of the arc) is used: it is the same for ω ≠ 0 and the straight
/// line `p + v·dt·(cos θ, sin θ)` at ω = 0, without the division. `p` in m (world frame),
/// `heading` θ in rad from +x, `v` in m/s, `w` in rad/s, `dt` in s. Returns `(p', θ')`, θ'
/// wrapped into `[−π, π)`.
pub fn arc_step(p: DVec2, heading: f64, v: f64, w: f64, dt: f64) -> (DVec2, f64) {
    let turn = w * dt;
    let mid = heading + 0.5 * turn;
    let chord = v * dt * sinc(0.5 * turn);
    (
        p + chord * DVec2::new(mid.cos(), mid.sin()),
        wrap_angle(heading + turn),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    /// The textbook form, `p + (v/ω)(sin θ' − sin θ, cos θ − cos θ')`.
    fn closed_form(p: DVec2, th: f64, v: f64, w: f64, dt: f64) -> DVec2 {
        let th2 = th + w * dt;
        p + (v / w) * DVec2::new(th2.sin() - th.sin(), th.cos() - th2.cos())
    }

    #[test]
    fn the_chord_equals_the_closed_form_arc() {
        let cases = [
            (DVec2::new(0.3, -1.2), 0.4, 0.8, 2.5, 0.1),
            (DVec2::ZERO, -2.9, 1.0, -4.0, 0.1),
            (DVec2::new(1.0, 1.0), 3.0, 0.05, 0.3, 0.1),
            (DVec2::new(-0.5, 0.2), 1.0, 0.7, 4.0, 1.3),
        ];
        for (p, th, v, w, dt) in cases {
            let (q, th2) = arc_step(p, th, v, w, dt);
            let r = closed_form(p, th, v, w, dt);
            assert!((q - r).length() < 1e-12, "{q} vs {r}");
            assert!((wrap_angle(th + w * dt) - th2).abs() < 1e-12);
        }
    }

    #[test]
    fn a_quarter_turn_ends_on_the_circle_of_radius_v_over_w() {
        // v = 1, ω = π/2 over 1 s from the origin facing +x: the centre is (0, r), r = 2/π,
        // and the base ends at (r, r) facing +y.
        let r = 2.0 / PI;
        let (q, th) = arc_step(DVec2::ZERO, 0.0, 1.0, FRAC_PI_2, 1.0);
        assert!((q - DVec2::new(r, r)).length() < 1e-12, "{q}");
        assert!((th - FRAC_PI_2).abs() < 1e-12);
        // ten steps of 0.1 s make the same arc
        let (mut q, mut th) = (DVec2::ZERO, 0.0);
        for _ in 0..10 {
            (q, th) = arc_step(q, th, 1.0, FRAC_PI_2, 0.1);
        }
        assert!((q - DVec2::new(r, r)).length() < 1e-12, "{q}");
    }

    #[test]
    fn zero_turn_rate_is_a_straight_line_and_zero_speed_a_turn_in_place() {
        let (q, th) = arc_step(DVec2::new(1.0, 2.0), 0.5, 0.8, 0.0, 0.1);
        assert!(
            (q - DVec2::new(1.0, 2.0) - 0.08 * DVec2::new(0.5f64.cos(), 0.5f64.sin())).length()
                < 1e-15
        );
        assert_eq!(th, 0.5);
        let (q, th) = arc_step(DVec2::new(1.0, 2.0), 0.5, 0.0, 3.0, 0.1);
        assert_eq!(q, DVec2::new(1.0, 2.0));
        assert!((th - 0.8).abs() < 1e-15);
        // a tiny ω takes the series branch and agrees with the closed form
        let (q, _) = arc_step(DVec2::ZERO, 0.2, 1.0, 1e-4, 0.1);
        assert!((q - closed_form(DVec2::ZERO, 0.2, 1.0, 1e-4, 0.1)).length() < 1e-12);
    }

    #[test]
    fn headings_wrap_into_minus_pi_to_pi() {
        assert!((wrap_angle(3.0 * PI / 2.0) + FRAC_PI_2).abs() < 1e-12);
        assert!((wrap_angle(-3.0 * PI / 2.0) - FRAC_PI_2).abs() < 1e-12);
        assert_eq!(wrap_angle(0.25), 0.25);
        assert!((wrap_angle(PI) + PI).abs() < 1e-12);
    }
}
