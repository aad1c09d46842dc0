//! Data-parallel minibatch gradients: a minibatch is cut into a fixed number of contiguous
//! shards, each shard's loss gradient is computed on its own worker (in parallel on the
//! current rayon pool), and the shard gradients are summed in shard order.
//!
//! The shard count is part of the configuration, not the thread count: with one thread the
//! shards run one after the other and give bit-identical results, so a run does not depend on
//! how many cores it had. Changing the shard count changes the order of floating-point sums
//! (the same mathematics, other rounding).
//!
//! Any network plugs in through [`ShardGrad`]: the fused MLP, or a burn module through
//! autodiff ([`crate::rl::ppo::burn_learner`]).

use crate::obs::ACTION_DIM;
use crate::rl::loss::coefs::{LossCoefs, ShardStats};
use crate::rl::loss::shard::{Shard, ShardGrad};
use crate::rl::ppo::rollout::Rollout;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, RwLock};

/// One shard's gathered rows, gradient buffer and network.
pub struct Worker {
    net: Box<dyn ShardGrad>,
    obs: Vec<f32>,
    actions: Vec<f32>,
    old_log_probs: Vec<f32>,
    advantages: Vec<f32>,
    returns: Vec<f32>,
    grad: Vec<f32>,
    stats: ShardStats,
}

impl Worker {
    /// A worker around `net`.
    pub fn new(net: Box<dyn ShardGrad>) -> Self {
        let n = net.n_params();
        Self {
            net,
            obs: Vec::new(),
            actions: Vec::new(),
            old_log_probs: Vec::new(),
            advantages: Vec::new(),
            returns: Vec::new(),
            grad: vec![0.0; n],
            stats: ShardStats::default(),
        }
    }
}

/// What a minibatch is made of: rollout rows `idx` with their normalised advantages and
/// returns (indexed like `idx`).
pub struct Minibatch<'a> {
    /// The rollout.
    pub rollout: &'a Rollout,
    /// Its rows in this minibatch.
    pub idx: &'a [usize],
    /// Normalised advantages, `[idx.len()]`.
    pub advantages: &'a [f32],
    /// Returns of the rollout, `[T·E]`.
    pub returns: &'a [f32],
}

/// The minibatch gradient (sum of the shards', in shard order) into `grad`, and the summed
/// statistics. One shard per worker; shard `k` holds rows `[k·n/S, (k+1)·n/S)`.
pub fn minibatch_grad(
    workers: &mut [Worker],
    params: &[f32],
    mb: &Minibatch<'_>,
    coefs: LossCoefs,
    grad: &mut [f32],
) -> ShardStats {
    let shards = workers.len();
    let stats: Vec<ShardStats> = workers
        .par_iter_mut()
        .enumerate()
        .map(|(k, w)| shard_grad(w, k, shards, params, mb, coefs))
        .collect();
    grad.copy_from_slice(&workers[0].grad);
    for w in &workers[1..] {
        grad.iter_mut().zip(&w.grad).for_each(|(g, x)| *g += *x);
    }
    stats
        .iter()
        .fold(ShardStats::default(), |acc, s| acc.plus(s))
}

/// Shard `k` of `shards`: gathers rows `[k·n/S, (k+1)·n/S)` and writes their gradient to
/// `w.grad`.
fn shard_grad(
    w: &mut Worker,
    k: usize,
    shards: usize,
    params: &[f32],
    mb: &Minibatch<'_>,
    coefs: LossCoefs,
) -> ShardStats {
    let n = mb.idx.len();
    let rows = k * n / shards..(k + 1) * n / shards;
    let r = mb.rollout;
    w.obs.clear();
    w.actions.clear();
    w.old_log_probs.clear();
    w.returns.clear();
    for &i in &mb.idx[rows.clone()] {
        w.obs
            .extend_from_slice(&r.obs[i * r.obs_dim..(i + 1) * r.obs_dim]);
        w.actions
            .extend_from_slice(&r.actions[i * ACTION_DIM..(i + 1) * ACTION_DIM]);
        w.old_log_probs.push(r.log_probs[i]);
        w.returns.push(mb.returns[i]);
    }
    w.advantages.clear();
    w.advantages.extend_from_slice(&mb.advantages[rows]);
    let shard = Shard {
        obs: &w.obs,
        actions: &w.actions,
        old_log_probs: &w.old_log_probs,
        advantages: &w.advantages,
        returns: &w.returns,
        weight: 1.0 / n.max(1) as f32,
        entropy: k == 0,
    };
    w.net.loss_grad(params, &shard, coefs, &mut w.grad)
}

/// What every shard of the current minibatch reads: the parameters and the minibatch.
struct Job {
    params: Vec<f32>,
    idx: Vec<usize>,
    advantages: Vec<f32>,
    coefs: LossCoefs,
}

/// Shards of one update spread over `threads` OS threads that spin between minibatches.
///
/// A PPO update hands work over 2 560 times; with rayon's pool each hand-off put the idle
/// worker to sleep and woke it (futex), ≈ 12 % of the update's time (perf). These threads
/// spin instead, for the length of one update only. Thread `t` always computes the shards
/// `k ≡ t (mod threads)` and the sums run in shard order, so results are those of
/// [`minibatch_grad`] whatever the thread count.
pub struct Team<'a> {
    job: &'a RwLock<Job>,
    workers: &'a [Mutex<Worker>],
    rollout: &'a Rollout,
    returns: &'a [f32],
    threads: usize,
    epoch: &'a AtomicU64,
    done: &'a [AtomicU64],
    failed: &'a AtomicBool,
}

const STOP: u64 = u64::MAX;

fn spin_until(mut ready: impl FnMut() -> bool, failed: &AtomicBool) {
    let mut spins = 0u32;
    while !ready() {
        assert!(!failed.load(Ordering::Acquire), "a shard thread panicked");
        spins = spins.saturating_add(1);
        if spins < 1 << 16 {
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

/// Sets the flag when its thread unwinds, so the waiting side stops spinning.
struct PanicFlag<'a>(&'a AtomicBool);

impl Drop for PanicFlag<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.store(true, Ordering::Release);
        }
    }
}

impl Team<'_> {
    fn run_shards(&self, t: usize) {
        let job = self.job.read().unwrap_or_else(|e| e.into_inner());
        let mb = Minibatch {
            rollout: self.rollout,
            idx: &job.idx,
            advantages: &job.advantages,
            returns: self.returns,
        };
        let shards = self.workers.len();
        for k in (t..shards).step_by(self.threads) {
            let mut w = self.workers[k].lock().unwrap_or_else(|e| e.into_inner());
            w.stats = shard_grad(&mut w, k, shards, &job.params, &mb, job.coefs);
        }
    }

    /// Sets the next minibatch: rollout rows `idx` with their normalised advantages.
    pub fn set_minibatch(&self, idx: &[usize], advantages: &[f32], coefs: LossCoefs) {
        let mut job = self.job.write().unwrap_or_else(|e| e.into_inner());
        job.idx.clear();
        job.idx.extend_from_slice(idx);
        job.advantages.clear();
        job.advantages.extend_from_slice(advantages);
        job.coefs = coefs;
    }

    /// The minibatch gradient into `grad` (as [`minibatch_grad`]) and its summed statistics.
    pub fn grad(&self, grad: &mut [f32]) -> ShardStats {
        let e = self.epoch.load(Ordering::Relaxed) + 1;
        self.epoch.store(e, Ordering::Release);
        self.run_shards(0);
        for d in self.done {
            spin_until(|| d.load(Ordering::Acquire) == e, self.failed);
        }
        let mut stats = ShardStats::default();
        for (k, w) in self.workers.iter().enumerate() {
            let w = w.lock().unwrap_or_else(|e| e.into_inner());
            if k == 0 {
                grad.copy_from_slice(&w.grad);
            } else {
                grad.iter_mut().zip(&w.grad).for_each(|(g, x)| *g += *x);
            }
            stats = stats.plus(&w.stats);
        }
        stats
    }

    /// Changes the parameters between minibatches (the optimiser step).
    pub fn with_params<R>(&self, f: impl FnOnce(&mut [f32]) -> R) -> R {
        f(&mut self.job.write().unwrap_or_else(|e| e.into_inner()).params)
    }
}

/// Runs `body` with a [`Team`] over `workers` on up to `threads` threads (the caller is one)
/// and returns the parameters as `body` left them.
pub fn with_team<R>(
    workers: &mut Vec<Worker>,
    threads: usize,
    rollout: &Rollout,
    returns: &[f32],
    params: Vec<f32>,
    body: impl FnOnce(&Team<'_>) -> R,
) -> (Vec<f32>, R) {
    let threads = threads.clamp(1, workers.len().max(1));
    let cells: Vec<Mutex<Worker>> = workers.drain(..).map(Mutex::new).collect();
    let job = RwLock::new(Job {
        params,
        idx: Vec::new(),
        advantages: Vec::new(),
        coefs: LossCoefs {
            clip_range: 0.0,
            vf_coef: 0.0,
            ent_coef: 0.0,
        },
    });
    let epoch = AtomicU64::new(0);
    let done: Vec<AtomicU64> = (1..threads).map(|_| AtomicU64::new(0)).collect();
    let failed = AtomicBool::new(false);
    let team = Team {
        job: &job,
        workers: &cells,
        rollout,
        returns,
        threads,
        epoch: &epoch,
        done: &done,
        failed: &failed,
    };
    let out = std::thread::scope(|s| {
        for (t, d) in (1..threads).zip(&done) {
            let team = &team;
            s.spawn(move || {
                let _flag = PanicFlag(team.failed);
                let mut seen = 0;
                loop {
                    spin_until(|| team.epoch.load(Ordering::Acquire) != seen, team.failed);
                    seen = team.epoch.load(Ordering::Acquire);
                    if seen == STOP {
                        return;
                    }
                    team.run_shards(t);
                    d.store(seen, Ordering::Release);
                }
            });
        }
        let _flag = PanicFlag(&failed);
        let out = body(&team);
        epoch.store(STOP, Ordering::Release);
        out
    });
    workers.extend(
        cells
            .into_iter()
            .map(|c| c.into_inner().unwrap_or_else(|e| e.into_inner())),
    );
    (
        job.into_inner().unwrap_or_else(|e| e.into_inner()).params,
        out,
    )
}
