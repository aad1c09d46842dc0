//! Tests of the LSTM: a hand-computed cell, the packed forward pass against one step at a
//! time, the actor-only step against the full one, backpropagation through time against
//! finite differences, and the sb3-contrib state dict round trip.

use super::{forward::*, loss::*, offsets::*, step::*, workspace::*};
use crate::rl::loss::LossCoefs;
use rand::{RngExt, SeedableRng};

const TINY: LstmOffsets = LstmOffsets::new(LstmDims {
    input: 3,
    hidden: 2,
    head: 3,
    action: 2,
});

fn sig(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// The PyTorch cell in f64, one LSTM, one row.
fn cell_by_hand(
    w_ih: &[f32],
    w_hh: &[f32],
    bias: &[f32],
    x: &[f32],
    h: &[f64],
    c: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let hd = h.len();
    let z: Vec<f64> = (0..4 * hd)
        .map(|r| {
            let xi: f64 = (0..x.len())
                .map(|k| w_ih[r * x.len() + k] as f64 * x[k] as f64)
                .sum();
            let hh: f64 = (0..hd).map(|k| w_hh[r * hd + k] as f64 * h[k]).sum();
            xi + hh + bias[r] as f64
        })
        .collect();
    let mut hn = vec![0.0; hd];
    let mut cn = vec![0.0; hd];
    for j in 0..hd {
        let (i, f, g, o) = (
            sig(z[j]),
            sig(z[hd + j]),
            z[2 * hd + j].tanh(),
            sig(z[3 * hd + j]),
        );
        cn[j] = f * c[j] + i * g;
        hn[j] = o * cn[j].tanh();
    }
    (hn, cn)
}

#[test]
fn lstm_cell_matches_hand_computation_and_resets_at_an_episode_start() {
    // fixed weights: one sequence of 3 steps, episode start at step 2 (a reset inside it)
    let lay = TINY;
    let p: Vec<f32> = (0..lay.n_params)
        .map(|k| ((k * 37 % 23) as f32 - 11.0) / 13.0)
        .collect();
    let (i, hd) = (3, 2);
    let xs = [0.5f32, -1.0, 2.0, 1.5, 0.0, -0.5, -2.0, 1.0, 0.25];
    let starts = [false, false, true];
    let h0 = [0.3f32, -0.2, 0.1, 0.4];
    let c0 = [-0.5f32, 0.6, 0.2, -0.1];
    let mut ws = LstmWorkspace::default();
    let sizes = [1, 1, 1];
    forward(
        &lay,
        &p,
        &SeqBatch {
            batch_sizes: &sizes,
            x: &xs,
            starts: &starts,
            h0: &h0,
            c0: &c0,
        },
        &mut ws,
    );
    let sd = lay.state_dict_from_flat(&p);
    for (l, name) in ["lstm_actor", "lstm_critic"].iter().enumerate() {
        let w_ih = &sd[&format!("{name}.weight_ih_l0")].values;
        let w_hh = &sd[&format!("{name}.weight_hh_l0")].values;
        let bias: Vec<f32> = (0..4 * hd)
            .map(|r| p[lay.b_ih[l] + r] + p[lay.b_hh[l] + r])
            .collect();
        let mut h: Vec<f64> = h0[l * hd..(l + 1) * hd].iter().map(|v| *v as f64).collect();
        let mut c: Vec<f64> = c0[l * hd..(l + 1) * hd].iter().map(|v| *v as f64).collect();
        for t in 0..3 {
            if starts[t] {
                h.fill(0.0);
                c.fill(0.0);
            }
            (h, c) = cell_by_hand(w_ih, w_hh, &bias, &xs[t * i..(t + 1) * i], &h, &c);
            for j in 0..hd {
                let got_h = ws.h[t * 2 * hd + l * hd + j] as f64;
                let got_c = ws.c[t * 2 * hd + l * hd + j] as f64;
                assert!(
                    (got_h - h[j]).abs() < 1e-6,
                    "lstm {l} t {t} h{j}: {got_h} vs {}",
                    h[j]
                );
                assert!(
                    (got_c - c[j]).abs() < 1e-6,
                    "lstm {l} t {t} c{j}: {got_c} vs {}",
                    c[j]
                );
            }
        }
    }
    // the reset is real: without it step 2 differs
    let mut ws2 = LstmWorkspace::default();
    forward(
        &lay,
        &p,
        &SeqBatch {
            batch_sizes: &sizes,
            x: &xs,
            starts: &[false; 3],
            h0: &h0,
            c0: &c0,
        },
        &mut ws2,
    );
    assert_ne!(ws.h[8..12], ws2.h[8..12]);
    assert_eq!(ws.h[..8], ws2.h[..8]);
}

#[test]
fn packed_sequences_equal_one_step_at_a_time() {
    // three sequences of lengths 3, 2, 1 (packed) against stepping each on its own
    let lay = TINY;
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(1);
    let p = lay.initial_params(0.0, &mut rng);
    let lens = [3usize, 2, 1];
    let sizes = [3usize, 2, 1];
    let x: Vec<f32> = (0..6 * 3).map(|k| (k as f32 * 0.37).sin()).collect();
    let starts = [true, false, false, false, false, false];
    let h0: Vec<f32> = (0..12).map(|k| (k as f32 * 0.5).cos() * 0.3).collect();
    let c0: Vec<f32> = (0..12).map(|k| (k as f32 * 0.9).sin() * 0.3).collect();
    let mut ws = LstmWorkspace::default();
    let b = SeqBatch {
        batch_sizes: &sizes,
        x: &x,
        starts: &starts,
        h0: &h0,
        c0: &c0,
    };
    forward(&lay, &p, &b, &mut ws);
    let packed_mu = ws.mu[..6 * 2].to_vec();
    let offs = [0usize, 3, 5];
    for (s, &len) in lens.iter().enumerate() {
        let mut state = LstmState {
            h: h0[s * 4..(s + 1) * 4].to_vec(),
            c: c0[s * 4..(s + 1) * 4].to_vec(),
        };
        let mut w1 = LstmWorkspace::default();
        for (t, off) in offs.iter().enumerate().take(len) {
            let row = off + s;
            step(
                &lay,
                &p,
                &x[row * 3..(row + 1) * 3],
                &starts[row..row + 1],
                &mut state,
                &mut w1,
            );
            assert_eq!(
                w1.mu[..2],
                packed_mu[row * 2..(row + 1) * 2],
                "seq {s} t {t}"
            );
        }
    }
}

#[test]
fn the_actor_step_gives_the_full_steps_mu_bit_for_bit() {
    // the paper's sizes (gemm's blocking depends on them), weights away from the init,
    // 60 steps with an episode start at step 25
    let lay = PAPER;
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(7);
    let mut p = lay.initial_params(-0.5, &mut rng);
    for v in &mut p {
        *v += rng.random_range(-0.05..0.05);
    }
    let inp = lay.dims.input;
    let hd = lay.dims.hidden;
    let (mut full, mut wf) = (LstmState::zeros(&lay, 1), LstmWorkspace::default());
    let (mut h, mut c, mut wa) = (vec![0.0; hd], vec![0.0; hd], LstmWorkspace::default());
    let mut seen = std::collections::HashSet::new();
    for t in 0..60 {
        let x: Vec<f32> = (0..inp).map(|_| rng.random_range(-3.0f32..3.0)).collect();
        let start = t == 25;
        if start {
            h.fill(0.0);
            c.fill(0.0);
        }
        step(&lay, &p, &x, &[start], &mut full, &mut wf);
        actor_step(&lay, &p, &x, &mut h, &mut c, &mut wa);
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&wa.mu[..5]), bits(&wf.mu[..5]), "μ at step {t}");
        assert_eq!(bits(&h), bits(&full.h[..hd]), "h at step {t}");
        assert_eq!(bits(&c), bits(&full.c[..hd]), "c at step {t}");
        seen.insert(bits(&wa.mu[..5]));
    }
    assert_eq!(seen.len(), 60, "μ changes from step to step");
}

#[test]
fn backpropagation_through_time_matches_finite_differences() {
    let lay = TINY;
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(3);
    let mut p = lay.initial_params(-0.3, &mut rng);
    // larger heads so their gradients are not tiny
    for x in &mut p[lay.w1[0]..lay.log_std] {
        *x += rng.random_range(-0.5..0.5);
    }
    let sizes = [3usize, 2, 2, 1];
    let n: usize = sizes.iter().sum();
    let x: Vec<f32> = (0..n * 3).map(|_| rng.random_range(-1.5..1.5)).collect();
    let mut starts = vec![false; n];
    starts[0] = true;
    starts[6] = true; // a reset inside sequence 0 at step 2
    let h0: Vec<f32> = (0..12).map(|_| rng.random_range(-0.5..0.5)).collect();
    let c0: Vec<f32> = (0..12).map(|_| rng.random_range(-0.5..0.5)).collect();
    let b = SeqBatch {
        batch_sizes: &sizes,
        x: &x,
        starts: &starts,
        h0: &h0,
        c0: &c0,
    };
    let actions: Vec<f32> = (0..n * 2).map(|_| rng.random_range(-1.0..1.0)).collect();
    let adv: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let ret: Vec<f32> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
    // old log-probs equal to the current ones: ratio 1, inside the clip range, smooth
    let mut ws = LstmWorkspace::default();
    forward(&lay, &p, &b, &mut ws);
    let ls = &p[lay.log_std..];
    let old: Vec<f32> = (0..n)
        .map(|i| {
            crate::rl::ops::gaussian::log_prob(
                &actions[i * 2..i * 2 + 2],
                &ws.mu[i * 2..i * 2 + 2],
                ls,
            ) as f32
        })
        .collect();
    let t = SeqTargets {
        actions: &actions,
        old_log_probs: &old,
        advantages: &adv,
        returns: &ret,
        weight: 1.0 / n as f32,
        entropy: true,
    };
    let c = LossCoefs {
        clip_range: 10.0,
        vf_coef: 0.5,
        ent_coef: 0.01,
    };
    let mut grad = vec![0.0; lay.n_params];
    loss_grad(&lay, &p, &b, &t, c, &mut ws, &mut grad);
    // the loss in f64 from the forward pass, as a function of the parameters
    let loss = |q: &[f32]| -> f64 {
        let mut w = LstmWorkspace::default();
        forward(&lay, q, &b, &mut w);
        let ls = &q[lay.log_std..];
        let mut l = 0.0;
        for i in 0..n {
            let lp = crate::rl::ops::gaussian::log_prob(
                &actions[i * 2..i * 2 + 2],
                &w.mu[i * 2..i * 2 + 2],
                ls,
            );
            let r = (lp - old[i] as f64).exp();
            l -= adv[i] as f64 * r / n as f64;
            l += 0.5 * (w.v[i] as f64 - ret[i] as f64).powi(2) / n as f64;
        }
        l - 0.01 * crate::rl::ops::gaussian::entropy(ls)
    };
    let mut worst = 0.0f64;
    let mut checked = 0;
    for k in 0..lay.n_params {
        let eps = 1e-2f32;
        let mut q = p.clone();
        q[k] = p[k] + eps;
        let up = loss(&q);
        q[k] = p[k] - eps;
        let down = loss(&q);
        let fd = (up - down) / (2.0 * eps as f64);
        let err = (fd - grad[k] as f64).abs() / (fd.abs() + grad[k].abs() as f64 + 1e-3);
        worst = worst.max(err);
        checked += usize::from(fd.abs() > 1e-4);
    }
    assert!(
        checked > lay.n_params / 2,
        "only {checked} non-zero gradients"
    );
    assert!(worst < 0.03, "worst relative error {worst}");
    // the recurrent weights get gradient through time, and the reset cut it
    assert!(
        grad[lay.w_hh[0]..lay.w_hh[0] + 16]
            .iter()
            .any(|g| g.abs() > 1e-5)
    );
}

#[test]
fn state_dict_round_trips_with_sb3_contrib_names() {
    let mut rng = rand::rngs::Xoshiro256PlusPlus::seed_from_u64(5);
    let p = PAPER.initial_params(0.0, &mut rng);
    let sd = PAPER.state_dict_from_flat(&p);
    assert_eq!(sd["lstm_actor.weight_ih_l0"].shape, vec![1024, 115]);
    assert_eq!(sd["lstm_critic.weight_hh_l0"].shape, vec![1024, 256]);
    assert_eq!(sd["mlp_extractor.policy_net.0.weight"].shape, vec![64, 256]);
    assert!(
        sd["lstm_critic.bias_hh_l0"]
            .values
            .iter()
            .all(|v| v.abs() < 1.0 / 16.0)
    );
    assert_eq!(sd.len(), 21);
    assert_eq!(PAPER.flat_from_state_dict(&sd).unwrap(), p);
    let mut extra = sd.clone();
    extra.insert("critic.weight".into(), sd["log_std"].clone());
    assert!(PAPER.flat_from_state_dict(&extra).is_err());
}
