#!/usr/bin/env bash
# Regenerates assets/results/AGENT/ (AGENT = pss_social | baseline | pss_only | sarl | ds_rnn | lstm_rl, or
# pss_social_unicycle: PSS_Social on the unicycle base, docs/kinematics.md, evaluated on that base, or pss_social_ucy:
# PSS_Social trained among the calibrated crowd, docs/realism.md, validated among it): the agent trained
# by throng with the paper's protocol for the five seeds (runs already in RUNS are reused), each
# run's best/ and final/ evaluated on validation layouts (seeds 1–5, disjoint from the paper's
# five) and on the paper's test protocol (its own layout seed, N = 11…23); summarise.py then
# picks one checkpoint per run by the validation rule and writes selection.csv and summary.md.
# The chosen checkpoints are shipped as assets/policies/AGENT/seed_S/ (what `throng reproduce` reads).
# Usage: bash assets/results/regenerate.sh AGENT [RUNS]   (RUNS default runs/AGENT; ≈ 2–9 min a run)
# THRONG=path/to/throng runs that binary instead of `cargo run --release` (e.g. while editing).
set -euo pipefail
cd "$(dirname "$0")/../.."
agent="${1:?usage: regenerate.sh pss_social|baseline|pss_only|sarl|ds_rnn|lstm_rl|pss_social_unicycle|pss_social_ucy [runs folder]}"
config="assets/configs/$agent.toml"
[ -f "$config" ] || { echo "error: no $config; use pss_social, baseline, pss_only, sarl, ds_rnn, lstm_rl, pss_social_unicycle or pss_social_ucy" >&2; exit 2; }
# the robot base the agent's evaluation runs on (its checkpoints refuse any other)
kin=()
[ "$agent" = pss_social_unicycle ] && kin=(--kinematics unicycle)
# the crowd the validation layouts hold: the one the agent trained among (the test sweep's is the
# paper's SFM for every agent)
crowd=()
[ "$agent" = pss_social_ucy ] && crowd=(--crowd assets/crowds/ucy_sfm.toml)
runs="${2:-runs/$agent}"
here="assets/results/$agent"
mkdir -p "$here"
throng() { if [ -n "${THRONG:-}" ]; then "$THRONG" "$@"; else cargo run --release --quiet -- "$@"; fi; }
for s in 9 10 42 123 456; do
  envs=()
  # docs/reference-mode.md §11.4: the authors' DS-RNN ran 32 envs for seeds 42, 123 and 456
  if [ "$agent" = ds_rnn ] && [[ " 42 123 456 " == *" $s "* ]]; then envs=(--n-envs 32); fi
  resume=()
  [ -f "$runs/seed_$s/periodic/checkpoint.toml" ] && resume=(--resume)
  [ -f "$runs/seed_$s/final/checkpoint.toml" ] ||
    throng train --config "$config" --seed "$s" --out "$runs/seed_$s" "${envs[@]}" "${resume[@]}"
  for c in best final; do
    throng eval --force --policy "$runs/seed_$s/$c" --name "seed${s}_$c" --seeds 1,2,3,4,5 "${kin[@]}" "${crowd[@]}" \
      --out "results/${agent}_val/seed${s}_$c" > /dev/null
    cp "results/${agent}_val/seed${s}_$c/per_seed.csv" "$here/val_seed${s}_$c.csv"
    throng eval --force --policy "$runs/seed_$s/$c" --name "seed${s}_$c" --seeds "$s" \
      --densities 11,13,15,17,19,21,23 "${kin[@]}" --out "results/${agent}_test/seed${s}_$c" > /dev/null
    cp "results/${agent}_test/seed${s}_$c/per_seed.csv" "$here/test_seed${s}_$c.csv"
  done
  cp "$runs/seed_$s/metrics.csv" "$here/training_seed$s.csv"
done
python3 assets/results/summarise.py "$here" "$agent"
while IFS=, read -r s _ _ chosen; do
  [ "$s" = seed ] && continue
  dest="assets/policies/$agent/seed_$s"
  rm -rf "$dest"; mkdir -p "$dest"
  cp "$runs/seed_$s/$chosen"/{checkpoint.toml,model.bpk,normalizer.toml} "$dest/"
done < "$here/selection.csv"
if [ "$agent" = pss_social ]; then
  # the default policy (seed 42's checkpoint by the rule) on the paper's full sweep
  throng eval --force --policy assets/policies/pss_social/seed_42 --densities 11,13,15,17,19,21,23 \
    --out results/pss_social_shipped > /dev/null
  cp results/pss_social_shipped/per_seed.csv "$here/shipped_sweep.csv"
fi
