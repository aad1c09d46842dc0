#!/usr/bin/env bash
# bench train for the attention baselines (issue 10): SARL with its fused learner and with burn's
# autodiff, DS-RNN with burn's autodiff, and the PSS_Social MLP as the reference point, each with
# the paper's settings (64 envs × 2048 steps, 5 epochs of 256-sample minibatches). `uptime` and
# the CPU time (`/usr/bin/time`-style user/sys from bash's `times`) go beside each line, since the
# 2 cores are shared.
# Usage: B=<throng binary> bash assets/results/bench/train_attention.sh > out.txt
set -u
cd "$(dirname "$0")/../../.."
B=${B:-${CARGO_TARGET_DIR:-target}/release/throng}
run() {
  local tag=$1; shift
  echo "# $(uptime)"
  local t0; t0=$(date +%s.%N)
  local out; out=$( { TIMEFORMAT='cpu user %U s sys %S s'; time "$B" bench train --json "$@"; } 2>&1 )
  echo "$tag $(echo "$out" | head -1)"
  echo "# $tag $(echo "$out" | tail -1), wall $(echo "$(date +%s.%N) - $t0" | bc) s"
}
run SARL-fused --config assets/configs/sarl.toml --updates 2
run SARL-burn --config assets/configs/sarl.toml --updates 1 --learner burn
run DS_RNN-burn --config assets/configs/ds_rnn.toml --updates 1
run PSS_Social-mlp --config assets/configs/pss_social.toml --updates 2
