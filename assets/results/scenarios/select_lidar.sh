#!/bin/sh
# Picks the lidar checkpoint to ship from each training run of AGENT (pss_social_lidar, default, or
# lstm_rl_lidar: assets/configs/AGENT.toml) and copies it to assets/policies/AGENT/seed_S/. The
# rule is the one every shipped agent follows, fixed
# before any test cell is read: of RUNS/seed_S/best and RUNS/seed_S/final, the one with the higher
# mean safe success on validation layouts (seeds 1-5, disjoint from the reported 9,10,42,123,456),
# averaged over the four lidar scenario files; ties go to best/.
#   sh assets/results/scenarios/select_lidar.sh RUNS [AGENT]    (RUNS/seed_S: the `throng train`
#   output folders of assets/configs/AGENT.toml for S = 9, 10, 42, 123, 456; absent seeds are
#   skipped, e.g. runs/pss_social_lidar)
# Writes AGENT_selection.csv (one row per seed) and AGENT_training_seedS.csv (each run's metrics).
# THRONG selects the binary (default: cargo run --release).
set -eu
cd "$(dirname "$0")/../../.."
RUNS=${1:?usage: select_lidar.sh RUNS [pss_social_lidar|lstm_rl_lidar]}
AGENT=${2:-pss_social_lidar}
case "$AGENT" in
  pss_social_lidar|lstm_rl_lidar) ;;
  *) echo "error: unknown lidar agent $AGENT; use pss_social_lidar or lstm_rl_lidar" >&2; exit 2 ;;
esac
THRONG=${THRONG:-"cargo run --release --quiet --"}
OUT=assets/results/scenarios
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
for seed in 9 10 42 123 456; do
  RUN="$RUNS/seed_$seed"
  [ -f "$RUN/final/checkpoint.toml" ] || { echo "no $RUN/final: seed $seed skipped" >&2; continue; }
  for c in best final; do
    for s in doorway corridor_pillars crossing_flows bottleneck_40; do
      $THRONG eval --force --policy "$RUN/$c" --name "lidar_$c" --scenario "assets/scenarios/lidar/$s.toml" \
        --seeds 1,2,3,4,5 --episodes 100 --out "$TMP/$seed/$c/$s" > /dev/null
    done
  done
done
python3 - "$TMP" "$OUT/${AGENT}_selection.csv" <<'PY'
import csv, os, sys
tmp, out = sys.argv[1], sys.argv[2]
rows = []
for seed in ("9", "10", "42", "123", "456"):
    if not os.path.isdir(f"{tmp}/{seed}"):
        continue
    score = {}
    for c in ("best", "final"):
        v = []
        for s in ("doorway", "corridor_pillars", "crossing_flows", "bottleneck_40"):
            v += [float(r["safe_success_rate"]) for r in csv.DictReader(open(f"{tmp}/{seed}/{c}/{s}/per_seed.csv"))]
        score[c] = sum(v) / len(v)
    pick = "best" if score["best"] >= score["final"] else "final"
    rows.append(f"{seed},{score['best']:.4f},{score['final']:.4f},{pick}\n")
with open(out + ".tmp", "w", newline="") as f:
    f.write("seed,val_best,val_final,chosen\n")
    f.writelines(rows)
os.replace(out + ".tmp", out)
print(open(out).read(), end="")
PY
tail -n +2 "$OUT/${AGENT}_selection.csv" | while IFS=, read -r seed _ _ pick; do
  dest=assets/policies/$AGENT/seed_$seed
  rm -rf "$dest"; mkdir -p "$dest"
  cp "$RUNS/seed_$seed/$pick"/checkpoint.toml "$RUNS/seed_$seed/$pick"/model.bpk \
    "$RUNS/seed_$seed/$pick"/normalizer.toml "$dest/"
  cp "$RUNS/seed_$seed/metrics.csv" "$OUT/${AGENT}_training_seed$seed.csv"
  echo "shipped $RUNS/seed_$seed/$pick as $dest"
done
