#!/bin/sh
# Regenerates assets/results/real_crowds/: ORCA, SFM and every shipped learned agent (PSS_Social,
# Baseline, PSS_Only_V0, SARL, DS_RNN, LSTM_RL: each of its training seeds, named <Agent>_s<seed>)
# on the six UCY replay scenarios (assets/scenarios/real_crowds/: recorded crowds, non-reactive,
# scale 0.5), layout seeds 9,10,42,123,456 x EPISODES episodes each (default 20), then
# results.csv and summary.md (summarise.py: per agent the mean and sample std over its training
# seeds of the per-seed rates).
#   sh assets/results/real_crowds/regenerate.sh            (from the repository root)
# THRONG selects the binary (default: cargo run --release).
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
EPISODES=${EPISODES:-20}
OUT=assets/results/real_crowds
SCENES="zara01 zara02 zara03 students001 students003 uni_examples"
for s in $SCENES; do
  set -- --policy orca --name ORCA --policy sfm --name SFM
  for a in pss_social:PSS_Social baseline:Baseline pss_only:PSS_Only_V0 sarl:SARL ds_rnn:DS_RNN lstm_rl:LSTM_RL; do
    for m in 9 10 42 123 456; do
      d=assets/policies/${a%%:*}/seed_$m
      if [ -f "$d/checkpoint.toml" ]; then set -- "$@" --policy "$d" --name "${a#*:}_s$m"; fi
    done
  done
  $THRONG eval "$@" --scenario assets/scenarios/real_crowds/$s.toml \
    --seeds 9,10,42,123,456 --episodes "$EPISODES" --out "$OUT/$s"
  # the per-episode rows are regenerated above; per_seed.csv, summary.md and safe_success.png are shipped
  rm -f "$OUT/$s"/episodes.csv "$OUT/$s"/*.svg "$OUT/$s"/outcomes.png "$OUT/$s"/collisions_freezing.png
done
python3 "$OUT/summarise.py" "$OUT" $SCENES
