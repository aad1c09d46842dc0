//! The potential-based shaping term r_pss (docs/reference-mode.md §7.2).

/// Shaping between consecutive potentials (docs/reference-mode.md §7.2):
/// ```text
/// r_pss = 0                                   on a done step or without a previous Φ
///       = clip(γ·Φ(s_{t+1}) − Φ(s_t), −c, c)  otherwise
/// ```
/// `last_phi` is Φ(s_t) (`None` right after reset: Φ(s_0) is never used), `phi` is Φ(s_{t+1}).
pub fn shaping_reward(last_phi: Option<f64>, phi: f64, done: bool, gamma: f64, clip: f64) -> f64 {
    match last_phi {
        Some(prev) if !done => (gamma * phi - prev).clamp(-clip, clip),
        _ => 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_and_terminal_steps_are_zero() {
        assert_eq!(shaping_reward(None, -1.0, false, 0.99, 5.0), 0.0);
        assert_eq!(shaping_reward(Some(-2.0), -1.0, true, 0.99, 5.0), 0.0);
    }

    #[test]
    fn shaping_is_clipped() {
        assert!((shaping_reward(Some(-2.0), -1.0, false, 0.99, 5.0) - 1.01).abs() < 1e-12);
        assert_eq!(shaping_reward(Some(-50.0), -1.0, false, 0.99, 5.0), 5.0);
        assert_eq!(shaping_reward(Some(0.0), -40.0, false, 0.99, 5.0), -5.0);
    }
}
