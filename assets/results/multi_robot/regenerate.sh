#!/bin/sh
# Regenerates assets/results/multi_robot/: ORCA and SFM robots among each other
# (`throng eval --robots K`, docs/multi-robot.md) for K = 2, 4, 8 in the paper's random scenario
# at N = 11 and 21, layout seeds 9, 10, 42, 123, 456, 100 episodes each; k{K}/ holds each run's
# multi_robot_summary.{csv,md} (the per-episode CSV is left out for size), table.csv all their rows.
#   sh assets/results/multi_robot/regenerate.sh            (from the repository root)
# THRONG selects the binary (default: cargo run --release).
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
OUT=assets/results/multi_robot
for k in 2 4 8; do
  $THRONG eval --force --robots "$k" --policy orca --policy sfm --densities 11,21 \
    --seeds 9,10,42,123,456 --episodes 100 --out "$OUT/k$k" > /dev/null
  rm -f "$OUT/k$k/multi_robot_episodes.csv"
done
{
  head -n 1 "$OUT/k2/multi_robot_summary.csv"
  for k in 2 4 8; do tail -n +2 "$OUT/k$k/multi_robot_summary.csv"; done
} > "$OUT/table.csv"
