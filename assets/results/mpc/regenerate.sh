#!/bin/sh
# Regenerates assets/results/mpc/: the sampling-MPC robot (`--policy mpc`, src/eval/mpc.rs) beside
# ORCA and SFM on the paper's sweep (random scenario, N = 11…21, layout seeds 9, 10, 42, 123, 456,
# 100 episodes each) and on every shipped UCY replay, plain and reactive
# (assets/scenarios/real_crowds/ and real_crowds/reactive/, the same seeds × 20 episodes), then
# summary.md (summarise.py). About 2 min on 2 cores.
#   sh assets/results/mpc/regenerate.sh            (from the repository root)
# THRONG selects the binary (default: cargo run --release).
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
OUT=assets/results/mpc
POLICIES="--policy mpc --policy orca --policy sfm"
$THRONG eval --force $POLICIES --out "$OUT/paper_sweep" > /dev/null
for variant in plain reactive; do
  dir=assets/scenarios/real_crowds
  [ "$variant" = reactive ] && dir=$dir/reactive
  for s in zara01 zara02 zara03 students001 students003 uni_examples; do
    $THRONG eval --force $POLICIES --scenario "$dir/$s.toml" --seeds 9,10,42,123,456 \
      --episodes 20 --out "$OUT/$variant/$s" > /dev/null
  done
done
python3 "$OUT/summarise.py" "$OUT"
