#!/usr/bin/env bash
# Regenerates assets/results/nonholonomic/: what the robot base costs each controller. For each
# base (holonomic, unicycle, diff_drive at the default limits of docs/kinematics.md):
# - the paper's sweep (random scenario, N = 11…21, 100 episodes each) of ORCA and SFM on layout
#   seeds 9, 10, 42, 123, 456, and of the learned agents by the paper's protocol, each of the 5
#   shipped training seeds on its own layout seed: the holonomic PSS_Social
#   (assets/policies/pss_social/, on a base it is refused, and the refusal line is kept in
#   refused.txt) and, on the unicycle, PSS_Social_unicycle (assets/policies/pss_social_unicycle/);
# - the shipped scenario files, and the six UCY replay scenes (assets/scenarios/real_crowds/,
#   20 episodes per layout seed), with the learned agents' 5 seeds on every layout seed.
# - on the two bases, what the freezing metric counts: frozen steps turning in place or standing
#   (examples/base_freezing.rs, freezing_<base>.csv).
# Then summarise.py writes table.md and the figure from the per-episode and per-seed rows.
# Usage: bash assets/results/nonholonomic/regenerate.sh   (THRONG=path/to/throng to skip cargo)
set -euo pipefail
cd "$(dirname "$0")/../../.."
here="assets/results/nonholonomic"
throng() { if [ -n "${THRONG:-}" ]; then "$THRONG" "$@"; else cargo run --release --quiet -- "$@"; fi; }
seeds=(9 10 42 123 456)
# the learned agents a base runs: folder:name
learned() {
  case "$1" in
    holonomic) echo "pss_social:PSS_Social" ;;
    unicycle) [ -f assets/policies/pss_social_unicycle/seed_42/checkpoint.toml ] &&
      echo "pss_social_unicycle:PSS_Social_unicycle" ;;
  esac
  return 0
}
# appends per_seed.csv rows of folder $1 to $2 (the header once)
append() { if [ -f "$2" ]; then tail -n +2 "$1/per_seed.csv" >> "$2"; else cp "$1/per_seed.csv" "$2"; fi; }
: > "$here/refused.txt"
for k in holonomic unicycle diff_drive; do
  if [ "$k" != holonomic ]; then
    # the holonomic policy cannot drive a base: keep the one-line refusal
    if throng eval --force --policy assets/policies/pss_social/seed_42 --kinematics "$k" --episodes 1 \
        --out "results/nonholonomic/refused" 2> "results_refused.txt"; then
      echo "error: the holonomic PSS_Social ran on $k" >&2; exit 1
    fi
    echo "$k: $(tail -1 results_refused.txt)" >> "$here/refused.txt"
    rm -f results_refused.txt
  fi
  out="results/nonholonomic/$k"
  throng eval --force --policy orca --name ORCA --policy sfm --name SFM --kinematics "$k" --out "$out/oracles" > /dev/null
  rm -f "$here/${k}_per_seed.csv"
  append "$out/oracles" "$here/${k}_per_seed.csv"
  episodes=("$out/oracles/episodes.csv")
  for a in $(learned "$k"); do
    for s in "${seeds[@]}"; do
      throng eval --force --policy "assets/policies/${a%%:*}/seed_$s" --name "${a#*:}" --seeds "$s" \
        --kinematics "$k" --out "$out/${a%%:*}_$s" > /dev/null
      append "$out/${a%%:*}_$s" "$here/${k}_per_seed.csv"
      episodes+=("$out/${a%%:*}_$s/episodes.csv")
    done
  done
  # the columns the table reads, compressed (the full rows stay in results/nonholonomic/)
  python3 "$here/summarise.py" --compact "$here/${k}_episodes.csv.gz" "${episodes[@]}"
done
# the shipped scenario files (obstacles, routes, larger crowds) and the UCY replays: ORCA, SFM and
# the learned agents' 5 seeds (<name>_s<seed>) per base; per_seed rows only
for k in holonomic unicycle diff_drive; do
  for set in files replays; do
    out="$here/${set}_${k}_per_seed.csv"
    rm -f "$out"
    if [ "$set" = files ]; then
      scenes=(bottleneck_40 corridor_pillars crossing_flows doorway plaza_64); dir=assets/scenarios; eps=100
    else
      scenes=(zara01 zara02 zara03 students001 students003 uni_examples); dir=assets/scenarios/real_crowds; eps=20
    fi
    for f in "${scenes[@]}"; do
      policies=(--policy orca --name ORCA --policy sfm --name SFM)
      for a in $(learned "$k"); do
        for s in "${seeds[@]}"; do policies+=(--policy "assets/policies/${a%%:*}/seed_$s" --name "${a#*:}_s$s"); done
      done
      throng eval --force "${policies[@]}" --scenario "$dir/$f.toml" --kinematics "$k" --episodes "$eps" \
        --out "results/nonholonomic/$set/$k/$f" > /dev/null
      append "results/nonholonomic/$set/$k/$f" "$out"
    done
  done
done
# what the freezing metric counts on each base: frozen steps turning in place vs standing
# (examples/base_freezing.rs; FREEZING=path/to/base_freezing skips cargo)
freezing() { if [ -n "${FREEZING:-}" ]; then "$FREEZING" "$@"; else cargo run --release --quiet --example base_freezing -- "$@"; fi; }
for k in unicycle diff_drive; do
  entries=("ORCA=orca@9,10,42,123,456" "SFM=sfm@9,10,42,123,456")
  for a in $(learned "$k"); do
    for s in "${seeds[@]}"; do entries+=("${a#*:}_s$s=assets/policies/${a%%:*}/seed_$s@$s"); done
  done
  freezing "$k" "${entries[@]}" > "$here/freezing_$k.csv"
done
python3 "$here/summarise.py" "$here"
