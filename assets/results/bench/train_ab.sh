#!/usr/bin/env bash
# A/B of `bench train`: the previous commit's binary (A) against this one (B), alternating, on
# one machine in one run; then B on one thread, B with the burn learner, B on the other configs.
# A is built from commit d9350c3 in its own target dir, e.g.
#   git worktree add ../prev d9350c3 && (cd ../prev && CARGO_TARGET_DIR=$HOME/.cache/throng-prev cargo build --release)
# Usage: A=$HOME/.cache/throng-prev/release/throng bash assets/results/bench/train_ab.sh > out.txt
set -u
cd "$(dirname "$0")/../../.."
A=${A:?set A to the throng binary of the previous commit}
B=${B:-${CARGO_TARGET_DIR:-target}/release/throng}
for i in 1 2; do
  echo "A $($A bench train --updates 2 --json)"
  echo "B $($B bench train --updates 2 --json)"
done
echo "B1 $($B bench train --updates 2 --threads 1 --json)"
echo "Bburn $($B bench train --updates 2 --learner burn --json)"
for c in baseline pss_only; do
  echo "B-$c $($B bench train --updates 2 --config assets/configs/$c.toml --json)"
done
