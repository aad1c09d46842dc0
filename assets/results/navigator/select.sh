#!/bin/sh
# Picks each navigator run's shipped checkpoint by the rule fixed before training
# (docs/navigator.md "Selection"): of the run's best/ and final/, the one with the higher mean safe
# success over the validation set, every cell weighted alike:
#   - synthetic: the paper's random scenario at N = 0, 1, 3, 6, 11, 16, 21 (7 cells);
#   - recorded: the held-out last 20 % of the three training recordings, reactive
#     (assets/scenarios/navigator/{students001,zara03,uni_examples}_val.toml; 3 cells);
# layout seeds 1-5 (never a test seed: those are 9, 10, 42, 123, 456), EPISODES (default 20)
# episodes each, under the run's own protocol profile (PROTOCOL). A tie keeps final/.
# No test scene and no test seed is read. Writes $OUT/selection_<agent>.csv and copies the
# chosen checkpoint to assets/policies/<dir>/seed_<s>/.
#   RUNS=runs CONFIG=navigator DIR=pss_nav sh assets/results/navigator/select.sh 42 9 10 123 456
#   RUNS=runs CONFIG=navigator_unicycle DIR=pss_nav_unicycle PROTOCOL=assets/protocols/platform_rules.toml \
#     KINEMATICS=unicycle sh assets/results/navigator/select.sh 42
# THRONG selects the binary (default: cargo run --release).
set -eu
cd "$(dirname "$0")/../../.."
THRONG=${THRONG:-"cargo run --release --quiet --"}
EPISODES=${EPISODES:-20}
RUNS=${RUNS:-runs}
CONFIG=${CONFIG:-navigator}
DIR=${DIR:-pss_nav}
PROTOCOL=${PROTOCOL:-assets/protocols/holonomic_1p75.toml}
# KINEMATICS=unicycle for the unicycle navigator (its validation on the same cells, on its base)
BASE=${KINEMATICS:+--kinematics $KINEMATICS}
OUT=assets/results/navigator
V=assets/scenarios/navigator
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
csv=$OUT/selection_$DIR.csv
[ -f "$csv" ] || echo "seed,candidate,synthetic_safe_success,recorded_safe_success,validation_score,chosen" > "$csv"
for s in "$@"; do
  run=$RUNS/$CONFIG/seed_$s
  for c in best final; do
    [ -f "$run/$c/checkpoint.toml" ] || { echo "error: $run/$c/checkpoint.toml is missing; train the run first" >&2; exit 1; }
    $THRONG eval --force --policy "$run/$c" --name cand --densities 0,1,3,6,11,16,21 \
      --seeds 1,2,3,4,5 --episodes "$EPISODES" --protocol "$PROTOCOL" $BASE --out "$tmp/$c/synthetic" >/dev/null
    for v in students001 zara03 uni_examples; do
      $THRONG eval --force --policy "$run/$c" --name cand --scenario "$V/${v}_val.toml" \
        --seeds 1,2,3,4,5 --episodes "$EPISODES" --protocol "$PROTOCOL" $BASE --out "$tmp/$c/$v" >/dev/null
    done
  done
  python3 - "$tmp" "$s" "$csv" <<'PY'
import csv, glob, os, sys
tmp, seed, out = sys.argv[1:]
def cells(folder):
    # per_seed.csv: one row per (agent, density, layout seed); a cell = a density (or a scene)
    by = {}
    for r in csv.DictReader(open(glob.glob(f"{folder}/**/per_seed.csv", recursive=True)[0])):
        by.setdefault(r["density"], []).append(float(r["safe_success_rate"]))
    return [sum(v) / len(v) for v in by.values()]
rows = []
for c in ("best", "final"):
    syn = cells(f"{tmp}/{c}/synthetic")
    rec = [x for v in ("students001", "zara03", "uni_examples") for x in cells(f"{tmp}/{c}/{v}")]
    score = sum(syn + rec) / len(syn + rec)
    rows.append([c, sum(syn) / len(syn), sum(rec) / len(rec), score])
chosen = "best" if rows[0][3] > rows[1][3] else "final"
with open(out, "a") as f:
    for c, a, b, sc in rows:
        f.write(f"{seed},{c},{a:.4f},{b:.4f},{sc:.4f},{int(c == chosen)}\n")
print(chosen)
PY
  chosen=$(awk -F, -v s="$s" '$1==s && $6==1{print $2}' "$csv" | tail -1)
  dst=assets/policies/$DIR/seed_$s
  rm -rf "$dst.tmp" && mkdir -p "$dst.tmp"
  cp "$run/$chosen"/checkpoint.toml "$run/$chosen"/model.bpk "$run/$chosen"/normalizer.toml "$dst.tmp/"
  rm -rf "$dst" && mv "$dst.tmp" "$dst"
  cp "$run/metrics.csv" "$OUT/training_${DIR}_seed$s.csv"
  echo "seed $s: $chosen"
done
