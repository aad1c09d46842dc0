#!/usr/bin/env bash
# Regenerates this folder: PSS_Social trained by throng with the paper's protocol for the five
# seeds, each run's best/ and final/ evaluated on validation layouts (seeds 1–5, disjoint from the
# paper's five) and on the paper's test protocol (its own layout seed, N = 11…23), then
# summarise.py picks one checkpoint per run by the validation rule and writes the tables.
# Usage: bash assets/results/pss_social/regenerate.sh [runs folder]   (≈ 5 × 4–9 min on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/../../.."
runs="${1:-runs/pss_social}"
here=assets/results/pss_social
throng() { cargo run --release --quiet -- "$@"; }
for s in 9 10 42 123 456; do
  [ -f "$runs/seed_$s/final/checkpoint.toml" ] ||
    throng train --config assets/configs/pss_social.toml --seed "$s" --out "$runs/seed_$s"
  for c in best final; do
    throng eval --policy "$runs/seed_$s/$c" --name "seed${s}_$c" --seeds 1,2,3,4,5 \
      --out "results/pss_social_val/seed${s}_$c" > /dev/null
    cp "results/pss_social_val/seed${s}_$c/per_seed.csv" "$here/val_seed${s}_$c.csv"
    throng eval --policy "$runs/seed_$s/$c" --name "seed${s}_$c" --seeds "$s" \
      --densities 11,13,15,17,19,21,23 --out "results/pss_social_test/seed${s}_$c" > /dev/null
    cp "results/pss_social_test/seed${s}_$c/per_seed.csv" "$here/test_seed${s}_$c.csv"
  done
  cp "$runs/seed_$s/metrics.csv" "$here/training_seed$s.csv"
done
# the shipped policy (seed 42's checkpoint by the rule) and seed 42's best/ on the full sweep
throng eval --policy assets/policies/pss_social --densities 11,13,15,17,19,21,23 \
  --out results/pss_social_shipped > /dev/null
cp results/pss_social_shipped/per_seed.csv "$here/shipped_sweep.csv"
throng eval --policy "$runs/seed_42/best" --name seed42_best --densities 11,13,15,17,19,21,23 \
  --out results/pss_social_seed42_best > /dev/null
cp results/pss_social_seed42_best/per_seed.csv "$here/seed42_best_sweep.csv"
python3 "$here/summarise.py" "$here"
