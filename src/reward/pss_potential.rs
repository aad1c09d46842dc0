//! The proxemic potential Φ of PSS-Social (docs/reference-mode.md §7.1, `SocialPSS_Module.get_phi`, "v5.0").

use glam::Vec2;
use serde::{Deserialize, Serialize};

/// Zone geometry and weights of Φ; defaults are PSS_Social's (docs/reference-mode.md §7.4).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PssParams {
    /// w_g, weight of the progress term (`pss_progress_w`).
    pub progress_w: f32,
    /// w_I, weight of the intimate term (`pss_intimate_w`).
    pub intimate_w: f32,
    /// w_P, weight of the personal term (`pss_personal_w`).
    pub personal_w: f32,
    /// d_I, intimate radius, m.
    pub intimate_space: f32,
    /// d_P, personal radius, m.
    pub personal_space: f32,
    /// k_rep, intimate amplitude.
    pub k_rep: f32,
    /// σ_I, intimate length, m.
    pub sigma_intimate: f32,
    /// κ_P, personal slope.
    pub kappa_personal: f32,
    /// Scale the social terms by η(n) (`pss_density_adaptive`).
    pub density_adaptive: bool,
    /// γ of the shaping.
    pub gamma: f64,
    /// c, clip of γΦ' − Φ (`pss_reward_clip`).
    pub reward_clip: f64,
}

impl Default for PssParams {
    fn default() -> Self {
        Self {
            progress_w: 1.5,
            intimate_w: 8.0,
            personal_w: 1.2,
            intimate_space: 0.3,
            personal_space: 0.5,
            k_rep: 5.0,
            sigma_intimate: 0.1,
            kappa_personal: 2.0,
            density_adaptive: true,
            gamma: 0.99,
            reward_clip: 5.0,
        }
    }
}

/// The terms of Φ at one state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PotentialTerms {
    /// −w_g·|p − g|.
    pub progress: f32,
    /// Intimate term after η (subtracted from Φ).
    pub intimate: f32,
    /// Personal term after η (subtracted from Φ).
    pub personal: f32,
    /// η(n).
    pub eta: f64,
    /// n_t(r_s): neighbours within r_s = 2·d_P.
    pub n_near: usize,
    /// Φ.
    pub phi: f32,
}

/// Density-adaptive scale η of the intimate and personal terms (docs/reference-mode.md §7.1):
/// ```text
/// η(n) = 1 / max(1, n / 3),   n = #{ j : d_j < 2·d_P }
/// ```
/// The progress term is never scaled.
pub fn density_scale(n_near: usize) -> f64 {
    1.0 / (n_near as f64 / 3.0).max(1.0)
}

/// Intimate contribution of one neighbour at distance d (docs/reference-mode.md §7.1), zero outside d_I:
/// ```text
/// k_rep·exp(clip((d_I − d)/σ_I, −50, 50))   for d < d_I
/// ```
pub fn intimate_penalty(d: f32, p: &PssParams) -> f32 {
    if d < p.intimate_space {
        p.k_rep
            * ((p.intimate_space - d) / p.sigma_intimate)
                .clamp(-50.0, 50.0)
                .exp()
    } else {
        0.0
    }
}

/// Personal contribution of one neighbour at distance d, zero outside [d_I, d_P):
/// ```text
/// κ_P·(d_P − d)   for d_I ≤ d < d_P
/// ```
pub fn personal_penalty(d: f32, p: &PssParams) -> f32 {
    if d >= p.intimate_space && d < p.personal_space {
        p.kappa_personal * (p.personal_space - d)
    } else {
        0.0
    }
}

/// Φ at a state (docs/reference-mode.md §7.1), f32 as the reference:
/// ```text
/// Φ = −w_g·|p − g| − η·w_I·Σ_j intimate(d_j) − η·w_P·Σ_j personal(d_j)
/// ```
/// `peds` are all pedestrian slots (parked slots are far and contribute 0).
pub fn potential(robot: Vec2, goal: Vec2, peds: &[Vec2], p: &PssParams) -> PotentialTerms {
    let progress = -p.progress_w * (robot - goal).length();
    let (mut intimate, mut personal, mut n_near) = (0.0f32, 0.0f32, 0usize);
    for q in peds {
        let d = (*q - robot).length();
        intimate += intimate_penalty(d, p);
        personal += personal_penalty(d, p);
        if d < 2.0 * p.personal_space {
            n_near += 1;
        }
    }
    intimate *= p.intimate_w;
    personal *= p.personal_w;
    let eta = if p.density_adaptive {
        density_scale(n_near)
    } else {
        1.0
    };
    if p.density_adaptive {
        intimate = (intimate as f64 * eta) as f32;
        personal = (personal as f64 * eta) as f32;
    }
    PotentialTerms {
        progress,
        intimate,
        personal,
        eta,
        n_near,
        phi: progress - intimate - personal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eta_is_one_up_to_three_neighbours() {
        assert_eq!(density_scale(0), 1.0);
        assert_eq!(density_scale(3), 1.0);
        assert_eq!(density_scale(6), 0.5);
    }

    #[test]
    fn zones_are_disjoint_and_jump_at_contact() {
        let p = PssParams::default();
        assert_eq!(intimate_penalty(0.3, &p), 0.0);
        assert!((personal_penalty(0.3, &p) - 0.4).abs() < 1e-6);
        assert!((intimate_penalty(0.2, &p) - 5.0 * 1.0f32.exp()).abs() < 1e-4);
        assert_eq!(personal_penalty(0.5, &p), 0.0);
        // exponent clipped at 50 even at full overlap
        assert!((intimate_penalty(0.0, &p) - 5.0 * 3.0f32.exp()).abs() < 1e-3);
    }

    #[test]
    fn potential_hand_computed() {
        let p = PssParams::default();
        // one neighbour at 0.4 (personal), goal 2 m away: Φ = −3 − 1.2·2·0.1
        let t = potential(Vec2::ZERO, Vec2::new(2.0, 0.0), &[Vec2::new(0.4, 0.0)], &p);
        assert!((t.phi - (-3.0 - 0.24)).abs() < 1e-6, "{t:?}");
        assert_eq!((t.n_near, t.eta), (1, 1.0));
        // six neighbours within 1 m halve the social terms
        let peds = vec![Vec2::new(0.4, 0.0); 6];
        let t6 = potential(Vec2::ZERO, Vec2::new(2.0, 0.0), &peds, &p);
        assert!((t6.personal - 6.0 * 0.24 / 2.0).abs() < 1e-5 && t6.eta == 0.5);
    }
}
