//! Single-thread timing of the LSTM learner's pieces on one shard of a paper-sized minibatch
//! (1024 samples in sequences of a training rollout's lengths): the whole forward and
//! forward + backward, and each gemm shape on its own. `cargo run --release --example
//! lstm_kernels [rows] [mean_len]`.

use rand::{RngExt, SeedableRng};
use throng::rl::loss::LossCoefs;
use throng::rl::networks::lstm::{self, LstmWorkspace, PAPER, SeqBatch, SeqTargets};
use throng::rl::ops::kernels::{Mat, matmul};
use throng::rl::ppo::recurrent_rollout::{Sequence, pack};

/// Seconds of CPU time this thread has used (the machine is shared: wall time would count
/// other processes' turns).
fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid timespec out-pointer for the calling thread's clock.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

fn time(label: &str, flops: f64, reps: usize, mut f: impl FnMut()) {
    f();
    let t = thread_cpu_s();
    for _ in 0..reps {
        f();
    }
    let s = (thread_cpu_s() - t) / reps as f64;
    println!(
        "{label:<44} {:>8.3} ms  {:>6.1} GFLOP/s",
        s * 1e3,
        flops / s / 1e9
    );
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let rows = args.first().copied().unwrap_or(1024);
    let mean_len = args.get(1).copied().unwrap_or(30);
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
    // sequence lengths 1..2·mean, summing to `rows`
    let mut seqs = Vec::new();
    let mut at = 0;
    while at < rows {
        let len = rng.random_range(1..2 * mean_len).min(rows - at);
        seqs.push(Sequence { first: at, at, len });
        at += len;
    }
    let p = pack(&seqs);
    let n = p.rows.len();
    let d = PAPER.dims;
    let w = 2 * d.hidden;
    let params = PAPER.initial_params(0.0, &mut rng);
    let mut v = |k: usize| -> Vec<f32> { (0..k).map(|_| rng.random_range(-1.0..1.0)).collect() };
    let x = v(n * d.input);
    let starts: Vec<bool> = (0..n).map(|r| r < seqs.len()).collect();
    let (h0, c0) = (v(seqs.len() * w), v(seqs.len() * w));
    let (actions, adv, ret) = (v(n * d.action), v(n), v(n));
    let old: Vec<f32> = vec![-7.0; n];
    let b = SeqBatch {
        batch_sizes: &p.batch_sizes,
        x: &x,
        starts: &starts,
        h0: &h0,
        c0: &c0,
    };
    let t = SeqTargets {
        actions: &actions,
        old_log_probs: &old,
        advantages: &adv,
        returns: &ret,
        weight: 1.0 / n as f32,
        entropy: true,
    };
    let coefs = LossCoefs {
        clip_range: 0.2,
        vf_coef: 0.5,
        ent_coef: 0.01,
    };
    println!(
        "{n} rows in {} sequences (longest {}), {} steps",
        seqs.len(),
        p.batch_sizes.len(),
        p.batch_sizes.len()
    );
    let mut ws = LstmWorkspace::default();
    let mut grad = vec![0.0; PAPER.n_params];
    let fwd = (d.forward_flops() * n) as f64;
    let train = (d.train_flops() * n) as f64;
    time("forward", fwd, 5, || {
        lstm::forward(&PAPER, &params, &b, &mut ws)
    });
    time("forward + backward (loss_grad)", train, 5, || {
        lstm::loss_grad(&PAPER, &params, &b, &t, coefs, &mut ws, &mut grad);
    });
    // the gemm shapes of `lstm::forward` / `backward`, as laid out there (weights transposed)
    let h = d.hidden;
    let mut g = v(n * 8 * h);
    let g0 = g.clone();
    let wih_t = &params[PAPER.w_ih..PAPER.w_ih + 8 * h * d.input];
    time(
        "input projection x·W_ihᵀ [N,115]x[115,2048]",
        (2 * n * d.input * 8 * h) as f64,
        5,
        || {
            matmul(
                &mut g,
                8 * h,
                Mat::rows(&x, n, d.input, d.input),
                Mat::rows(wih_t, d.input, 8 * h, 8 * h),
                false,
            )
        },
    );
    let whh_t = &params[PAPER.w_hh[0]..PAPER.w_hh[0] + 4 * h * h];
    let hp = v(n * w);
    let steps_flops: f64 = p
        .batch_sizes
        .iter()
        .map(|&m| (2 * 2 * m * h * 4 * h) as f64)
        .sum();
    time(
        "recurrent h·W_hhᵀ per step, both LSTMs",
        steps_flops,
        5,
        || {
            let mut o = 0;
            for &m in &p.batch_sizes {
                for l in 0..2 {
                    matmul(
                        &mut g[o * 8 * h + l * 4 * h..],
                        8 * h,
                        Mat::rows(&hp[o * w + l * h..], m, h, w),
                        Mat::rows(whh_t, h, 4 * h, 4 * h),
                        true,
                    );
                }
                o += m;
            }
        },
    );
    let whh: Vec<f32> = (0..4 * h * h)
        .map(|e| whh_t[(e % h) * 4 * h + e / h])
        .collect();
    let mut dh = vec![0.0f32; n * w];
    g.copy_from_slice(&g0);
    time(
        "backward ∂h_prev = ∂G·W_hh per step",
        steps_flops,
        5,
        || {
            let mut o = 0;
            for &m in &p.batch_sizes {
                for l in 0..2 {
                    matmul(
                        &mut dh[l * h..],
                        w,
                        Mat::rows(&g[o * 8 * h + l * 4 * h..], m, 4 * h, 8 * h),
                        Mat::rows(&whh, 4 * h, h, h),
                        false,
                    );
                }
                o += m;
            }
        },
    );
    let mut gw = vec![0.0f32; 8 * h * d.input];
    time(
        "∂W_ihᵀ = xᵀ·∂G [115,N]x[N,2048]",
        (2 * n * d.input * 8 * h) as f64,
        5,
        || {
            matmul(
                &mut gw,
                8 * h,
                Mat::rows(&x, n, d.input, d.input).t(),
                Mat::rows(&g, n, 8 * h, 8 * h),
                false,
            )
        },
    );
    let mut gh = vec![0.0f32; 4 * h * h];
    time(
        "∂W_hhᵀ = h_prevᵀ·∂G, both LSTMs",
        (2 * 2 * n * h * 4 * h) as f64,
        5,
        || {
            for l in 0..2 {
                matmul(
                    &mut gh,
                    4 * h,
                    Mat::rows(&hp[l * h..], n, h, w).t(),
                    Mat::rows(&g[l * 4 * h..], n, 4 * h, 8 * h),
                    false,
                );
            }
        },
    );
    let (mut c, mut tc, mut hh) = (
        vec![0.0f32; n * w],
        vec![0.0f32; n * w],
        vec![0.0f32; n * w],
    );
    time(
        "cell forward (σ, tanh, c, h), all rows, + copy",
        0.0,
        5,
        || {
            g.copy_from_slice(&g0);
            lstm::cell::lstm_cell(&mut g, &hp, &mut c, &mut tc, &mut hh, h);
        },
    );
    let act = g.clone();
    let mut dc = vec![0.0f32; n * w];
    time("cell backward, all rows, + copies", 0.0, 5, || {
        g.copy_from_slice(&act);
        dc.fill(0.0);
        lstm::cell::lstm_cell_backward(&mut g, &hp, &tc, &hh, &mut dc, h);
    });
    time("the copies alone", 0.0, 5, || {
        g.copy_from_slice(&act);
        dc.fill(0.0);
    });
}
