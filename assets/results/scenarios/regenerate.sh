#!/bin/sh
# Regenerates assets/results/scenarios/: ORCA, SFM and the default PSS_Social policy (seed_42, trained
# on the paper's empty arena, blind to obstacles) on the four shipped scenario files, seeds
# 9,10,42,123,456 × 100 episodes each, and the lidar policies (assets/policies/pss_social_lidar/
# and lstm_rl_lidar/, seed_S for each training seed S, trained on the lidar variants of the four
# files: select_lidar.sh) on those variants (assets/scenarios/lidar/: the same scenarios, the
# observation plus 32 rays), then results.csv side by side.
#   sh assets/results/scenarios/regenerate.sh            (from the repository root)
# THRONG selects the binary (default: cargo run --release).
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
OUT=assets/results/scenarios
for s in doorway corridor_pillars crossing_flows bottleneck_40; do
  $THRONG eval --force --policy orca --policy sfm --policy assets/policies/pss_social/seed_42 \
    --scenario assets/scenarios/$s.toml --seeds 9,10,42,123,456 --episodes 100 \
    --out "$OUT/$s"
  # every shipped training seed of the lidar policies, each on all five layout seeds, named
  # <Agent>_s<seed> (summarise.py adds their pooled row, <Agent>)
  set --
  for a in pss_social_lidar:PSS_Social_lidar lstm_rl_lidar:LSTM_RL_lidar; do
    for m in 9 10 42 123 456; do
      d=assets/policies/${a%%:*}/seed_$m
      if [ -f "$d/checkpoint.toml" ]; then set -- "$@" --policy "$d" --name "${a#*:}_s$m"; fi
    done
  done
  if [ $# -gt 0 ]; then
    $THRONG eval --force "$@" --scenario assets/scenarios/lidar/$s.toml --seeds 9,10,42,123,456 \
      --episodes 100 --out "$OUT/$s/lidar"
  fi
done
python3 "$OUT/summarise.py" "$OUT" doorway corridor_pillars crossing_flows bottleneck_40
# The per-episode rows and plots are regenerated above; only the tables are shipped.
for s in doorway corridor_pillars crossing_flows bottleneck_40; do
  rm -f "$OUT/$s"/episodes.csv "$OUT/$s"/*.png "$OUT/$s"/*.svg
  rm -f "$OUT/$s"/lidar/episodes.csv "$OUT/$s"/lidar/*.png "$OUT/$s"/lidar/*.svg
done
