//! The rollout buffer and SB3's GAE (`RolloutBuffer.compute_returns_and_advantage`).

/// One rollout of `n_steps × n_envs` transitions, time-major.
#[derive(Clone, Debug)]
pub struct Rollout {
    /// Envs.
    pub n_envs: usize,
    /// Values per observation row: 115, plus the lidar's rays.
    pub obs_dim: usize,
    /// Normalised observations fed to the policy, `[T·E, obs_dim]` row-major.
    pub obs: Vec<f32>,
    /// Raw (unclipped) sampled actions, `[T·E, 5]`.
    pub actions: Vec<f32>,
    /// log π_old(a|s), `[T·E]`.
    pub log_probs: Vec<f32>,
    /// V(s), `[T·E]`.
    pub values: Vec<f32>,
    /// Rewards (with the truncation bootstrap added), `[T·E]`.
    pub rewards: Vec<f32>,
    /// Whether s was the first state of an episode, `[T·E]`.
    pub episode_starts: Vec<bool>,
}

impl Default for Rollout {
    /// An empty rollout of the paper's 115-value rows.
    fn default() -> Self {
        Self {
            n_envs: 0,
            obs_dim: crate::obs::OBS_DIM,
            obs: Vec::new(),
            actions: Vec::new(),
            log_probs: Vec::new(),
            values: Vec::new(),
            rewards: Vec::new(),
            episode_starts: Vec::new(),
        }
    }
}

impl Rollout {
    /// Steps stored.
    pub fn steps(&self) -> usize {
        self.values.len() / self.n_envs.max(1)
    }

    /// Appends one VecEnv step: the normalised observations the policy read, its raw actions,
    /// their log-probs, its values, the rewards and which observations started an episode.
    pub fn push_step(
        &mut self,
        obs: &[f32],
        actions: &[f32],
        log_probs: &[f32],
        values: &[f32],
        rewards: &[f32],
        episode_starts: &[bool],
    ) {
        self.obs.extend_from_slice(obs);
        self.actions.extend_from_slice(actions);
        self.log_probs.extend_from_slice(log_probs);
        self.values.extend_from_slice(values);
        self.rewards.extend_from_slice(rewards);
        self.episode_starts.extend_from_slice(episode_starts);
    }

    /// Empties the buffer, keeping capacity.
    pub fn clear(&mut self) {
        self.obs.clear();
        self.actions.clear();
        self.log_probs.clear();
        self.values.clear();
        self.rewards.clear();
        self.episode_starts.clear();
    }
}

/// Generalised advantage estimation as SB3 computes it:
/// ```text
/// δ_t = r_t + γ·V_{t+1}·m_{t+1} − V_t,   A_t = δ_t + γλ·m_{t+1}·A_{t+1},   R_t = A_t + V_t
/// ```
/// with `m_{t+1} = 1 − episode_start[t+1]` inside the rollout and `1 − done` (the last step's
/// dones) at its end, where `V_T` is `last_values`. Returns (advantages, returns), time-major.
pub fn gae_advantages(
    r: &Rollout,
    last_values: &[f32],
    last_dones: &[bool],
    gamma: f64,
    lambda: f64,
) -> (Vec<f32>, Vec<f32>) {
    let (rewards, values, episode_starts, n_envs) =
        (&r.rewards, &r.values, &r.episode_starts, r.n_envs.max(1));
    let t_len = values.len() / n_envs;
    let mut adv = vec![0.0f32; values.len()];
    for e in 0..n_envs {
        let mut last = 0.0f64;
        for t in (0..t_len).rev() {
            let (next_non_terminal, next_value) = if t == t_len - 1 {
                (
                    1.0 - f64::from(u8::from(last_dones[e])),
                    last_values[e] as f64,
                )
            } else {
                let i = (t + 1) * n_envs + e;
                (
                    1.0 - f64::from(u8::from(episode_starts[i])),
                    values[i] as f64,
                )
            };
            let i = t * n_envs + e;
            let delta =
                rewards[i] as f64 + gamma * next_value * next_non_terminal - values[i] as f64;
            last = delta + gamma * lambda * next_non_terminal * last;
            adv[i] = last as f32;
        }
    }
    let returns = adv.iter().zip(values.iter()).map(|(a, v)| a + v).collect();
    (adv, returns)
}

/// `explained_variance(y_pred, y_true) = 1 − Var[y − ŷ]/Var[y]` (NaN when Var[y] = 0).
pub fn explained_variance(pred: &[f32], truth: &[f32]) -> f64 {
    let var = |xs: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = xs.collect();
        let m = v.iter().sum::<f64>() / v.len().max(1) as f64;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len().max(1) as f64
    };
    let vy = var(&mut truth.iter().map(|x| *x as f64));
    if vy == 0.0 {
        return f64::NAN;
    }
    1.0 - var(&mut truth.iter().zip(pred).map(|(t, p)| *t as f64 - *p as f64)) / vy
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gae_by_hand_with_a_mid_rollout_reset_and_a_truncated_end() {
        // one env, 3 steps; an episode ends after step 0 (episode_start[1] = true);
        // the rollout ends mid-episode (done = false) with V_T = 2.
        let (g, l) = (0.5, 0.5);
        let r = Rollout {
            n_envs: 1,
            rewards: vec![1.0, 0.0, 1.0],
            values: vec![0.5, 1.0, 1.5],
            episode_starts: vec![true, true, false],
            ..Default::default()
        };
        let (adv, ret) = gae_advantages(&r, &[2.0], &[false], g, l);
        // t=2: δ = 1 + 0.5·2 − 1.5 = 0.5 → A = 0.5
        // t=1: δ = 0 + 0.5·1.5 − 1 = −0.25 → A = −0.25 + 0.25·0.5 = −0.125
        // t=0: next is a new episode: δ = 1 − 0.5 = 0.5 → A = 0.5
        assert_eq!(adv, vec![0.5, -0.125, 0.5]);
        assert_eq!(ret, vec![1.0, 0.875, 2.0]);
        // a done at the end cuts the bootstrap: δ_2 = 1 − 1.5
        let (adv, _) = gae_advantages(&r, &[2.0], &[true], g, l);
        assert_eq!(adv[2], -0.5);
    }

    #[test]
    fn gae_keeps_envs_apart_time_major() {
        let r = Rollout {
            n_envs: 2,
            rewards: vec![1.0, 0.0],
            values: vec![0.0, 0.0],
            episode_starts: vec![false, false],
            ..Default::default()
        };
        let (adv, _) = gae_advantages(&r, &[0.0, 0.0], &[true, true], 0.9, 0.9);
        assert_eq!(adv, vec![1.0, 0.0]);
    }

    #[test]
    fn explained_variance_is_one_for_perfect_predictions() {
        assert_eq!(explained_variance(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0]), 1.0);
        assert!((explained_variance(&[2.0, 2.0, 2.0], &[1.0, 2.0, 3.0])).abs() < 1e-12);
    }
}
