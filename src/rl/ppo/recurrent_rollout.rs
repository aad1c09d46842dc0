//! sb3-contrib's `RecurrentRolloutBuffer`: the rollout plus the LSTM states each step started
//! from, and the way its minibatches are cut into sequences.
//!
//! The cut, as `RecurrentRolloutBuffer.get` / `_get_samples` / `create_sequencers` do it:
//! 1. the rollout is flattened env-major (`swap_and_flatten`: index `j = e·T + t`);
//! 2. every epoch draws one split index and rotates the indices, `[split..N, 0..split]`
//!    ("trick to shuffle a bit: keep the sequence order but split the indices in two");
//! 3. the rotated indices are cut into minibatches of `batch_size` consecutive entries;
//! 4. inside a minibatch a sequence starts at its first entry, at every episode start and at
//!    every env change (`t = 0`), and ends just before the next start;
//! 5. each sequence starts from the LSTM states stored at its first step, and is padded to the
//!    longest one with a mask (`pad`, `pad_and_flatten`); throng packs the real steps instead
//!    ([`crate::rl::networks::lstm`]), which gives the same masked loss.

use crate::rl::ppo::rollout::Rollout;

/// A rollout with the recurrent states each step started from (time-major, as [`Rollout`]).
#[derive(Clone, Debug, Default)]
pub struct RecurrentRollout {
    /// Observations, actions, log-probs, values, rewards, episode starts.
    pub base: Rollout,
    /// Width of one stored state (2H: actor | critic).
    pub state_width: usize,
    /// Hidden states before each step `[T·E, 2H]` (`hidden_states_pi` | `hidden_states_vf`).
    pub h: Vec<f32>,
    /// Cell states before each step `[T·E, 2H]` (`cell_states_pi` | `cell_states_vf`).
    pub c: Vec<f32>,
}

impl RecurrentRollout {
    /// Empties the buffer, keeping capacity.
    pub fn clear(&mut self) {
        self.base.clear();
        self.h.clear();
        self.c.clear();
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.base.values.len()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The time-major storage row of env-major index `j` (`swap_and_flatten`'s order).
    pub fn row(&self, j: usize) -> usize {
        let t_len = self.base.steps().max(1);
        (j % t_len) * self.base.n_envs + j / t_len
    }
}

/// One sequence of a minibatch: `len` consecutive env-major indices from `first`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sequence {
    /// Env-major index of its first step.
    pub first: usize,
    /// Position of its first step inside the minibatch.
    pub at: usize,
    /// Steps.
    pub len: usize,
}

/// The minibatches of one epoch (steps 2–3 of the module docs): `0..n` rotated at `split`,
/// cut into chunks of `batch_size` (the last one shorter).
pub fn epoch_minibatches(n: usize, batch_size: usize, split: usize) -> Vec<Vec<usize>> {
    let rotated: Vec<usize> = (split..n).chain(0..split.min(n)).collect();
    rotated
        .chunks(batch_size.max(1))
        .map(<[usize]>::to_vec)
        .collect()
}

/// The sequences of one minibatch (`create_sequencers`): a sequence starts at the first index,
/// at every episode start and at every env change; `episode_start(j)` and `env_change(j)` are
/// of env-major index `j`.
///
/// # Panics
/// When a sequence would not be consecutive in env-major order (a caller bug: the rotated
/// indices only wrap at `j = 0`, which is an env change).
pub fn create_sequences(
    batch: &[usize],
    episode_start: impl Fn(usize) -> bool,
    env_change: impl Fn(usize) -> bool,
) -> Vec<Sequence> {
    let mut out: Vec<Sequence> = Vec::new();
    for (pos, &j) in batch.iter().enumerate() {
        if pos == 0 || episode_start(j) || env_change(j) {
            out.push(Sequence {
                first: j,
                at: pos,
                len: 1,
            });
        } else {
            let s = out
                .last_mut()
                .expect("invariant: position 0 opened a sequence");
            assert_eq!(s.first + s.len, j, "a sequence must be consecutive");
            s.len += 1;
        }
    }
    out
}

/// sb3-contrib's `pad`: each sequence's values (`width` per step, taken from `values` indexed by
/// minibatch position) padded with `fill` to the longest sequence, `[n_seq, max_len, width]`.
pub fn pad<T: Copy>(seqs: &[Sequence], values: &[T], width: usize, fill: T) -> Vec<T> {
    let max_len = seqs.iter().map(|s| s.len).max().unwrap_or(0);
    let mut out = vec![fill; seqs.len() * max_len * width];
    for (k, s) in seqs.iter().enumerate() {
        let src = &values[s.at * width..(s.at + s.len) * width];
        out[k * max_len * width..][..s.len * width].copy_from_slice(src);
    }
    out
}

/// The mask of the padded layout (`pad_and_flatten(np.ones_like(...))`): true on real steps.
pub fn padding_mask(seqs: &[Sequence]) -> Vec<bool> {
    pad(
        seqs,
        &vec![true; seqs.iter().map(|s| s.at + s.len).max().unwrap_or(0)],
        1,
        false,
    )
}

/// Sequences packed for the network ([`crate::rl::networks::lstm::workspace::SeqBatch`]): sorted by length, longest
/// first (stable), then laid out step-major.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Packed {
    /// Live sequences per step.
    pub batch_sizes: Vec<usize>,
    /// Env-major index of each packed row.
    pub rows: Vec<usize>,
    /// Env-major index of each packed sequence's first step (its stored state).
    pub firsts: Vec<usize>,
}

/// Packs `seqs` (see [`Packed`]).
pub fn pack(seqs: &[Sequence]) -> Packed {
    let mut order: Vec<&Sequence> = seqs.iter().collect();
    order.sort_by_key(|s| std::cmp::Reverse(s.len));
    let max_len = order.first().map_or(0, |s| s.len);
    let mut p = Packed {
        firsts: order.iter().map(|s| s.first).collect(),
        ..Default::default()
    };
    for t in 0..max_len {
        let live = order.iter().take_while(|s| s.len > t).count();
        p.batch_sizes.push(live);
        p.rows.extend(order[..live].iter().map(|s| s.first + t));
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two envs × 5 steps. Env 0: an episode ends after t = 1 (start at t = 2); env 1: starts
    /// at t = 0 (a fresh episode) and again at t = 4. Env-major: j = e·5 + t.
    fn hand_made() -> (Vec<bool>, impl Fn(usize) -> bool) {
        let t_len = 5;
        // time-major episode starts: [t][e]
        let time_major = [
            [false, true],
            [false, false],
            [true, false],
            [false, false],
            [false, true],
        ];
        let env_major: Vec<bool> = (0..10).map(|j| time_major[j % t_len][j / t_len]).collect();
        (env_major, move |j: usize| j.is_multiple_of(t_len))
    }

    #[test]
    fn minibatches_cut_sequences_at_episode_and_env_boundaries() {
        let (starts, env_change) = hand_made();
        let start = |j: usize| starts[j];
        // split at 3, batch 4: [3 4 5 6] [7 8 9 0] [1 2]
        let mbs = epoch_minibatches(10, 4, 3);
        assert_eq!(mbs, vec![vec![3, 4, 5, 6], vec![7, 8, 9, 0], vec![1, 2]]);
        // mb 0: seq at j = 3 (minibatch start) len 2, then env 1 starts at j = 5 (len 2)
        let s0 = create_sequences(&mbs[0], start, &env_change);
        assert_eq!(
            s0,
            vec![
                Sequence {
                    first: 3,
                    at: 0,
                    len: 2
                },
                Sequence {
                    first: 5,
                    at: 2,
                    len: 2
                },
            ]
        );
        // mb 1: j = 7, 8 (env 1, t = 2, 3), j = 9 is an episode start, j = 0 an env change
        let s1 = create_sequences(&mbs[1], start, &env_change);
        assert_eq!(
            s1,
            vec![
                Sequence {
                    first: 7,
                    at: 0,
                    len: 2
                },
                Sequence {
                    first: 9,
                    at: 2,
                    len: 1
                },
                Sequence {
                    first: 0,
                    at: 3,
                    len: 1
                },
            ]
        );
        // mb 2: j = 1 starts (minibatch start), j = 2 is an episode start
        let s2 = create_sequences(&mbs[2], start, &env_change);
        assert_eq!(s2.len(), 2);
        // padding of mb 1 to length 2 with its mask, values = the env-major indices
        let vals: Vec<i32> = mbs[1].iter().map(|&j| j as i32).collect();
        assert_eq!(pad(&s1, &vals, 1, -1), vec![7, 8, 9, -1, 0, -1]);
        assert_eq!(
            padding_mask(&s1),
            vec![true, true, true, false, true, false]
        );
        // packed: longest first, step-major; each sequence's stored state at its first step
        let p = pack(&s1);
        assert_eq!(p.batch_sizes, vec![3, 1]);
        assert_eq!(p.rows, vec![7, 9, 0, 8]);
        assert_eq!(p.firsts, vec![7, 9, 0]);
    }

    #[test]
    fn every_transition_is_in_exactly_one_sequence_per_epoch() {
        let (starts, env_change) = hand_made();
        for split in 0..10 {
            let mut seen = vec![0; 10];
            for mb in epoch_minibatches(10, 3, split) {
                for s in create_sequences(&mb, |j| starts[j], &env_change) {
                    (s.first..s.first + s.len).for_each(|j| seen[j] += 1);
                }
            }
            assert_eq!(seen, vec![1; 10], "split {split}");
        }
    }

    #[test]
    fn env_major_index_maps_to_the_time_major_row() {
        let r = RecurrentRollout {
            base: Rollout {
                n_envs: 2,
                values: vec![0.0; 10],
                ..Default::default()
            },
            ..Default::default()
        };
        // j = e·5 + t → t·2 + e
        assert_eq!(r.row(0), 0);
        assert_eq!(r.row(1), 2);
        assert_eq!(r.row(5), 1);
        assert_eq!(r.row(9), 9);
    }
}
